"""Game rigs in the renderer: the ground root is a marker on the ground (never a bone, never sized or
framed by), and left and right are the sides of the role chains, whatever the joints are called."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import clip_path
from test_roles import CONVENTIONS, build
from rtedit.decompose import MotionICA, join
from rtedit.io import load
from rtedit.motion.kinematics import forward_kinematics, height, positions
from rtedit.motion.motion import Motion
from rtedit.motion.roles import SIDE_ROLES, rest_points, roles_of
from rtedit.motion.skeleton import Skeleton
from rtedit.render.compose import FrameRenderer, View, frame_view, ground_height
from rtedit.render.layers import MARKER_RADIUS
from rtedit.render.renderer import BACKGROUND, MARKER_LIFT, Renderer
from rtedit.render.tracks import ModelTrack, MotionTrack, joint_sides, skeleton_topology
from rtedit.render.views import motions_view

WALK = "bandai/dataset-1_walk_normal_001.bvh"
RUN = "bandai/dataset-1_run_normal_001.bvh"
SIZE = (320, 180)


def without_ground_root(motion: Motion) -> Motion:
    """The same motion with joint 0 taken out: the pelvis becomes the root, carrying its world transform."""
    sk = motion.skeleton
    g_rot, g_pos = forward_kinematics(sk, motion.rotations, motion.translations)
    stripped = Skeleton(sk.names[1:], np.concatenate([[-1], sk.parents[2:] - 1]), sk.offsets[1:], sk.channels[1:],
                        sk.end_sites[1:])
    rot, tr = motion.rotations[:, 1:].copy(), motion.translations[:, 1:].copy()
    rot[:, 0], tr[:, 0] = g_rot[:, 1], g_pos[:, 1]
    return Motion(stripped, rot, tr, motion.fps)


# --- left and right -----------------------------------------------------------------------------------

def test_a_bandai_rig_has_the_sides_of_cmu_role_by_role(mocap):
    bandai = load(clip_path(mocap, WALK)).skeleton
    cmu = load(clip_path(mocap, "cmu/35_01.bvh")).skeleton
    sb, sc = joint_sides(bandai), joint_sides(cmu)
    rb, rc = roles_of(bandai), roles_of(cmu)
    shared = [r for r in rb.joints if r in rc.joints]
    assert set(SIDE_ROLES) <= set(shared)
    for role in shared:
        assert sb[rb[role]] == sc[rc[role]], role
        assert sc[rc[role]] == (1 if role.startswith("left_") else -1 if role.startswith("right_") else 0), role
    # Every drawn joint hanging below a side's role is on that side (toes, hands), the rest centre.
    joints, _, sides, _ = skeleton_topology(bandai)
    for j, s in zip(joints, sides):
        name = bandai.names[j]
        assert s == (1 if name.endswith("_L") else -1 if name.endswith("_R") else 0), name


@pytest.mark.parametrize("convention", sorted(CONVENTIONS))
def test_sides_are_the_sides_of_the_body_on_every_convention(convention):
    """Mixamo's ``mixamorig:LeftArm``, Unreal's ``thigh_l``, Biped's ``Bip01 L Thigh``...: left is where the body's left is.

    The built skeletons face +Z with their left at +X, so a drawn joint's side
    is the sign of its rest X (0 on the midline), whatever its name.
    """
    sk = build(CONVENTIONS[convention][0]())
    joints, _, sides, _ = skeleton_topology(sk)
    x = rest_points(sk)[joints, 0]
    expected = np.where(np.abs(x) < 1e-9, 0, np.sign(x)).astype(int)
    wrong = [(sk.names[j], int(s), int(e)) for j, s, e in zip(joints, sides, expected) if s != e]
    assert not wrong, wrong
    assert (sides > 0).sum() == (sides < 0).sum() >= 8


def test_joints_no_role_speaks_for_take_their_side_from_the_name(mocap):
    """Eyes on the head: no role chain holds them, so their names decide."""
    sk = load(clip_path(mocap, "cmu/35_01.bvh")).skeleton
    head = sk.index("Head")
    n = sk.n_joints
    eyes = Skeleton(sk.names + ("LeftEye", "REye"), np.concatenate([sk.parents, [head, head]]),
                    np.concatenate([sk.offsets, [[3, 5, 8], [-3, 5, 8]]]), sk.channels + (("Xrotation",),) * 2,
                    sk.end_sites + (False, False))
    sides = joint_sides(eyes)
    assert sides[n] == 1 and sides[n + 1] == -1 and sides[head] == 0
    np.testing.assert_array_equal(sides[:n], joint_sides(sk))


# --- the ground root ---------------------------------------------------------------------------------

def _render(gl, views, frame: float, fps: float) -> np.ndarray:
    fr = FrameRenderer(gl, SIZE, antialias="msaa")
    img = fr.image(views, frame / fps, labels=False)
    fr.release()
    return img


def _marker_on_screen(view, track) -> tuple[np.ndarray, float]:
    """Where the marker's centre projects (pixels) and how far its rim reaches from there."""
    cam = view.camera_now
    centre = track.ground_root_at(track.current).copy()
    centre[1] = view.floor + MARKER_LIFT * track.layer.height
    r = MARKER_RADIUS * track.layer.height
    rim = centre + np.array([[r, 0, 0], [-r, 0, 0], [0, 0, r], [0, 0, -r]])
    px = cam.project(np.vstack([centre, rim]), *SIZE)
    return px[0], float(np.linalg.norm(px[1:] - px[0], axis=1).max())


