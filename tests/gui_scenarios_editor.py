"""GUI scenarios of the editor's chrome and panels: what you see is what you export, a layout
that fits, errors where the user looks, questions before losing work, menus, quitting."""

from __future__ import annotations

import os
import signal
from pathlib import Path

from imgui_bundle import hello_imgui, imgui

from gui_scenarios import settle, show, wait_processed, walk_and_sneak
from rtedit.app.session import Session
from rtedit.cli.app_commands import demo_session
from rtedit.edit.transfer import TransferSpec
from rtedit.io import save
from rtedit.synth import generate

SIZES = {"layout": (1280, 720)}

# Every control of every panel, by label, that a user must be able to reach at 1280x720 (the two
# combo boxes, time-warp DOF and representation, are not found by label by the test engine; each
# sits on a row with controls listed here).
CONTROLS = {
    "Weights": [f"{w} {i}" for i in range(1, 6) for w in ("scale", "offset", "mute", "solo", "reset")]
    + [f"##name{i}" for i in range(1, 6)],
    "Transfer": ["Swap A and B", "base timing", "style timing", "low-pass filter", "cutoff Hz",
                 "restore bone lengths", "foot clean-up (IK)", "Remove transfer", "lambda (original -> stylised)",
                 "animate"],
    "Edits": ["Undo", "Redo", "Merge ticked", "Project into model", "Copy and add", "components", "seed",
              "Re-decompose"],
    "File": ["Open files", "Browse...", "Save project", "Load project", "Export"],
    "Timeline": ["###play", "loop", "speed"],
}


def make_session(name: str, workdir: Path) -> Session:
    if name in ("wysiwyg", "sigterm_unsaved", "sigterm_clean"):
        session = Session(autosave=name.startswith("sigterm"))
        session.open_files(walk_and_sneak(workdir))
        session.wait()
        session.set_transfer(TransferSpec())
        session.set_baseline()
        session.wait()
        return session
    if name == "reopen":
        session = Session(autosave=False)
        session.load_project(str(workdir / "wysiwyg.project.json"))
        return session
    return demo_session()


def scenario_wysiwyg(ctx, app, out):
    """Lambda, a post-processing switch and a component name, set in the GUI, saved, exported."""
    s = app.session
    settle(ctx, app)
    show(ctx, "Transfer")
    ctx.item_input_value("**/lambda (original -> stylised)", 0.4)
    ctx.item_click("**/low-pass filter")
    show(ctx, "Weights")
    ctx.item_input_value("**/##name1", "posture")
    ctx.yield_(3)
    wait_processed(ctx, app)
    out["amount"] = s.state.amount
    out["filter"] = s.settings.post.filter
    out["names"] = [list(n) for n in s.settings.component_names]
    show(ctx, "File")
    ctx.item_input_value("**/##project", str(app_workdir() / "wysiwyg.project.json"))
    ctx.item_click("**/Save project")
    ctx.item_input_value("**/##export", str(app_workdir() / "wysiwyg.editor.bvh"))
    ctx.item_click("**/Export")
    ctx.yield_(3)
    out["unsaved_after_save"] = s.unsaved


def scenario_reopen(ctx, app, out):
    s = app.session
    wait_processed(ctx, app)
    out["amount"] = s.state.amount
    out["filter"] = s.settings.post.filter
    out["names"] = [list(n) for n in s.settings.component_names]


def scenario_animate(ctx, app, out):
    """Animating lambda changes what plays, never the edit: Export writes the record's lambda."""
    s = app.session
    settle(ctx, app)
    show(ctx, "Transfer")
    ctx.item_input_value("**/lambda (original -> stylised)", 0.7)
    wait_processed(ctx, app)
    undo_before = len(s.undo_stack)
    ctx.item_click("**/animate")
    app.ui.playback.playing = True
    for _ in range(40):
        ctx.yield_(1)
    out["shown_while_animating"] = app.views.scenes.shown_amount
    out["amount_while_animating"] = s.state.amount
    ctx.item_click("**/animate")
    app.ui.playback.playing = False
    ctx.yield_(3)
    wait_processed(ctx, app)
    out["amount"] = s.state.amount
    out["undo_steps_added"] = len(s.undo_stack) - undo_before
    out["processed_is_current"] = s.processed_is_current
    out["shown_after"] = app.views.scenes.shown_amount
    s.export(str(app_workdir() / "animate.bvh"), force=True)


def scenario_layout(ctx, app, out):
    """At 1280x720 every control is in view, or in reach of a scrollbar the user can see."""
    settle(ctx, app)
    unreachable = []
    for panel, labels in CONTROLS.items():
        show(ctx, panel)
        window = imgui.internal.find_window_by_name(_label(panel))
        for label in labels:
            ref = f"**/{label}"
            if not ctx.item_exists(ref):
                unreachable.append(f"{panel}: {label} (missing)")
                continue
            window.scroll = imgui.ImVec2(0, 0)
            ctx.yield_(1)
            ctx.item_make_visible(ref, 0)
            ctx.yield_(1)
            hidden_x = window.scroll.x > 0 and not window.scrollbar_x
            hidden_y = window.scroll.y > 0 and not window.scrollbar_y
            if not ctx.item_is_visible(ref) or hidden_x or hidden_y:
                unreachable.append(f"{panel}: {label}")
    out["unreachable"] = unreachable
    show(ctx, "Weights")
    ctx.item_click("**/mute 2")
    ctx.yield_(2)
    out["muted"] = app.session.state.weights[1] == 0.0 and ctx.item_is_checked("**/mute 2")


