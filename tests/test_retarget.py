"""Retargeting between skeletons through joint roles: every role bone points as the source's on every
frame, the body's path is scaled by leg length, too few shared roles are refused with their names, and
style transfer joins CMU with Bandai-Namco and Xia clips."""

from __future__ import annotations

import re
from itertools import pairwise

import numpy as np
import pytest
from conftest import clip_path
from test_roles import max_names

from rtedit.cli import main
from rtedit.decompose.prepare import retarget
from rtedit.errors import RetargetError
from rtedit.io import load
from rtedit.io.bvh_writer import write_bvh
from rtedit.motion import quaternion as quat
from rtedit.motion.checks import leading_rest_pose
from rtedit.motion.contacts import leg_length
from rtedit.motion.kinematics import body_path, positions
from rtedit.motion.motion import Motion
from rtedit.motion.retarget import retarget_by_roles
from rtedit.motion.roles import bind, roles_of
from rtedit.motion.skeleton import Skeleton
from rtedit.synth import generate

CMU = "cmu/35_01.bvh"
BANDAI = "bandai/dataset-1_walk_old_001.bvh"
XIA = "xia/depressed_13_000.bvh"  # a depressed run
MAX_DEG = 2.0

LIMBS = (("hip", "knee"), ("knee", "ankle"), ("ankle", "toe"), ("clavicle", "shoulder"), ("shoulder", "elbow"),
         ("elbow", "wrist"))
BONES = tuple((f"{s}_{a}", f"{s}_{b}") for s in ("left", "right") for a, b in LIMBS) + (
    ("neck", "head"), ("pelvis", "neck"), ("right_hip", "left_hip"))


def clip(mocap, name: str) -> Motion:
    """A clip as loaded, its leading reference pose left out; ``builtin`` is the built-in walk."""
    if name == "builtin":
        return generate("walk")
    m = load(clip_path(mocap, name))
    return m[1:] if leading_rest_pose(m) else m


