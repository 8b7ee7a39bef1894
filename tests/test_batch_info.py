"""rtedit batch info on a real local Dask cluster: one row per clip of the shared motion capture, broken
files as rows with their errors, figures as the single-file commands give them."""

from __future__ import annotations

import csv
import hashlib
import json

import pytest

from batch_runs import rtedit
from rtedit.motion.units import meters_per_unit

BROKEN = {"cut.bvh": ("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n", ":5:1: expected a number (OFFSET z)"),
          "garbage.bvh": ("not a bvh at all\n", ":1:1: expected 'HIERARCHY', found 'not'")}


@pytest.fixture(scope="module")
def table(mocap, tmp_path_factory):
    """``batch info`` over the whole shared mocap folder and a folder of broken files, as JSON Lines."""
    root = tmp_path_factory.mktemp("batch_info")
    (root / "broken").mkdir()
    for name, (text, _) in BROKEN.items():
        (root / "broken" / name).write_text(text)
    (root / "broken" / "truncated.bvh").write_bytes((mocap / "cmu" / "35_17.bvh").read_bytes()[:3000])
    out = root / "library.jsonl"
    proc = rtedit("batch", "info", mocap, root / "broken", "-o", out, "--workers", "2", check=False)
    rows = [json.loads(line) for line in out.read_text().splitlines()]
    return proc, {r["path"]: r for r in rows}, root


def test_one_row_per_clip_and_the_broken_ones_with_their_errors(mocap, table):
    proc, rows, root = table
    clips = sorted(str(p) for p in mocap.rglob("*.bvh"))
    broken = sorted(str(root / "broken" / n) for n in (*BROKEN, "truncated.bvh"))
    assert sorted(rows) == sorted(clips + broken)
    assert proc.returncode == 1 and f"{len(rows)} clips" in proc.stdout and "3 unreadable" in proc.stdout
    for name, (_, message) in BROKEN.items():
        path = str(root / "broken" / name)
        assert rows[path]["error"].startswith(path + message), rows[path]["error"]
        assert rows[path]["frames"] is None
    assert rows[str(root / "broken" / "truncated.bvh")]["error"].startswith(f"{root / 'broken' / 'truncated.bvh'}:")
    assert all(rows[c]["error"] is None and rows[c]["frames"] > 0 for c in clips)


def test_rows_hold_what_rtedit_info_says_and_the_file_hash(mocap, table):
    _, rows, _ = table
    for name in ("cmu/139_33_first600.bvh", "xia/neutral_01_000.bvh", "bandai/dataset-1_walk_normal_001.bvh"):
        path = mocap / name
        row = rows[str(path)]
        info = json.loads(rtedit("info", path, "--json").stdout)
        assert row["sha256"] == hashlib.sha256(path.read_bytes()).hexdigest()
        for key in ("kind", "frames", "fps", "joints"):
            assert row[key] == info[key], key
        assert row["duration"] == pytest.approx(info["duration"])
        assert set(row["roles"].split()) == set(info["roles"])
        assert {"pelvis", "head", "left_knee", "right_ankle"} <= set(row["roles"].split())
        assert row["trunk_lean"] is not None and 0 <= row["knee_flexion"] < 90
        assert row["units"] == info["units"]
        assert row["height"] == pytest.approx(info["height"])
        assert row["height_m"] == pytest.approx(info["height"] * meters_per_unit(info["units"]))
        assert row["root_speed_m_s"] == pytest.approx(row["root_speed"] * meters_per_unit(info["units"]))


def test_the_root_speed_is_the_pelvis_s_on_a_rig_with_a_ground_root(mocap, table):
    from rtedit.io import load
    from rtedit.motion.kinematics import positions
    _, rows, _ = table
    bandai = sorted((mocap / "bandai").glob("*.bvh"))
    assert len(bandai) == 30
    for path in bandai:
        row = rows[str(path)]
        assert row["units"] == "cm" and row["height_m"] == pytest.approx(row["height"] / 100)
        motion = load(path)
        hips = positions(motion)[:, motion.skeleton.names.index("Hips"), [0, 2]]  # below the still joint_Root
        net = float((hips[-1] - hips[0]).dot(hips[-1] - hips[0]) ** 0.5 / motion.duration) / 100
        # the mean speed along the path is at least the net speed and, for a walk or a run, under 8 m/s
        assert net - 0.01 <= row["root_speed_m_s"] < 8, (path.name, row["root_speed_m_s"], net)
        assert row["root_speed_m_s"] > (1.0 if "_run_" in path.name else 0.4), (path.name, row["root_speed_m_s"])


def test_figures_of_a_built_in_gait_are_its_known_ones(tmp_path):
    from rtedit.io.bvh_writer import write_bvh
    from rtedit.synth import generate
    from rtedit.synth.figures import CMU_UNIT_M, gait_figures
    motion = generate("sneak", cycles=2)
    write_bvh(motion, tmp_path / "sneak.bvh")
    rtedit("batch", "info", tmp_path / "sneak.bvh", "-o", tmp_path / "t.csv", "--workers", "1")
    with open(tmp_path / "t.csv", newline="") as f:
        (row,) = list(csv.DictReader(f))
    known = gait_figures(motion)
    assert float(row["trunk_lean"]) == pytest.approx(known["trunk_lean_deg"], abs=1e-4)
    assert float(row["knee_flexion"]) == pytest.approx(known["knee_flexion_deg"], abs=1e-4)
    # the root moves at the gait's speed, give or take its sway
    assert float(row["root_speed"]) * CMU_UNIT_M == pytest.approx(known["speed_m_per_s"], rel=0.05)
    assert row["error"] == "" and int(row["frames"]) == motion.n_frames


def test_a_table_of_another_kind_or_over_a_file_is_refused_before_any_work(tmp_path):
    proc = rtedit("batch", "info", tmp_path, "-o", tmp_path / "t.txt", check=False)
    assert proc.returncode == 1 and proc.stderr == f"rtedit: error: {tmp_path / 't.txt'}: a table is written as " \
                                                   ".csv or .jsonl (JSON Lines)\n"
    from rtedit.synth.library import write_library
    write_library(tmp_path / "lib", 1, cycles=1)
    (tmp_path / "t.csv").write_text("keep me\n")
    proc = rtedit("batch", "info", tmp_path / "lib", "-o", tmp_path / "t.csv", check=False)
    assert proc.returncode == 1 and proc.stderr == f"rtedit: error: {tmp_path / 't.csv'}: file exists; use --force " \
                                                   "to overwrite it\n"
    assert (tmp_path / "t.csv").read_text() == "keep me\n"


def test_glob_patterns_and_include_choose_the_clips(tmp_path):
    from rtedit.synth.library import library, write_library
    write_library(tmp_path / "lib", 8, cycles=1)
    walks = sorted(str(tmp_path / "lib" / c.name) for c in library(8) if c.kind == "walk")
    rtedit("batch", "info", f"{tmp_path}/lib/**/walk_*.bvh", "-o", tmp_path / "g.jsonl", "--workers", "1")
    assert sorted(json.loads(line)["path"] for line in (tmp_path / "g.jsonl").read_text().splitlines()) == walks
    rtedit("batch", "info", tmp_path / "lib", "--include", "walk/*", "-o", tmp_path / "i.jsonl", "--workers", "1")
    assert sorted(json.loads(line)["path"] for line in (tmp_path / "i.jsonl").read_text().splitlines()) == walks
