"""The body's path is the pelvis's, whichever joint's channels carry the translation (game rigs)."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import clip_path
from rtedit.io import load
from rtedit.motion.kinematics import body_path, height, point_joints, positions, rigid_bones
from rtedit.motion.representations import Points


def test_a_static_ground_root_is_not_a_bone_and_the_path_is_the_pelvis(mocap):
    walk = load(clip_path(mocap, "bandai/dataset-1_walk_normal_001.bvh"))
    sk = walk.skeleton
    rigid = rigid_bones(sk)
    assert not rigid[sk.index("joint_Root")] and not rigid[sk.index("Hips")] and rigid[sk.index("Spine")]
    hips = sk.index("Hips")
    np.testing.assert_allclose(body_path(walk), positions(walk)[:, hips])
    assert np.ptp(body_path(walk)[:, 2]) > 500  # the walk travels ~8 m along Z
    x = Points().encode(walk).reshape(walk.n_frames, -1, 3)
    columns = list(point_joints(sk))
    assert sk.index("joint_Root") not in columns and columns[0] == hips
    assert np.abs(x[:, 0][:, [0, 2]]).max() < 1e-9  # the path is taken off, not left in the data
    # ... nor left in any other point: the ground root, relative to the path, was the path itself (8 m).
    assert np.ptp(x[..., [0, 2]], axis=0).max() < height(walk)  # a foot swings 0.6 body heights


def test_a_travelling_ground_root_with_a_still_pelvis_channel(mocap):
    run = load(clip_path(mocap, "bandai/dataset-1_run_normal_001.bvh"))
    sk = run.skeleton
    assert np.ptp(run.translations[:, sk.index("Hips"), 2]) < 5.0  # the Hips channel only sways
    path = body_path(run)
    assert np.linalg.norm(path[-1, [0, 2]] - path[0, [0, 2]]) > 150  # the body travels with joint_Root


def test_cmu_bones_are_every_joint_below_the_root(mocap):
    sk = load(clip_path(mocap, "cmu/35_01.bvh")).skeleton
    assert rigid_bones(sk).tolist() == [False] + [True] * (sk.n_joints - 1)


def test_transfer_on_a_game_rig_keeps_its_bones_and_feet(mocap):
    from rtedit import pipeline
    from rtedit.edit.settings import Settings
    from rtedit.edit.transfer import TransferSpec
    clips = [str(clip_path(mocap, f"bandai/dataset-1_walk_{s}_001.bvh")) for s in ("normal", "old")]
    out = pipeline.run(clips, Settings(transfer=TransferSpec()))
    report = out.figures()
    assert report["bone_length_error_before"] < 0.5  # was 3.9: the ground root-to-pelvis link taken for a bone
    assert report["foot_slide_before"]["cm_per_s"] < 4 * report["foot_slide_base"]["cm_per_s"]  # was 100 vs 4.6
    # The static ground root stays where the base has it (it moved 45 cm when it was a point of the model;
    # what is left is the turn to the common facing and back, 0.1 % of body height).
    base = load(clips[0])
    np.testing.assert_allclose(out.result.translations[:, 0], base.translations[:, 0], atol=2e-3 * height(base))
    np.testing.assert_allclose(np.abs(np.sum(out.result.rotations[:, 0] * base.rotations[:, 0], -1)), 1.0,
                               atol=1e-5)


def test_a_ground_root_is_not_drawn_as_a_bone(mocap):
    from rtedit.render.tracks import skeleton_topology
    sk = load(clip_path(mocap, "bandai/dataset-1_walk_normal_001.bvh")).skeleton
    joints, parents, _, _ = skeleton_topology(sk)
    names = [sk.names[j] for j in joints]
    assert "joint_Root" not in names and parents[names.index("Hips")] == -1
    cmu = load(clip_path(mocap, "cmu/35_01.bvh")).skeleton
    assert list(skeleton_topology(cmu)[0]) == list(cmu.body_joints)


def _lying_rig(n_frames: int, crouch_every: int) -> str:
    """A game rig whose rest bones lie along X, stood up by a 90-degree roll of the hips.

    Standing, the foot's end is at Y 0 and the head's end at Y 17: the body is 17 units tall.
    """
    def chain(names, step, end):
        text, close = "", ""
        for i, n in enumerate(names):
            off = step if i else (0, 0, 0)
            text += f"JOINT {n}\n{{\nOFFSET {off[0]} {off[1]} {off[2]}\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
            close += "}\n"
        return text + f"End Site\n{{\nOFFSET {end} 0 0\n}}\n" + close

    def leg(side, z):
        return (f"JOINT UpperLeg_{side}\n{{\nOFFSET 0 0 {z}\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
                + chain([f"LowerLeg_{side}", f"Foot_{side}"], (-4, 0, 0), -1).replace("OFFSET 0 0 0", "OFFSET -4 0 0", 1)
                + "}\n")

    head = chain(["Spine", "Chest", "Neck", "Head"], (2, 0, 0), 2)
    head = head.replace("OFFSET 0 0 0", "OFFSET 2 0 0", 1).replace("JOINT Head\n{\nOFFSET 2 0 0", "JOINT Head\n{\nOFFSET 1 0 0")
    head = head.replace("JOINT Neck\n{\nOFFSET 2 0 0", "JOINT Neck\n{\nOFFSET 1 0 0")
    text = ("HIERARCHY\nROOT joint_Root\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
            "JOINT Hips\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
            + leg("L", 1) + leg("R", -1) + head + "}\n}\n")
    n_joints = 2 + 2 * 3 + 4
    rows = []
    for f in range(n_frames):
        v = np.zeros(6 + 6 + 3 * (n_joints - 2))
        v[6:12] = (f * 0.5, 9.0, 0.0, 90.0, 0.0, 0.0)  # the hips travel, rolled upright
        if f % crouch_every == 0:  # both knees bent 60 degrees on some frames
            v[12 + 3 * 1] = v[12 + 3 * 4] = -60.0
        rows.append(" ".join(f"{x:g}" for x in v))
    return text + f"MOTION\nFrames: {n_frames}\nFrame Time: 0.0333333\n" + "\n".join(rows) + "\n"


def test_height_is_measured_on_the_animated_body_not_the_rest_pose(tmp_path):
    from rtedit.motion.kinematics import height
    path = tmp_path / "lying.bvh"
    path.write_text(_lying_rig(40, crouch_every=5))
    m = load(path)
    rest_extent = np.ptp(m.skeleton.offsets[:, 1])
    assert rest_extent == 0  # the rest pose has no height at all
    p = positions(m)
    assert p[0, m.skeleton.index("Head"), 1] == pytest.approx(9 + 2 + 2 + 1 + 1)
    assert height(m) == pytest.approx(17.0, abs=1e-9)  # crouched frames (one in five) do not count
    path.write_text(_lying_rig(40, crouch_every=1))
    # Knees bent 60 degrees throughout: the feet's ends are at 9 - 4 - 5 cos 60 = 2.5, 14.5 below the head's.
    # (The rest pose's bone chains would say 17.)
    assert height(load(path)) == pytest.approx(14.5, abs=1e-9)
