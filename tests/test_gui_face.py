"""The face demo in the real editor under Xvfb (issue 15): ``rtedit demo face``'s session opens with the
faces side by side and the emotion component selected, and a weight slider changes the faces on the next frame.

Scenarios are in gui_scenarios_face.py, each in its own editor process.
"""

from __future__ import annotations

from gui_runner import scenario


def test_the_face_demo_opens_on_faces_and_a_weight_slider_changes_them_on_the_next_frame(display, workdir,
                                                                                         tmp_path):
    r = scenario("face.weight", display, workdir, tmp_path)
    assert r["faces"] and r["sides"] == 3  # A: neutral, B: sad, the result, side by side
    assert r["selected"] == r["suggested"][0]  # the emotion (style) component selected
    assert r["face_panel_in_front"] and r["heat_share"] > 0.02  # its influence painted on the Face panel's face
    assert r["weight_after"] == 0.0 and r["frames_after"] <= 1
    assert r["main_changed_share"] > 0.001 and r["face_changed_share"] > 0.0005


def test_the_face_panel_plays_the_interpolation_continuum_from_a_to_the_emotion_in_full(display, workdir, tmp_path):
    r = scenario("face.continuum", display, workdir, tmp_path)
    assert r["off_result_minus_a"] > 0.5  # the transfer's own mix differs from A
    assert r["lambda_at_0"] == 0.0 and r["coeff_result_minus_a_at_0"] < 1e-12
    assert r["on_result_minus_a"] < 0.05  # the result's cell draws A's face at lambda 0
    assert abs(r["lambda_at_half"] - 1.0) < 1e-12 and r["coeff_vs_core_at_half"] < 1e-9  # the core's lambda = 1
    assert r["amount_kept"]  # shown only: the edit's mix and the processed result stay
    assert r["lambda_off"] is None and r["sources_back"] < 1e-9  # the edit's own mix again