def scenario_notice(ctx, app, out):
    """A file that fails to open says so over the main view, and the Errors tab counts it."""
    s = app.session
    settle(ctx, app)
    broken = app_workdir() / "notice-broken.bvh"
    broken.write_text("HIERARCHY\nROOT Hips\n{\n\tOFSET 0 0 0\n")
    show(ctx, "File")
    ctx.item_input_value("**/##open", str(broken))
    ctx.item_click("**/Open files")
    ctx.yield_(3)
    out["notice"] = bool(ctx.item_exists("//##notice/Show errors"))
    out["tab_label"] = _label("Errors")
    ctx.item_click("//##notice/Show errors")
    ctx.yield_(3)
    out["tab_label_after"] = _label("Errors")
    out["errors"] = list(s.errors)


def scenario_ask(ctx, app, out):
    """Opening a file with unsaved edits asks first; cancelling keeps everything; opening can be undone."""
    s = app.session
    settle(ctx, app)
    other = app_workdir() / "ask-run.bvh"
    save(generate("run"), other, force=True)
    show(ctx, "Weights")
    ctx.item_input_value("**/scale 2", 0.5)
    wait_processed(ctx, app)
    names = list(s.names)
    show(ctx, "File")
    ctx.item_input_value("**/##open", str(other))
    ctx.item_click("**/Open files")
    ctx.yield_(3)
    out["asked"] = bool(ctx.item_exists("//Discard unsaved edits?/Cancel"))
    ctx.item_click("//Discard unsaved edits?/Cancel")
    ctx.yield_(3)
    out["kept"] = s.names == names and s.state.weights[1] == 0.5
    ctx.item_click("**/Open files")
    ctx.yield_(3)
    ctx.item_click("//Discard unsaved edits?/Open")
    wait_processed(ctx, app)
    out["opened"] = list(s.names)
    ctx.menu_click("//##MainMenuBar/Edit/Undo")
    wait_processed(ctx, app)
    out["after_undo"] = list(s.names)
    out["weight_after_undo"] = s.state.weights[1]


def scenario_menus(ctx, app, out):
    """A closed panel comes back from View; Edit undoes; Help shows the keys."""
    settle(ctx, app)
    weights = next(w for w in hello_imgui.get_runner_params().docking_params.dockable_windows
                   if w.label == "Weights")
    weights.is_visible = False
    ctx.yield_(3)
    out["closed"] = not weights.is_visible
    ctx.menu_click("//##MainMenuBar/View/Weights")
    ctx.yield_(3)
    out["reopened"] = weights.is_visible
    s = app.session
    s.set_weight(0, 0.0)
    ctx.menu_click("//##MainMenuBar/Edit/Undo")
    ctx.yield_(2)
    out["undone"] = s.state.weights[0] == 1.0
    ctx.menu_click("//##MainMenuBar/Help/Keys")
    ctx.yield_(3)
    out["keys_shown"] = bool(ctx.item_exists("//Keys/Close"))
    ctx.item_click("//Keys/Close")


def scenario_sigterm_unsaved(ctx, app, out):
    settle(ctx, app)
    show(ctx, "Weights")
    ctx.item_input_value("**/scale 3", 0.25)
    wait_processed(ctx, app)
    out["weights"] = list(app.session.state.weights)
    _terminate(ctx)


def scenario_sigterm_clean(ctx, app, out):
    settle(ctx, app)
    _terminate(ctx)


def _terminate(ctx) -> None:
    os.kill(os.getpid(), signal.SIGTERM)
    for _ in range(20):  # the handler asks the window to close; the scenario must not close it itself
        ctx.yield_(1)


def _label(name: str) -> str:
    return next(w.label for w in hello_imgui.get_runner_params().docking_params.dockable_windows
                if w.label.split("###")[-1] == name)


def app_workdir() -> Path:
    """The scenario's folder (gui_scenarios.py runs as __main__, so its WORKDIR is not importable)."""
    import sys
    return Path(sys.argv[2])



def scenario_analysis(ctx, app, out):
    """The Analysis panel shows rtedit analyze's figures for the open model."""
    from rtedit.analysis.metrics import component_table
    s = app.session
    settle(ctx, app)
    s.wait()
    ctx.yield_(3)
    show(ctx, "Analysis")
    ctx.yield_(3)
    out["rows"] = s.results.analysis
    out["expected"] = component_table(s.results.model)
    out["drawn"] = app.probe.get("analysis_drawn")


def scenario_grid_k8(ctx, app, out):
    """After re-decomposing to k = 8 every grid title fits its cell."""
    from rtedit.edit.settings import Decomposition
    s = app.session
    settle(ctx, app)
    s.redecompose(Decomposition(n_components=8))
    wait_processed(ctx, app)
    app.probe.pop("grid_titles", None)
    ctx.yield_(5)
    out["k"] = s.results.model.n_components_
    out["titles"] = {int(c): list(v) for c, v in app.probe.get("grid_titles", {}).items()}


def scenario_play_button(ctx, app, out):
    """Play and pause keep one width, so the buttons after them stay put."""
    settle(ctx, app)
    show(ctx, "Timeline")
    places = []
    for playing in (True, False, True):
        app.ui.playback.playing = playing
        ctx.yield_(3)
        info = ctx.item_info("**/<")
        places.append(float(info.rect_full.min.x))
    out["step_button_x"] = places
