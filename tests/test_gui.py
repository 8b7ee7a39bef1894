"""The real editor under Xvfb, driven by the ImGui Test Engine (no mocks).

Each scenario runs ``gui_scenarios.py`` in its own process with a window on
a virtual display that this module starts; the scenario drives widgets by
label and records what it saw. Without Xvfb these tests skip (locally) or
fail (with CI set).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from conftest import require
from gui_runner import scenario


def test_style_weight_to_zero_changes_pixels_and_matches_cpu(display, workdir, tmp_path):
    r = scenario("weight", display, workdir, tmp_path)
    assert r["weight_after"] == 0.0
    assert r["gpu_cpu_error"] <= 1e-4 and r["independent_error"] <= 1e-4
    assert r["bbox_changed_share"] > 0.02


def test_undo_restores_the_exact_previous_state(display, workdir, tmp_path):
    r = scenario("undo", display, workdir, tmp_path)
    assert r["changed"] and r["state_restored"] and r["motion_restored"]
    assert r["redo_weight"] == 0.0


def test_broken_file_shows_its_error_and_keeps_the_project(display, workdir, tmp_path):
    r = scenario("broken", display, workdir, tmp_path)
    assert any(e.endswith("broken.bvh:4:2: expected 'OFFSET', found 'OFSET'") for e in r["errors"])
    assert r["model_kept"] and r["still_drawing"]


def test_save_quit_reopen_gives_the_identical_motion(display, workdir, tmp_path):
    from rtedit.io.bvh_reader import read_bvh
    saved = scenario("save", display, workdir, tmp_path)
    assert saved["saved"]
    # The slider set the style component's weight to 0.4 and left the others at 1.
    expected = [0.4 if i == saved["style"] else 1.0 for i in range(len(saved["weights"]))]
    assert saved["weights"] == pytest.approx(expected, abs=1e-6)
    reopened = scenario("reopen", display, workdir, tmp_path)
    assert reopened["weights"] == saved["weights"]
    first, second = (workdir / "first.bvh").read_text(), (workdir / "second.bvh").read_text()
    assert first == second
    assert not np.allclose(read_bvh(workdir / "first.bvh").rotations, read_bvh(workdir / "walk.bvh").rotations)


def test_demo_starts_with_the_result_playing(display, workdir, tmp_path):
    r = scenario("demo", display, workdir, tmp_path)
    assert r["playing"] and r["advanced"] and r["characters"] == 3 and r["transfer"] and r["processed"]


def test_video_export_from_the_editor(display, workdir, tmp_path):
    import imageio.v3 as iio
    r = scenario("video", display, workdir, tmp_path)
    assert r["exists"] and not r["errors"]
    frames = iio.imread(workdir / "from_editor.gif", index=None)
    assert frames.shape[1:3] == (360, 640) and frames.shape[0] > 20


def test_after_a_crash_the_next_start_offers_the_unsaved_project(display, workdir, tmp_path):
    scenario("crash", display, workdir, tmp_path, expect_code=3)
    assert (tmp_path / "rtedit" / "recovery.json").exists()
    before = json.loads((workdir / "crash.json").read_text())["weights"]
    r = scenario("recover", display, workdir, tmp_path)
    assert r["offered"] and r["weights"] == before and before[2] == 0.25 and len(r["paths"]) == 2


def test_project_a_motion_into_the_model(display, workdir, tmp_path):
    r = scenario("project", display, workdir, tmp_path)
    assert r["sources_match"] and r["frames"] == r["expected_frames"] and not r["errors"]


def test_copy_and_add_a_component_of_another_model(display, workdir, tmp_path):
    r = scenario("copyadd", display, workdir, tmp_path)
    assert r["records"] == ["copy_add"] and r["changed"]
    assert any("has no component 9" in e for e in r["errors"])


def test_files_dropped_on_the_window_open(display, workdir, tmp_path):
    r = scenario("drop", display, workdir, tmp_path)
    assert r["finished"] and r["names"] == ["dropped-walk", "dropped-run"] and r["components"] == 5
    assert r["paths"] == [str((workdir / n).resolve()) for n in ("dropped-walk.bvh", "dropped-run.bvh")]
    assert r["broken_finished"] and r["model_kept"]
    assert any(e.endswith("dropped-broken.bvh:4:2: expected 'OFFSET', found 'OFSET'") for e in r["errors"])


def test_merge_components_from_the_edits_panel(display, workdir, tmp_path):
    r = scenario("merge", display, workdir, tmp_path)
    assert r["refused_records"] == 0
    assert any("tick two or more" in e for e in r["errors"])
    assert any("merge has 2 components but 1 weights" in e for e in r["errors"])
    assert r["records"] == [{"op": "merge", "components": [0, 3], "weights": None}]
    assert r["titles"][0].startswith("component 1+4 (") and r["titles"][1].startswith("component 2 (")
    assert len(r["titles"]) == 5 and r["titles"][-1] == "reconstruction"
    assert r["merged_mask"] == [1.0, 0.0, 0.0, 1.0, 0.0]
    assert r["rotation_change"] < 1e-9  # unit weights: the motion is unchanged (5.1.2)


def test_browse_opens_the_system_file_dialog_without_blocking(display, workdir, tmp_path):
    require(shutil.which("zenity") is not None and shutil.which("xdotool") is not None,
            "zenity and xdotool are not installed (apt-get install zenity xdotool)")
    r = scenario("dialog", display, workdir, tmp_path)
    assert r["names"] == ["from-dialog"] and r["paths"] == [str((workdir / "from-dialog.bvh").resolve())]
    assert r["frames_while_open"] > 10 and not r["errors"]


def test_swapping_a_and_b_turns_the_transfer_around(display, workdir, tmp_path):
    r = scenario("swap", display, workdir, tmp_path)
    assert r["names"] == r["names_before"][::-1] and not r["errors"]
    assert r["transfer"]["components"] == "auto" and r["frames"] == r["base_frames"] != r["before_frames"]
    # Now the sneak is the base and the walk gives the style: the result leans less than the sneak.
    assert r["lean_style"] < r["lean"] < r["lean_base"]


def test_curves_shade_the_joined_clips(display, workdir, tmp_path):
    r = scenario("curves", display, workdir, tmp_path)
    (a, b), (c, d) = r["ranges"]
    walk, sneak = r["bands"]
    assert b == c and abs(walk[2] - sneak[0]) < 1.0  # the bands meet where the clips join
    assert (walk[2] - walk[0]) / (sneak[2] - sneak[0]) == pytest.approx((b - a) / (d - c), rel=0.02)
    blue, green = (np.array(col) for col in r["band_colours"])
    outside = np.array(r["outside_colour"])
    assert blue[2] > blue[1] and green[1] > green[2]  # first clip tinted blue, second green
    assert np.abs(blue - outside).max() > 8 and np.abs(green - outside).max() > 8


def test_re_decompose_with_another_k_and_representation(display, workdir, tmp_path):
    r = scenario("redecompose", display, workdir, tmp_path)
    assert r["old_kept_while_working"] and r["representation"] == "quaternions" and r["k"] == 4
    assert r["weights"] == 4 and r["processed"] and not r["errors"]


def test_headless_demo_renders_a_video(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    out = tmp_path / "demo.mp4"
    r = subprocess.run([sys.executable, "-m", "rtedit", "demo"], cwd=tmp_path, env=env, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stderr.strip() == "rtedit: no display: rendering the demo to rtedit-demo.mp4 instead"
    assert (tmp_path / "rtedit-demo.mp4").stat().st_size > 10_000
    r = subprocess.run([sys.executable, "-m", "rtedit", "demo", "--headless", str(out)], env=env,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and out.exists() and r.stderr == ""


def test_view_without_display_is_one_line(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    r = subprocess.run([sys.executable, "-m", "rtedit", "view", "x.bvh"], env=env, capture_output=True, text=True)
    assert r.returncode == 1 and r.stderr.startswith("rtedit: error: no display") and r.stderr.count("\n") == 1
