"""The Curves and Timeline panels in the real editor under Xvfb (issue 11, items 9 to 11).

Scenarios in gui_scenarios_curves.py; each runs in its own editor process.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from gui_runner import scenario


def test_curves_show_the_edited_curve_beside_the_unedited_one(display, workdir, tmp_path):
    r = scenario("curves.edited", display, workdir, tmp_path)
    assert r["weights"][0] == 0.0 and r["offsets"][1] == 1.0
    assert r["muted_changed_share"] > 0.002, "muting component 1 left the plot as it was"
    assert r["drawn"]
    assert r["unedited_drawn_for"] == [0, 1]  # beside the edited curves; the others are their own unedited curve
    assert r["points"] == [r["n_frames"]] * 5  # a short clip is drawn exactly
    assert r["edited_error"] < 1e-12 and r["original_error"] < 1e-12  # c = w u' + o beside u
    assert r["muted_max"] == 0.0
    assert r["offset_diff"] == pytest.approx([1.0, 1.0], abs=1e-12)
    assert r["recomputed_while_idle"] == 0


def test_the_selected_component_is_highlighted_in_the_curves(display, workdir, tmp_path):
    r = scenario("curves.select", display, workdir, tmp_path)
    assert r["selected"] == 2  # the grid cell was clicked
    assert r["changed_share"] > 0.002, "selecting a component left the curves as they were"
    assert r["drawn"]
    others = [w for i, w in enumerate(r["weights"]) if i != 2]
    assert r["weights"][2] > max(others)
    assert r["alphas"][2] == 1.0 and max(a for i, a in enumerate(r["alphas"]) if i != 2) < 0.6
    before, after = r["selected_colour_pixels"]
    assert after > 1.5 * before and after > 200


def test_click_and_drag_in_the_curves_moves_the_playhead(display, workdir, tmp_path):
    r = scenario("curves.scrub", display, workdir, tmp_path)
    assert abs(r["clicked_frame"] - 100) <= 1.5, "a click in the plot did not move the playhead"
    assert not r["playing_after_click"]
    assert np.allclose(r["drag_frames"], [120, 200, 300], atol=1.5)
    assert r["bands_kept"]  # a left drag scrubs; it no longer pans
    (a0, a1), _ = r["ranges"]
    assert r["clamped_frame"] == pytest.approx(a1 - 1 - a0, abs=1e-6)


def test_curves_of_a_long_clip_are_decimated_per_pixel_column(display, workdir, tmp_path):
    r = scenario("curves.decimate", display, workdir, tmp_path)
    assert r["n_frames"] > 8000
    views = r["views"]
    assert views is not None, "the Curves panel leaves no record of what it drew"
    first = views[0]
    assert first["visible"] > 2 * first["columns"] > 1000 and first["mode"] == "image"
    assert first["painted"] == first["columns"]  # every pixel column's extent, min to max
    assert r["selected_columns"] > 0.95 and r["selected_texels"] > 1000
    assert r["texels_on_screen"] > 0.95  # the image lands texel for pixel on the plot
    for v in views:
        assert v["max_error"] == 0.0 and v["min_error"] == 0.0  # the extremes are drawn
        if v["mode"] == "lines":
            assert v["points"] <= max(2 * v["columns"], v["visible"]) and v["inside"]
    spans = [v["view"][1] - v["view"][0] for v in views]
    assert spans[1] < 0.8 * spans[0]  # the wheel zoomed in: recomputed for the new range
    assert views[2]["view"][0] > views[1]["view"][0] and spans[2] == pytest.approx(spans[1], rel=1e-6)  # panned
    last = views[-1]
    assert last["visible"] < last["columns"] and last["mode"] == "lines" and last["exact"]  # up close, every sample


def test_the_timeline_zooms_and_pans_on_a_long_clip(display, workdir, tmp_path):
    r = scenario("curves.timeline_zoom", display, workdir, tmp_path)
    assert r["fpp_before"] > 3  # the whole long clip: several frames a pixel
    assert r["fpp_after"] < 1.0, f"{r['fpp_after']:.1f} frames a pixel after zooming in"
    assert abs(r["frame_at_after_zoom"] - r["frame_at"]) <= 2 * r["fpp_before"]
    assert r["pan_shift"] == pytest.approx(100 * r["fpp_after"], abs=2)
    t = r["timeline"]
    assert t["view"][0] > 0 and t["view"][1] < r["total_frames"]
    assert [c[2] for c in t["clips"]] == ["walk", "sneak"]


def test_the_timeline_marks_the_clips_the_range_and_frames_and_seconds(display, workdir, tmp_path):
    r = scenario("curves.timeline_marks", display, workdir, tmp_path)
    c = {k: np.array(v) for k, v in r["colours"].items()}
    assert c["a"][2] > c["a"][1] + 20 and c["a"][2] > c["a"][0] + 20, "the base clip is not marked"  # blue
    assert c["b"][1] > c["b"][2] + 20 and c["b"][1] > c["b"][0] + 10, "the style clip is not marked"  # green
    assert c["a_in_range"][0] > c["a"][0] + 25 and c["b_in_range"][0] > c["b"][0] + 25  # the range: orange
    t = r["timeline"]
    assert t is not None
    (a0, a1), (b0, b1) = r["ranges"]
    x0, _, x1, _ = t["rect"]

    def px(frame):
        v0, v1 = t["view"]
        return x0 + (frame - v0) / (v1 - v0) * (x1 - x0)

    assert t["range_px"] == pytest.approx([px(100), px(600)], abs=1.0)
    assert [c[2] for c in t["clips"]] == ["walk", "sneak"]
    assert [v for c in t["clips"] for v in c[:2]] == pytest.approx([px(a0), px(a1), px(b0), px(b1)], abs=1.0)
    ticks, times = t["ticks"], t["time_ticks"]
    assert len(ticks) >= 4 and len(times) >= 3
    steps = {b[1] - a[1] for a, b in itertools.pairwise(ticks)}
    assert len(steps) == 1 and all(p == pytest.approx(px(f), abs=1.0) for p, f, _ in ticks)
    assert all(label == str(f) for _, f, label in ticks)  # frame numbers
    for p, seconds, label in times:  # and seconds
        assert label.endswith(" s") and float(label[:-2]) == pytest.approx(seconds)
        assert p == pytest.approx(px(seconds * r["fps"]), abs=1.0)
