"""The body's path is the pelvis's, whichever joint's channels carry the translation (game rigs)."""

from __future__ import annotations

import numpy as np

from conftest import clip_path
from rtedit.io import load
from rtedit.motion.kinematics import body_path, positions, rigid_bones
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
    pelvis_column = list(sk.body_joints).index(hips)
    assert np.abs(x[:, pelvis_column][:, [0, 2]]).max() < 1e-9  # the path is taken off, not left in the data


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
    report = pipeline.run(clips, Settings(transfer=TransferSpec())).figures()
    assert report["bone_length_error_before"] < 0.5  # was 3.9: the ground root-to-pelvis link taken for a bone
    assert report["foot_slide_before"]["cm_per_s"] < 4 * report["foot_slide_base"]["cm_per_s"]  # was 100 vs 4.6


def test_a_ground_root_is_not_drawn_as_a_bone(mocap):
    from rtedit.render.tracks import skeleton_topology
    sk = load(clip_path(mocap, "bandai/dataset-1_walk_normal_001.bvh")).skeleton
    joints, parents, _, _ = skeleton_topology(sk)
    names = [sk.names[j] for j in joints]
    assert "joint_Root" not in names and parents[names.index("Hips")] == -1
    cmu = load(clip_path(mocap, "cmu/35_01.bvh")).skeleton
    assert list(skeleton_topology(cmu)[0]) == list(cmu.body_joints)