def _marker_pixels(gl, views, frame: float) -> tuple[np.ndarray, np.ndarray, float]:
    """The pixels the ground root's marker changes (the same frame drawn with it and without), its centre and rim."""
    track = views[0].tracks[0]
    with_marker = _render(gl, views, frame, track.fps)
    centre, rim = _marker_on_screen(views[0], track)
    root, track.layer.ground_root = track.layer.ground_root, None
    without = _render(gl, views, frame, track.fps)
    track.layer.ground_root = root
    changed = np.abs(with_marker.astype(int) - without.astype(int)).max(axis=-1) > 30
    return np.argwhere(changed)[:, ::-1].astype(float), centre, rim


@pytest.mark.parametrize("frame", [80, 150])
def test_the_ground_root_is_a_marker_on_the_ground_where_the_root_is(gl, mocap, frame):
    motion = load(clip_path(mocap, WALK))
    views = motions_view(gl, [motion], SIZE)
    pixels, centre, rim = _marker_pixels(gl, views, frame)
    assert 0 < centre[0] < SIZE[0] and 0 < centre[1] < SIZE[1]
    assert 2.0 < rim < 0.1 * SIZE[1], rim  # a small marker, yet more than a dot
    assert len(pixels) >= 5
    # Only the marker changed (no bone to the hips), around the projected root, and all of it.
    assert np.linalg.norm(pixels - centre, axis=1).max() <= rim + 2.0
    np.testing.assert_allclose(pixels.mean(axis=0), centre, atol=1.5)
    assert np.ptp(pixels[:, 0]) >= 1.5 * rim


def test_the_marker_follows_a_travelling_ground_root(gl, mocap):
    """``run_normal_001``: joint_Root carries the 200 cm of travel; the marker goes with it."""
    run = load(clip_path(mocap, RUN))
    track = MotionTrack(gl, run)
    roots = np.array([track.ground_root_at(f) for f in range(run.n_frames)])
    np.testing.assert_allclose(roots, positions(run)[:, 0], atol=1e-9)
    assert np.ptp(roots[:, 2]) > 190
    views = motions_view(gl, [run], SIZE, camera={"preset": "side", "pitch": 30})
    for frame in (0, run.n_frames - 1):
        pixels, centre, rim = _marker_pixels(gl, views, frame)
        assert len(pixels) >= 5, frame
        assert np.linalg.norm(pixels - centre, axis=1).max() <= rim + 2.0, frame


