"""The renderer with a real headless OpenGL context (EGL through Mesa's llvmpipe)."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import clip_path
from golden_images import compare
from rtedit.decompose import MotionICA, join
from rtedit.io.bvh_reader import read_bvh
from rtedit.motion.kinematics import positions
from rtedit.motion.motion import Motion
from rtedit.motion.skeleton import Skeleton
from rtedit.render.compose import FrameRenderer
from rtedit.render.renderer import BACKGROUND, Renderer
from rtedit.render.tracks import MeshTrack, ModelTrack
from rtedit.render.views import component_grid, model_track, motions_view
from rtedit.synth import generate
from rtedit.synth.explosion import explosion

SMALL = (256, 144)


@pytest.fixture()
def update(request):
    return request.config.getoption("--update-goldens")


def _character_mask(img: np.ndarray) -> np.ndarray:
    """Pixels that are not the plain background (the view is rendered without ground)."""
    bg = np.array([round(c * 255) for c in BACKGROUND])
    return np.abs(img.astype(int) - bg).max(axis=-1) > 12


def test_real_clip_frames_itself_on_every_frame(gl, mocap):
    motion = read_bvh(clip_path(mocap, "cmu/35_01.bvh"))[1:]
    size = (320, 180)
    views = motions_view(gl, [motion], size, ground=False)
    fr = FrameRenderer(gl, size)
    track = views[0].tracks[0]
    head = motion.skeleton.body_joints.tolist().index(motion.skeleton.index("Head"))
    feet = [motion.skeleton.body_joints.tolist().index(motion.skeleton.index(n)) for n in ("LeftFoot", "RightFoot")]
    for f in range(0, motion.n_frames, 15):
        img = fr.image(views, f / motion.fps, labels=False)
        rows = np.flatnonzero(_character_mask(img).any(axis=1))
        cols = np.flatnonzero(_character_mask(img).any(axis=0))
        span = (rows[-1] - rows[0] + 1) / size[1]
        assert 0.4 <= span <= 0.9, f"frame {f}: character spans {100 * span:.0f} % of the height"
        assert rows[0] > 0 and rows[-1] < size[1] - 1 and cols[0] > 0 and cols[-1] < size[0] - 1, f"clipped at {f}"
        screen = views[0].camera_now.project(track.positions_at(f), *size)
        assert screen[head, 1] < min(screen[feet, 1]), f"head not above the feet at frame {f}"
    fr.release()


def test_gpu_reconstruction_equals_cpu(gl):
    model = MotionICA(5).fit(join([generate("walk"), generate("sneak")]))
    renderer = Renderer(gl)
    rng = np.random.default_rng(0)
    track = ModelTrack(gl, model, keep_residual=True, weights=rng.uniform(0, 2, 5), offsets=rng.normal(size=5))
    size = float(np.ptp(track.sample_positions()[..., 1]))
    for t in (0.0, 17.5, 120.0):
        track.set_frame(t)
        gpu = renderer.capture(track.layer.recon)
        cpu = track.positions_at(t)
        assert np.abs(gpu - cpu).max() <= 1e-4 * size
        # The following camera's O(k) centroid is the centroid of every point.
        np.testing.assert_allclose(track.center_at(t), cpu.mean(axis=0), atol=1e-9 * size)
    # The residual makes the view equal the data: the CPU path of the same motion agrees.
    track.weights[:] = 1.0
    track.offsets[:] = 0.0
    track.set_frame(40)
    data = model.data_.positions(model.data_.x)[40][model.data_.reference.skeleton.body_joints]
    assert np.abs(renderer.capture(track.layer.recon) - data).max() <= 1e-4 * size


def test_changing_a_weight_uploads_only_coefficients(gl):
    model = MotionICA(5).fit(join([generate("walk")]))
    track = ModelTrack(gl, model)
    basis_before = track.layer.recon.basis.read()
    track.weights[2] = 0.0
    track.set_frame(10)
    assert track.layer.recon.basis.read() == basis_before
    assert track.layer.recon.coeffs[2] == 0.0


def _hand_pose() -> Motion:
    sk = Skeleton(("Hips", "Spine", "Head", "LeftUpLeg", "LeftLeg", "RightUpLeg", "RightLeg", "LeftArm", "RightArm"),
                  np.array([-1, 0, 1, 0, 3, 0, 5, 1, 1]),
                  np.array([[0, 0, 0], [0, 3, 0], [0, 2, 0], [1, -0.2, 0], [0, -4, 0], [-1, -0.2, 0], [0, -4, 0],
                            [2.5, 1.5, 0], [-2.5, 1.5, 0]], dtype=float),
                  ((("Xposition", "Yposition", "Zposition", "Zrotation", "Yrotation", "Xrotation"),)
                   + (("Zrotation", "Yrotation", "Xrotation"),) * 8))
    rot = np.zeros((2, 9, 4))
    rot[..., 0] = 1.0
    return Motion.from_rotations(sk, rot, np.array([[0, 8.2, 0]] * 2, dtype=float), 30.0)


def _image(gl, views, size, t=0.0):
    fr = FrameRenderer(gl, size, antialias="msaa")  # the export path
    img = fr.image(views, t, labels=False)
    fr.release()
    return img


def test_golden_hand_made_pose(gl, update):
    compare("hand_pose", _image(gl, motions_view(gl, [_hand_pose()], SMALL, camera={"preset": "front"}), SMALL),
            update)


def test_golden_cmu_frame(gl, mocap, update):
    m = read_bvh(clip_path(mocap, "cmu/35_01.bvh"))[1:]
    compare("cmu_35_01_frame100", _image(gl, motions_view(gl, [m], SMALL), SMALL, 100 / m.fps), update)


def test_golden_component_grid(gl, update):
    model = MotionICA(5).fit(join([generate("walk"), generate("sneak")]))
    size = (384, 216)
    compare("component_grid", _image(gl, component_grid(gl, model, size), size, 0.5), update)


def test_golden_point_cloud(gl, update):
    cloud = explosion(1500, frames=60)
    model = MotionICA(5).fit(cloud)
    compare("point_cloud", _image(gl, motions_view(gl, [cloud], SMALL), SMALL, 1.0), update)
    # The same cloud through the GPU path (model) draws where the CPU path does.
    from rtedit.render.compose import View
    track = model_track(gl, model, keep_residual=True)  # particles: sprites on both paths
    views = motions_view(gl, [cloud], SMALL)
    gpu_views = [View([track], views[0].camera, views[0].viewport)]
    a, b = _image(gl, views, SMALL, 1.0), _image(gl, gpu_views, SMALL, 1.0)
    assert np.abs(a.astype(int) - b.astype(int)).mean() < 2.0
    for tr in (views[0].tracks[0], track):  # the following camera's centroid, on both paths
        np.testing.assert_allclose(tr.center_at(7.5), tr.positions_at(7.5).mean(axis=0), atol=1e-9)


def _dome(n: int = 24):
    """A hemisphere grid mesh and a two-component deformation (bulge, tilt)."""
    u, v = np.meshgrid(np.linspace(0, np.pi / 2, n), np.linspace(0, 2 * np.pi, 2 * n, endpoint=False), indexing="ij")
    pts = np.stack([np.sin(u) * np.cos(v), np.cos(u), np.sin(u) * np.sin(v)], -1).reshape(-1, 3)
    cols = 2 * n
    tris = []
    for i in range(n - 1):
        for j in range(cols):
            a, b, c, d = i * cols + j, i * cols + (j + 1) % cols, (i + 1) * cols + j, (i + 1) * cols + (j + 1) % cols
            tris += [(a, b, c), (b, d, c)]  # counter-clockwise seen from outside
    mixing = np.stack([pts * 0.3 * np.cos(u.reshape(-1))[:, None], np.c_[pts[:, 1] * 0.4, 0 * pts[:, 1], 0 * pts[:, 1]]],
                      axis=-1)
    sources = np.stack([np.sin(np.linspace(0, 6, 40)), np.cos(np.linspace(0, 3, 40))], -1)
    return pts, mixing, sources, np.array(tris)


def test_golden_mesh(gl, update):
    pts, mixing, sources, tris = _dome()
    track = MeshTrack(gl, pts, mixing, sources, tris)
    from rtedit.render.camera import fit
    from rtedit.render.compose import View
    views = [View([track], fit(track.sample_positions(), yaw=20, pitch=25, aspect=SMALL[0] / SMALL[1]), (0, 0) + SMALL,
                  follow=False)]
    img = _image(gl, views, SMALL, 0.4)
    compare("mesh", img, update)
    assert _character_mask(img).mean() > 0.05


def test_large_clouds_are_splatted_where_the_points_project(gl):
    from rtedit.render.renderer import SPLAT_ABOVE
    cloud = explosion(SPLAT_ABOVE + 10_000, frames=30)
    model = MotionICA(5).fit(cloud)
    from rtedit.render.compose import View
    track = model_track(gl, model, keep_residual=True)  # particles: sprites on both paths
    size = (320, 180)
    cam = motions_view(gl, [cloud], size)[0].camera
    views = [View([track], cam, (0, 0) + size, follow=False, ground=False)]
    fr = FrameRenderer(gl, size, antialias="none")
    img = fr.image(views, 0.5, labels=False)
    fr.release()
    mask = _character_mask(img)
    px = np.round(cam.project(track.positions_at(0.5 * track.fps), *size) - 0.5).astype(int)
    inside = (px[:, 0] >= 0) & (px[:, 0] < size[0]) & (px[:, 1] >= 0) & (px[:, 1] < size[1])
    hit = mask[px[inside, 1], px[inside, 0]]
    assert inside.mean() > 0.9 and hit.mean() > 0.97


def test_z_up_data_stand_upright(gl):
    from rtedit.motion import quaternion as quat
    from rtedit.render.tracks import MotionTrack
    walk = generate("walk", cycles=1)
    tilt = quat.about_axis(np.full(walk.n_frames, np.pi / 2), np.array([1.0, 0.0, 0.0]))  # Y-up -> Z-up
    rot = walk.rotations.copy()
    rot[:, 0] = quat.mul(tilt, rot[:, 0])
    z_up = walk.replace(rotations=rot, translations=np.concatenate(
        [quat.rotate(tilt[:, None], walk.translations[:, :1]), walk.translations[:, 1:]], axis=1))
    a = MotionTrack(gl, walk).positions_at(10)
    b = MotionTrack(gl, z_up, up="z").positions_at(10)
    np.testing.assert_allclose(a, b, atol=1e-9)


def test_overlay_keeps_motions_in_place(gl):
    a, b = generate("walk", cycles=1), generate("sneak", cycles=1)
    views = motions_view(gl, [a, b], SMALL, overlay=True)
    np.testing.assert_allclose(views[0].tracks[0].positions_at(0)[0, [0, 2]], positions(a)[0, 0, [0, 2]], atol=1e-9)


def test_camera_matrices_equal_pyrr():
    import pyrr
    from rtedit.render.camera import Camera
    cam = Camera((1.0, 2.0, 3.0), 5.0, 33.0, 20.0, 35.0)
    look = pyrr.matrix44.create_look_at(cam.position, np.array(cam.target), np.array([0.0, 1.0, 0.0]), dtype=np.float64)
    proj = pyrr.matrix44.create_perspective_projection(35.0, 1.7, cam.distance * cam.near_share, cam.distance * 50,
                                                       dtype=np.float64)
    np.testing.assert_allclose(cam.view(), look, atol=1e-12)
    np.testing.assert_allclose(cam.projection(1.7), proj, atol=1e-12)


def test_shader_errors_name_the_shader_and_carry_the_driver_log(gl, monkeypatch):
    from rtedit.render import shaders
    from rtedit.render.shaders import ShaderError, ShaderLibrary
    real = shaders.source
    monkeypatch.setattr(shaders, "source", lambda name: (
        "#version 430\nvoid main() { gl_Position = undefined_thing; }\n" if name == "broken.vert" else real(name)))
    with pytest.raises(ShaderError) as e:
        ShaderLibrary(gl).program("broken.vert", "lit.frag")
    assert e.value.name == "broken.vert + lit.frag" and "undefined_thing" in e.value.log
    with pytest.raises(ShaderError, match="not found"):
        ShaderLibrary(gl).program("missing.vert", "lit.frag")
    gl.error  # compile failures may leave a GL error; they are expected here


def test_rendered_images_are_opaque(gl):
    """The editor shows views through ImGui's blending: a translucent ground would let the panel through."""
    views = motions_view(gl, [generate("walk")], SMALL)
    fr = FrameRenderer(gl, SMALL)
    fr.draw(views, 0.3)
    fr.target.resolve()
    rgba = np.frombuffer(fr.target.resolved.read(components=4), np.uint8).reshape(SMALL[1], SMALL[0], 4)
    fr.release()
    assert rgba[..., 3].min() == 255


