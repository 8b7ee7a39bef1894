"""The editor's chrome and panels in a real window under Xvfb (issue: what you see is what you export,
a layout that fits, errors where the user looks, questions before losing work, menus, quitting)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gui_runner import scenario
from rtedit import pipeline
from rtedit.cli import main
from rtedit.edit.settings import Settings
from rtedit.edit.transfer import TransferSpec
from rtedit.io import load, save
from rtedit.synth import generate


def test_lambda_a_switch_and_a_name_go_into_the_project_and_apply_gives_what_export_wrote(display, workdir,
                                                                                           tmp_path):
    r = scenario("editor.wysiwyg", display, workdir, tmp_path)
    assert r["amount"] == pytest.approx(0.4) and r["filter"] is False and r["names"] == [[0, "posture"]]
    assert r["unsaved_after_save"] is False
    project = json.loads((workdir / "wysiwyg.project.json").read_text())["settings"]
    assert project["transfer"]["amount"] == pytest.approx(0.4) and project["post"]["filter"] is False
    assert project["component_names"] == {"0": "posture"}
    assert main(["apply", str(workdir / "wysiwyg.project.json"), "-o", str(tmp_path / "applied.bvh")]) == 0
    assert (tmp_path / "applied.bvh").read_text() == (workdir / "wysiwyg.editor.bvh").read_text()
    again = scenario("editor.reopen", display, workdir, tmp_path)
    assert again["amount"] == pytest.approx(0.4) and again["filter"] is False and again["names"] == [[0, "posture"]]


def test_animating_lambda_never_changes_the_edit(display, workdir, tmp_path):
    r = scenario("editor.animate", display, workdir, tmp_path)
    assert r["amount_while_animating"] == pytest.approx(0.7) and r["shown_while_animating"] is not None
    assert r["amount"] == pytest.approx(0.7) and r["undo_steps_added"] == 0
    assert r["processed_is_current"] and r["shown_after"] is None
    expected = pipeline.run([generate("walk"), generate("sneak")], Settings(transfer=TransferSpec(amount=r["amount"])),
                            names=("walk", "sneak")).result
    save(expected, tmp_path / "expected.bvh")
    np.testing.assert_allclose(load(workdir / "animate.bvh").rotations, load(tmp_path / "expected.bvh").rotations,
                               atol=1e-9)


def test_every_control_is_reachable_at_1280x720(display, workdir, tmp_path):
    r = scenario("editor.layout", display, workdir, tmp_path)
    assert r["unreachable"] == [] and r["muted"]


def test_an_error_shows_over_the_main_view_and_on_the_errors_tab(display, workdir, tmp_path):
    r = scenario("editor.notice", display, workdir, tmp_path)
    assert r["notice"] and r["tab_label"] == "Errors (1)###Errors", r["errors"]
    assert r["tab_label_after"] == "Errors###Errors"
    assert r["errors"][-1].endswith("notice-broken.bvh:4:2: expected 'OFFSET', found 'OFSET'")


def test_opening_asks_before_discarding_unsaved_edits_and_can_be_undone(display, workdir, tmp_path):
    r = scenario("editor.ask", display, workdir, tmp_path)
    assert r["asked"] and r["kept"] and r["opened"] == ["ask-run"]
    assert r["after_undo"] == ["walk", "sneak"] and r["weight_after_undo"] == 0.5


def test_menus_reopen_panels_undo_and_show_the_keys(display, workdir, tmp_path):
    r = scenario("editor.menus", display, workdir, tmp_path)
    assert r["closed"] and r["reopened"] and r["undone"] and r["keys_shown"]


def test_sigterm_quits_cleanly_and_keeps_only_unsaved_work(display, workdir, tmp_path):
    scenario("editor.sigterm_clean", display, workdir, tmp_path / "clean")
    assert not (tmp_path / "clean" / "rtedit" / "recovery.json").exists()
    r = scenario("editor.sigterm_unsaved", display, workdir, tmp_path / "unsaved")
    state = tmp_path / "unsaved" / "rtedit"
    assert (state / "recovery-reason.txt").read_text().strip() == "rtedit was closed with unsaved edits."
    recovered = json.loads((state / "recovery.json").read_text())["edits"]
    assert {"op": "scale", "component": 2, "factor": 0.25, "frames": None, "fade": 0.2} in recovered
    assert r["weights"][2] == 0.25


def test_the_analysis_panel_shows_what_rtedit_analyze_prints(display, workdir, tmp_path):
    r = scenario("editor.analysis", display, workdir, tmp_path)
    assert r["drawn"] == [5, ["variance", "style score", "spread", "d_emotion", "legs", "arms", "spine and head"]]
    assert r["rows"] == r["expected"] and len(r["rows"]) == 5
    assert {"style_score", "spread_ratio", "d_emotion", "d_region[legs]"} <= set(r["rows"][0])
    assert sum(row["style"] for row in r["rows"]) >= 1


def test_grid_titles_fit_their_cells_at_k8(display, workdir, tmp_path):
    r = scenario("editor.grid_k8", display, workdir, tmp_path)
    assert r["k"] == 8 and len(r["titles"]) == 9
    for title, width, cell in r["titles"].values():
        assert title and width <= cell - 12


def test_a_long_title_is_shortened_with_an_ellipsis():
    from rtedit.app.panels.components import fit_title
    assert fit_title("component 3 (12 %)", 200, len) == "component 3 (12 %)"
    assert fit_title("component 3 (12 %)", 10, len) == "compone..."


def test_the_play_button_keeps_its_width(display, workdir, tmp_path):
    r = scenario("editor.play_button", display, workdir, tmp_path)
    assert len(set(r["step_button_x"])) == 1, r["step_button_x"]
