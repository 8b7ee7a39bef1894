"""The main view in the real editor under Xvfb (issue 11: items 3, 8 and 12's frame overlay).

Scenarios are in gui_scenarios_views.py, each in its own editor process.
"""

from __future__ import annotations

import numpy as np
import pytest

from conftest import clip_path
from gui_runner import scenario


def _apart(a, b) -> bool:
    return a[2] < b[0] or b[2] < a[0] or a[3] < b[1] or b[3] < a[1]


def test_the_result_keeps_its_lane_when_the_preview_replaces_it(display, workdir, tmp_path, mocap):
    clip_path(mocap, "xia/neutral_01_000.bvh")
    clip_path(mocap, "xia/depressed_13_000.bvh")
    r = scenario("views.lane", display, workdir, tmp_path)
    before, during, after = r["before"], r["during"], r["after"]
    assert (before["which"], during["which"], after["which"]) == ("processed", "preview", "processed")
    assert r["weight_during"] < 1.0  # the slider moved
    h = before["height"]
    for name, rec in (("during the drag", during), ("after the release", after)):
        assert rec["frame"] == before["frame"]
        moved = np.hypot(*np.subtract(rec["root"], before["root"]))
        assert moved < 0.05 * h, f"{name} the result stands {moved / h:.2f} body heights from where it stood"
        assert rec["offset"] == pytest.approx(before["offset"], abs=1e-9 * h)
        boxes = rec["boxes"]
        assert all(_apart(boxes[i], boxes[j]) for i in range(3) for j in range(i + 1, 3)), boxes
    # Animated lambda: a new preview every few frames, in the same lane, overlapping no one.
    assert all(rec["which"] == "preview" for rec in r["animated"])
    for rec in r["animated"]:
        assert rec["offset"] == pytest.approx(before["offset"], abs=1e-9 * h)
        boxes = rec["boxes"]
        assert all(_apart(boxes[i], boxes[j]) for i in range(3) for j in range(i + 1, 3)), boxes


def test_camera_orbit_pan_zoom_frame_all_presets_follow_and_reset(display, workdir, tmp_path):
    r = scenario("views.camera", display, workdir, tmp_path)
    s, changed = r["steps"], r["changed"]
    start = s["start"]
    # Left-drag orbits (60 px right, 20 down: 0.3 degree a pixel).
    assert s["orbit"]["yaw"] == pytest.approx(start["yaw"] - 18, abs=0.5)
    assert s["orbit"]["pitch"] == pytest.approx(start["pitch"] + 6, abs=0.5)
    assert changed["start>orbit"] > 0.01
    # Middle-drag pans: the scene follows the mouse, 40 px right; the angles stay.
    dx, dy = np.subtract(s["pan_middle"]["result_screen"], s["orbit"]["result_screen"])
    assert dx == pytest.approx(40, abs=4) and abs(dy) < 4
    assert s["pan_middle"]["yaw"] == s["orbit"]["yaw"] and changed["orbit>pan_middle"] > 0.005
    # Shift+left-drag pans too: 30 px down.
    dx, dy = np.subtract(s["pan_shift"]["result_screen"], s["pan_middle"]["result_screen"])
    assert dy == pytest.approx(30, abs=4) and abs(dx) < 4
    assert s["pan_shift"]["yaw"] == s["pan_middle"]["yaw"] and changed["pan_middle>pan_shift"] > 0.005
    # The wheel zooms in (two notches: 0.9 ** 2 of the distance).
    assert s["wheel"]["distance"] == pytest.approx(0.81 * s["pan_shift"]["distance"], rel=0.01)
    assert changed["pan_shift>wheel"] > 0.01
    # F frames all again at the orbited angles: the framed distance, the characters centred.
    frame_all = s["frame_all"]
    assert frame_all["distance"] == pytest.approx(start["distance"], rel=0.05)
    assert frame_all["yaw"] == s["orbit"]["yaw"]
    boxes = np.array(frame_all["boxes"])
    assert boxes[:, 0].min() > 0 and boxes[:, 1].min() > 0
    # The toolbar: the presets of rtedit render --camera, each its own view of A, B and the result, apart.
    assert all(r["buttons"].values()), r["buttons"]
    for preset, angles in (("Front", (0, 5)), ("Side", (90, 5)), ("Top", (0, 80)), ("Back", (180, 5)),
                           ("Three-quarter", (35, 12))):
        assert (s[preset]["yaw"], s[preset]["pitch"]) == angles
        boxes = s[preset]["boxes"]
        assert all(_apart(boxes[i], boxes[j]) for i in range(3) for j in range(i + 1, 3)), (preset, boxes)
    assert changed["frame_all>Front"] > 0.01 and changed["Front>Side"] > 0.01 and changed["Side>Top"] > 0.01
    # Fixed: the camera stays where it was while the characters walk on; following, it moves with them.
    assert s["fixed"]["target"] == pytest.approx(s["Three-quarter"]["target"], abs=1e-6)
    assert s["fixed_later"]["target"] == pytest.approx(s["fixed"]["target"], abs=1e-9)
    walked = np.subtract(s["fixed_later"]["result_screen"], s["fixed"]["result_screen"])
    assert np.hypot(*walked) > 10
    assert np.linalg.norm(np.subtract(s["follow_later"]["target"], s["follow"]["target"])) > 1e-3
    # Reset: the opening view again.
    assert (s["reset"]["yaw"], s["reset"]["pitch"]) == (start["yaw"], start["pitch"])
    assert s["reset"]["distance"] == pytest.approx(start["distance"], rel=0.05)
    # Keypad 1 looks from the front, as in Blender.
    assert (s["keypad1"]["yaw"], s["keypad1"]["pitch"]) == (0, 5)
    assert not r["errors"]


def test_frame_overlay_toggle_writes_the_frame_into_the_corner_only(display, workdir, tmp_path):
    r = scenario("views.overlay", display, workdir, tmp_path)
    assert r["toggle"]
    assert r["text"] == f"frame {round(r['frame'])}  {round(r['frame']) / 120:.2f} s"
    assert r["changed_inside"] > 50 and r["changed_outside"] == 0 and r["caption_matches"]


def test_a_result_that_comes_after_the_window_is_framed_too(display, workdir, tmp_path):
    r = scenario("views.late", display, workdir, tmp_path)
    assert not r["result_at_start"] and len(r["boxes"]) == 3
    w, h = r["size"]
    for left, top, right, bottom in r["boxes"]:
        assert 0 < left and right < w and 0 < top and bottom < h, (r["boxes"], r["size"])


def test_a_game_rig_previews_live_on_the_gpu_as_on_the_cpu(display, workdir, tmp_path, mocap):
    """Bandai's walks (ground root, rest bones along X) in the editor: the style weight to zero changes the
    pixels, and the GPU's positions of the live preview are the CPU's (the ground root's marker aside)."""
    clip_path(mocap, "bandai/dataset-1_walk_old_001.bvh")
    r = scenario("views.game_rig", display, workdir, tmp_path)
    assert r["weight_after"] == 0.0
    assert r["gpu_cpu_error"] <= 1e-4 and r["independent_error"] <= 1e-4
    assert r["bbox_changed_share"] > 0.02
