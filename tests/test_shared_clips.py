"""Every real clip in ../shared/data loads, round-trips and has rigid bones."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import ALL_CLIPS, clip_path
from rtedit.io.bvh_reader import read_bvh, read_bvh_file
from rtedit.io.bvh_writer import write_bvh
from rtedit.motion import facing
from rtedit.motion import quaternion as quat
from rtedit.motion.checks import leading_rest_pose
from rtedit.motion.kinematics import bone_lengths, height, knee_flexion, positions, trunk_lean


@pytest.mark.parametrize("name", ALL_CLIPS)
def test_clip_loads_round_trips_and_keeps_bone_lengths(mocap, name, tmp_path):
    path = clip_path(mocap, name)
    raw = read_bvh_file(path)
    m = read_bvh(path)
    assert m.skeleton.n_joints == 38 and sum(m.skeleton.end_sites) == 7 and m.skeleton.n_channels == 96
    assert m.fps == 120.0 and m.n_frames == raw.channel_values.shape[0]
    p = positions(m)
    lengths = bone_lengths(m.skeleton, p)
    assert np.ptp(lengths, axis=0).max() < 1e-9 * height(m)
    out = tmp_path / "out.bvh"
    write_bvh(m, out, frame_time=raw.frame_time_text)
    back = read_bvh(out)
    assert float(quat.angle_between(m.rotations, back.rotations).max()) < 1e-9
    np.testing.assert_allclose(back.translations, m.translations, atol=1e-6)
    assert read_bvh_file(out).frame_time_text == raw.frame_time_text


def test_facing_matches_the_data_notes(mocap):
    def mean_deg(name):
        return np.degrees(facing.mean_heading(read_bvh(clip_path(mocap, name))[1:]))
    assert abs(mean_deg("xia/neutral_01_000.bvh") - (-95)) < 10
    assert abs(mean_deg("xia/depressed_13_000.bvh") - 85) < 10
    assert abs(mean_deg("cmu/35_01.bvh")) < 10


def test_face_turns_to_target_and_back(mocap):
    m = read_bvh(clip_path(mocap, "xia/neutral_01_000.bvh"))
    turned, applied = facing.face(m, 0.0)
    assert abs(np.degrees(facing.mean_heading(turned))) < 1e-6
    back = facing.turn(turned, -applied)
    np.testing.assert_allclose(positions(back), positions(m), atol=1e-9)
    sneak = read_bvh(clip_path(mocap, "cmu/139_33_first600.bvh"))
    per_frame, _ = facing.face(sneak, 0.5, per_frame=True)
    assert np.abs(facing.headings(per_frame) - 0.5).max() < 1e-6


def test_cmu_reference_pose_is_flagged(mocap):
    assert leading_rest_pose(read_bvh(clip_path(mocap, "cmu/35_01.bvh")))
    assert not leading_rest_pose(read_bvh(clip_path(mocap, "cmu/35_01.bvh"))[1:])
    assert not leading_rest_pose(read_bvh(clip_path(mocap, "xia/neutral_01_000.bvh")))


def test_posture_figures_match_the_data_notes(mocap):
    # The data README gives these from an independent FK check.
    for name, lean, knee in [("xia/neutral_01_000.bvh", 4.2, 18.4), ("xia/depressed_13_000.bvh", 31.6, 44.5),
                             ("cmu/35_01.bvh", 1.8, 36.4), ("cmu/35_17.bvh", 4.7, 51.4)]:
        m = read_bvh(clip_path(mocap, name))
        if name.startswith("cmu"):
            m = m[1:]
        p = positions(m)
        assert abs(trunk_lean(m.skeleton, p).mean() - lean) < 0.5, name
        assert abs(knee_flexion(m.skeleton, p).mean() - knee) < 0.5, name
