"""rtedit demo library: the synthetic library is deterministic per seed and varied."""

from __future__ import annotations

import hashlib

import numpy as np

from batch_runs import rtedit


def _digests(folder):
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*.bvh"))}


def test_the_same_seed_writes_the_same_files_and_another_seed_others(tmp_path):
    rtedit("demo", "library", "--out", tmp_path / "a", "--clips", "12", "--cycles", "1")
    rtedit("demo", "library", "--out", tmp_path / "b", "--clips", "12", "--cycles", "1")
    rtedit("demo", "library", "--out", tmp_path / "c", "--clips", "12", "--cycles", "1", "--seed", "5")
    a = _digests(tmp_path / "a")
    assert len(a) == 12 and a == _digests(tmp_path / "b")
    assert not set(a.values()) & set(_digests(tmp_path / "c").values())
    proc = rtedit("demo", "library", "--out", tmp_path / "a", "--clips", "12", check=False)
    assert proc.returncode == 1 and "file exists; use --force" in proc.stderr


def test_clips_vary_in_cadence_stride_posture_and_arm_swing():
    from rtedit.synth.figures import gait_figures
    from rtedit.synth.library import library
    clips = library(30, seed=0)
    walks = [c for c in clips if c.kind == "walk"]
    assert {c.kind for c in clips} == {"walk", "run", "sneak"} and len(walks) >= 10
    for field in ("cadence", "stride", "trunk_lean", "arm_swing"):
        values = np.array([getattr(c.params, field) for c in walks])
        assert values.std() > 0.05 * abs(values.mean()) + 0.5, field
    figures = [gait_figures(c.motion(2)) for c in walks[:4]]
    leans = [f["trunk_lean_deg"] for f in figures]
    assert max(leans) - min(leans) > 2.0  # the posture differs in the motion, not only in the parameters
    assert library(5, seed=0) == clips[:5]  # a library's first clips do not depend on its size


def test_clips_goes_with_library_only(tmp_path):
    proc = rtedit("demo", "--out", tmp_path, "--clips", "3", check=False)
    assert proc.returncode == 2 and proc.stderr == "rtedit: error: --clips goes with 'rtedit demo library'\n"