def _angles(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    cos = np.sum(u * v, -1) / (np.linalg.norm(u, axis=-1) * np.linalg.norm(v, axis=-1))
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def direction_errors(source: Motion, result: Motion, turn: np.ndarray | None = None) -> dict:
    """Worst angle over frames between each role bone of ``source`` (turned by ``turn``) and ``result``.

    The spine is compared as a whole (pelvis -> neck) and, where both rigs have as many spine bones of
    non-zero length, bone by bone.
    """
    ps, pr = positions(source), positions(result)
    if turn is not None:
        ps = quat.rotate(turn, ps)
    rs, rr = roles_of(source.skeleton), roles_of(result.skeleton)
    pairs = [(rs[a], rs[b], rr[a], rr[b], f"{a}->{b}") for a, b in BONES]
    chain_s = [rs["pelvis"]] + rs.spine + [rs["neck"]]
    chain_r = [rr["pelvis"]] + rr.spine + [rr["neck"]]
    spine_s = [(a, b) for a, b in pairwise(chain_s) if np.linalg.norm(ps[0, b] - ps[0, a]) > 1e-6]
    spine_r = [(a, b) for a, b in pairwise(chain_r) if np.linalg.norm(pr[0, b] - pr[0, a]) > 1e-6]
    if len(spine_s) == len(spine_r):
        pairs += [(a, b, c, d, f"spine bone {i + 1}") for i, ((a, b), (c, d)) in enumerate(zip(spine_s, spine_r))]
    return {name: float(_angles(ps[:, b] - ps[:, a], pr[:, d] - pr[:, c]).max()) for a, b, c, d, name in pairs}


@pytest.mark.parametrize("source,base", [(BANDAI, CMU), (CMU, BANDAI), ("max", CMU), ("builtin", CMU), (XIA, CMU),
                                         ("builtin", BANDAI)],
                         ids=["bandai-to-cmu", "cmu-to-bandai", "3dsmax-cmu-to-cmu", "builtin-to-cmu", "xia-to-cmu",
                              "builtin-to-bandai"])
def test_bone_directions_follow_the_source_on_every_frame(mocap, tmp_path, source, base):
    src = load(max_names(clip_path(mocap, CMU), tmp_path / "max.bvh"))[1:] if source == "max" else clip(mocap, source)
    dst = clip(mocap, base)
    out = retarget_by_roles(src, dst)
    assert out.skeleton is dst.skeleton and out.n_frames == src.n_frames and out.fps == src.fps
    assert np.isfinite(out.rotations).all() and np.isfinite(out.translations).all()
    errors = direction_errors(src, out)
    assert len(errors) >= len(BONES)
    worst = max(errors, key=errors.get)
    assert errors[worst] <= MAX_DEG, (worst, errors)


def test_prepare_retargets_other_skeletons_and_copies_the_same_rest_pose(mocap):
    base, bandai, run = clip(mocap, CMU), clip(mocap, BANDAI), clip(mocap, "cmu/35_17.bvh")
    moved = retarget(bandai, base)
    assert moved.skeleton is base.skeleton
    assert max(direction_errors(bandai, moved).values()) <= MAX_DEG
    copied = retarget(run, base)  # the same subject's skeleton: rotations copied, exactly
    assert copied.skeleton is base.skeleton
    np.testing.assert_array_equal(copied.rotations, run.rotations)


@pytest.mark.parametrize("source", [XIA, "cmu/139_33_first600.bvh", "cmu/09_01.bvh"])
def test_same_names_and_tree_but_other_rest_bones_go_through_roles(mocap, source):
    """Xia and other CMU subjects share 35_01's joint names and tree, but their rest bones point up to
    12 degrees apart: copied rotations would turn a clavicle by as much."""
    base, src = clip(mocap, CMU), clip(mocap, source)
    assert base.skeleton.same_topology(src.skeleton) is None
    offsets = np.broadcast_to(base.skeleton.offsets, src.translations.shape).copy()
    offsets[:, 0] = src.translations[:, 0]
    copied = src.replace(skeleton=base.skeleton, translations=offsets)
    assert max(direction_errors(src, copied).values()) > 5.0  # what copying rotations onto 35_01's bones did
    moved = retarget(src, base)
    errors = direction_errors(src, moved)
    assert max(errors.values()) <= MAX_DEG, errors
    roles = set(roles_of(base.skeleton).joints.values())
    fingers = [j for j in range(base.skeleton.n_joints) if "Thumb" in base.skeleton.names[j]]
    assert fingers and not set(fingers) & roles
    same = np.abs(np.sum(moved.rotations[:, fingers] * src.rotations[:, fingers], axis=-1))  # q and -q alike
    np.testing.assert_allclose(same, 1.0, atol=1e-9)  # their own rotations kept


@pytest.mark.parametrize("source,base", [(BANDAI, CMU), (CMU, BANDAI)], ids=["bandai-to-cmu", "cmu-to-bandai"])
def test_body_path_is_scaled_by_the_ratio_of_leg_lengths(mocap, source, base):
    """Bandai's translation is on Hips below a static ground root, CMU's on the root: the pelvis's path counts."""
    src, dst = clip(mocap, source), clip(mocap, base)
    out = retarget_by_roles(src, dst)
    ratio = leg_length(dst.skeleton) / leg_length(src.skeleton)
    path = body_path(out)
    np.testing.assert_allclose(path, ratio * body_path(src), atol=1e-9 * np.abs(path).max())
    if "bandai" in base:  # the ground root stays where the base has it
        ground = np.broadcast_to(dst.translations[:, 0].mean(axis=0), (out.n_frames, 3))
        np.testing.assert_allclose(out.translations[:, 0], ground, atol=1e-9)


def test_a_source_standing_along_z_is_turned_onto_the_base_up_axis(mocap):
    walk = generate("walk")
    z_up = quat.about_axis(np.pi / 2, np.array([1.0, 0.0, 0.0]))  # Y -> Z
    rot = walk.rotations.copy()
    tr = walk.translations.copy()
    rot[:, 0] = quat.mul(z_up, rot[:, 0])
    tr[:, 0] = quat.rotate(z_up, tr[:, 0])
    lying = walk.replace(rotations=rot, translations=tr)
    out = retarget_by_roles(lying, clip(mocap, CMU))
    errors = direction_errors(lying, out, turn=quat.conjugate(z_up))
    assert max(errors.values()) <= MAX_DEG, errors
    assert body_path(out)[:, 1].min() > 0.5 * leg_length(out.skeleton)  # the pelvis stands above the floor


def _without_arms(motion: Motion) -> Motion:
    """``motion`` with both arms (clavicles and everything below them) taken off."""
    sk = motion.skeleton
    cut = {sk.index("LeftShoulder"), sk.index("RightShoulder")}
    for j in list(cut):
        cut |= set(sk.descendants(j))
    keep = [j for j in range(sk.n_joints) if j not in cut]
    new = {j: i for i, j in enumerate(keep)}
    small = Skeleton(tuple(sk.names[j] for j in keep), [new.get(int(sk.parents[j]), -1) for j in keep],
                     sk.offsets[keep], tuple(sk.channels[j] for j in keep), tuple(sk.end_sites[j] for j in keep))
    return Motion(small, motion.rotations[:, keep], motion.translations[:, keep], motion.fps)


def test_too_few_shared_roles_are_refused_naming_them_and_the_file(mocap, tmp_path, capsys):
    legs = tmp_path / "legs_only.bvh"
    write_bvh(_without_arms(generate("walk")), legs)
    base = str(clip_path(mocap, CMU))
    assert main(["transfer", base, str(legs), "-o", str(tmp_path / "out.bvh")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("rtedit: error: "), err
    assert "legs_only.bvh" in err and "35_01.bvh" in err, err
    missing = re.search(r"missing in \S*legs_only\.bvh: ([a-z_, ]+)\)", err)
    assert missing and missing.group(1).split(", ") == [
        "left_shoulder", "left_elbow", "left_wrist", "right_shoulder", "right_elbow", "right_wrist"], err
    assert not (tmp_path / "out.bvh").exists()
    motion = load(legs)
    bind(motion.skeleton, source="legs_only.bvh")
    with pytest.raises(RetargetError, match=r"^legs_only\.bvh: .*missing in legs_only\.bvh: left_shoulder, left_elbow"):
        retarget_by_roles(motion, clip(mocap, CMU))


@pytest.mark.parametrize("style", [BANDAI, XIA], ids=["bandai-walk-old", "xia-depressed-run"])
def test_transfer_onto_cmu_from_another_rig(mocap, tmp_path, style):
    base = clip_path(mocap, CMU)
    out = tmp_path / "out.bvh"
    assert main(["transfer", str(base), str(clip_path(mocap, style)), "-o", str(out)]) == 0
    result, cmu = load(out), load(base)
    assert result.skeleton.names == cmu.skeleton.names and result.n_frames == cmu.n_frames
    np.testing.assert_array_equal(result.skeleton.parents, cmu.skeleton.parents)
    np.testing.assert_allclose(result.skeleton.offsets, cmu.skeleton.offsets, atol=1e-4)
    assert np.isfinite(result.rotations).all() and np.isfinite(result.translations).all()