def test_no_bone_from_the_ground_root_to_the_hips(gl, mocap):
    motion = load(clip_path(mocap, WALK))
    views = motions_view(gl, [motion], SIZE, ground=False)
    frame = 80  # the walker 1.1 m short of the origin: the old bone was a long stroke down to it
    img = _render(gl, views, frame, motion.fps)
    track = views[0].tracks[0]
    hips = track.positions_at(frame)[0]
    ends = views[0].camera_now.project(np.vstack([track.ground_root_at(frame), hips]), *SIZE)
    samples = ends[0] + np.linspace(0.05, 0.5, 40)[:, None] * (ends[1] - ends[0])
    inside = (samples[:, 0] >= 0) & (samples[:, 0] < SIZE[0]) & (samples[:, 1] >= 0) & (samples[:, 1] < SIZE[1])
    assert inside.sum() >= 20 and np.linalg.norm(ends[1] - ends[0]) > 40
    xy = np.round(samples[inside]).astype(int)
    bg = np.array([round(c * 255) for c in BACKGROUND])
    assert (np.abs(img[xy[:, 1], xy[:, 0]].astype(int) - bg).max(axis=-1) <= 12).all()


def test_capsules_framing_and_height_do_not_count_the_ground_root(gl, mocap):
    motion = load(clip_path(mocap, WALK))
    body = without_ground_root(motion)
    np.testing.assert_allclose(positions(body), positions(motion)[:, 1:], atol=1e-9)
    a, b = MotionTrack(gl, motion), MotionTrack(gl, body)
    assert b.layer.ground_root is None and a.layer.ground_root == len(a.layer.parents)
    assert height(motion) == pytest.approx(height(body), rel=1e-9)
    assert a.layer.height == pytest.approx(b.layer.height, rel=1e-9)
    for x, y in zip(a.layer.instance_data(), b.layer.instance_data()):
        np.testing.assert_array_equal(x["radius" if "radius" in x.dtype.names else "radii"],
                                      y["radius" if "radius" in y.dtype.names else "radii"])
    for follow in (True, False):
        ca, cb = frame_view([a], SIZE, follow=follow), frame_view([b], SIZE, follow=follow)
        np.testing.assert_allclose(ca.target, cb.target, atol=1e-6)
        assert ca.distance == pytest.approx(cb.distance, rel=1e-9)
    assert ground_height([a]) == pytest.approx(ground_height([b]), abs=1e-9)


def test_the_gpu_path_draws_the_body_and_the_marker_of_a_game_rig(gl, mocap):
    """A points model of a game rig has a point for joint_Root: it must not shift the drawn joints."""
    model = MotionICA(5, random_state=0).fit(join([load(clip_path(mocap, WALK))]))
    ref = model.data_.reference
    track = ModelTrack(gl, model, keep_residual=True)
    joints = skeleton_topology(ref.skeleton)[0]
    truth = model.data_.positions(model.data_.x)
    renderer = Renderer(gl)
    h = height(ref)
    for t in (0, 71):
        track.set_frame(t)
        np.testing.assert_allclose(track.positions_at(t), truth[t][joints], atol=1e-6 * h)
        np.testing.assert_allclose(track.ground_root_at(t), truth[t][0], atol=1e-6 * h)
        gpu = renderer.capture(track.layer.recon)
        assert np.abs(gpu[:-1] - truth[t][joints]).max() <= 1e-4 * h
        assert np.abs(gpu[-1] - truth[t][0]).max() <= 1e-4 * h
    renderer.release()
    # Framed as the same clip without its ground root, drawn on the CPU path.
    stripped = MotionTrack(gl, without_ground_root(ref))
    cam, ref_cam = frame_view([track], SIZE), frame_view([stripped], SIZE)
    np.testing.assert_allclose(cam.target, ref_cam.target, atol=1e-4 * h)
    assert cam.distance == pytest.approx(ref_cam.distance, rel=1e-6)
    # And its marker is drawn where the root is.
    views = [View([track], cam, (0, 0) + SIZE)]
    pixels, centre, rim = _marker_pixels(gl, views, 80)
    assert len(pixels) >= 5
    assert np.linalg.norm(pixels - centre, axis=1).max() <= rim + 2.0