def test_fxaa_blends_edges_and_leaves_flat_areas(gl):
    from scipy.ndimage import binary_dilation
    views = motions_view(gl, [generate("walk")], SMALL, ground=False)
    plain, smooth = (FrameRenderer(gl, SMALL, antialias=mode) for mode in ("none", "fxaa"))
    a, b = plain.image(views, 0.3, labels=False).astype(int), smooth.image(views, 0.3, labels=False).astype(int)
    plain.release()
    smooth.release()
    changed = np.abs(a - b).max(axis=-1) > 0
    character = _character_mask(a)
    near = binary_dilation(character, iterations=2)
    assert not changed[~near].any()  # far from any edge nothing moves
    silhouette = near & ~character
    assert changed.sum() > 50 and changed[silhouette].mean() > 0.2  # the silhouette is blended


def test_labels_of_characters_standing_together_do_not_overlap(gl):
    from rtedit.render.compose import label_places
    walk = generate("walk")
    fr = FrameRenderer(gl, SMALL)
    views = motions_view(gl, [walk, walk], SMALL, labels=["A: walk", "B: the same walk"], overlay=True)
    fr.draw(views, 0.5)
    (ax, ay), (bx, by) = label_places(views[0], views[0].tracks, [60.0, 90.0], 14.0)
    assert by == ay - 14.0 and abs((ax + 30) - (bx + 45)) < 1e-6  # the second moves up a line, still centred
    apart = motions_view(gl, [walk, walk], SMALL, labels=["A", "B"])
    fr.draw(apart, 0.5)
    fr.release()
    (_, ay), (_, by) = label_places(apart[0], apart[0].tracks, [10.0, 10.0], 14.0)
    assert abs(ay - by) < 3.0  # side by side: both at their character's head


def test_the_component_grid_marks_the_style_component_with_its_score():
    from rtedit.decompose import MotionICA, join
    from rtedit.render.views import component_titles
    from rtedit.synth import generate
    model = MotionICA(5, random_state=0).fit(join([generate("walk"), generate("sneak")]))
    titles = component_titles(model, [[i] for i in range(5)])
    marked = [t for t in titles if t.endswith(" STYLE")]
    assert len(marked) >= 1 and all("style score" in t for t in titles)
    best = max(range(5), key=lambda i: float(titles[i].split("style score ")[1].split(")")[0]))
    assert titles[best].endswith(" STYLE")
    single = component_titles(MotionICA(3, random_state=0).fit(join([generate("walk")])), [[0], [1, 2]])
    assert single[0].startswith("component 1 (") and single[1].startswith("component 2+3 (")
    assert not any("style" in t.lower() for t in single)
