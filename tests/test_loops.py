"""Short looped clips tiled to several cycles (--loop N): the repeated frame dropped, the path carried on."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import clip_path
from rtedit.cli import main
from rtedit.edit.settings import Preparation, Settings, SettingsError
from rtedit.errors import MotionError
from rtedit.io import load, save
from rtedit.motion import quaternion as quat
from rtedit.motion.kinematics import body_path
from rtedit.motion.loops import tile
from rtedit.motion.motion import Motion
from rtedit.synth import generate


def _loop(frames: int = 21) -> Motion:
    """The built-in skeleton swinging with period frames - 1, its root travelling 2 units a frame."""
    sk = generate("walk", cycles=1).skeleton
    phase = 2 * np.pi * np.arange(frames) / (frames - 1)
    angles = np.zeros((frames, sk.n_joints, 3))
    angles[:, :, 0] = 20 * np.sin(phase)[:, None]
    rotations = quat.from_euler(angles, "XYZ")
    root = np.stack([np.zeros(frames), np.full(frames, 90.0), 2.0 * np.arange(frames)], axis=1)
    return Motion.from_rotations(sk, rotations, root, 30.0)


def test_tiling_repeats_the_cycle_and_carries_the_path_on():
    cycle = _loop()
    tiled = tile(cycle, 3)
    assert tiled.n_frames == 3 * 20 + 1
    np.testing.assert_allclose(tiled.rotations[20:40], cycle.rotations[:20])
    steps = np.diff(tiled.root_positions[:, 2])
    np.testing.assert_allclose(steps, 2.0)  # no jump back at the joins
    assert tile(cycle, 1) is cycle


def test_a_clip_that_is_not_a_loop_is_refused():
    walk = generate("walk", cycles=1)
    with pytest.raises(MotionError, match=r"not a loop: its last frame's pose is [\d.]+ degrees from its first"):
        tile(walk.frames(0, 50), 2)


def test_the_bandai_run_cycle_tiled_serves_as_a_base(mocap, tmp_path, capsys):
    run = clip_path(mocap, "bandai/dataset-1_run_normal_001.bvh")
    style = clip_path(mocap, "bandai/dataset-1_walk_old_001.bvh")
    cycle = load(run)
    tiled = tile(cycle, 4)
    assert tiled.n_frames == 4 * (cycle.n_frames - 1) + 1
    path = body_path(tiled)[:, 2]
    assert path[-1] - path[0] == pytest.approx(4 * (body_path(cycle)[-1, 2] - body_path(cycle)[0, 2]))
    assert np.abs(np.diff(path)).max() < 2 * np.abs(np.diff(body_path(cycle)[:, 2])).max()
    out = tmp_path / "run4.bvh"
    assert main(["transfer", str(run), str(style), "--loop", "4", "-o", str(out)]) == 0
    assert load(out).n_frames == tiled.n_frames


def test_loops_are_a_setting_with_bounds(tmp_path, capsys):
    s = Settings(prepare=Preparation(loops=(4,)))
    assert Settings.from_dict(s.to_dict()) == s
    with pytest.raises(SettingsError, match=r"prepare.loops\[0\] must be a whole number of cycles from 1 to 1000"):
        Settings.from_dict({"prepare": {"loops": [0]}})
    path = tmp_path / "w.bvh"
    save(generate("walk", cycles=1), path)
    assert main(["edit", str(path), "--loop", "0", "-o", str(tmp_path / "o.bvh")]) == 2
    assert "--loop" in capsys.readouterr().err
