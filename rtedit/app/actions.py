"""What the panels do, apart from drawing: commands on the session and the interface state.

Each function takes the session and the :class:`~rtedit.app.ui_state.UiState`;
errors a user can cause become messages in the Errors panel, never an exception
out of a panel.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from rtedit.app.session import Session
from rtedit.app.ui_state import UiState
from rtedit.errors import RteditError

DIALOG_TOOLS = ("zenity", "kdialog", "matedialog", "qarma")  # what portable_file_dialogs runs on Linux


def guard(session: Session, fn) -> None:
    """Run ``fn``; a user error is reported instead of raised."""
    try:
        fn()
    except (RteditError, ValueError) as e:
        session.report(str(e))


def fps_of(session: Session) -> float:
    if session.results.model is not None:
        return session.results.model.data_.fps
    return session.motions[0].fps if session.motions else 30.0


def duration(session: Session) -> float:
    """Seconds the base clip plays."""
    if session.results.model is not None:
        a0, a1 = session.results.model.data_.frame_ranges[0]
        return (a1 - a0 - 1) / session.results.model.data_.fps
    return session.motions[0].duration if session.motions else 0.0


def loop_span(session: Session) -> tuple[float, float]:
    """Seconds the playhead loops over: the settings' loop range, or the whole clip."""
    loop, end = session.settings.playback.loop, duration(session)
    if loop is None or session.results.model is None:
        return 0.0, end
    fps = fps_of(session)
    return min(loop[0] / fps, end), min((loop[1] - 1) / fps, end)


def status_text(session: Session, ui: UiState) -> str:
    """What the main view shows as the result, in words that match what the worker is doing."""
    if ui.playback.animate_amount and session.state.transfer is not None:
        return f"result: preview, lambda animated (Export writes lambda {session.state.amount:.2f})"
    if session.processed_is_current:
        return "result: processed (what Export writes)"
    if session.busy == "decomposing":
        return "result: the previous decomposition's preview (decomposing...)"
    if session.busy == "post-processing":
        return "result: PREVIEW, unprocessed (post-processing...)"
    return "result: preview"


def step(session: Session, ui: UiState, frames: int) -> None:
    ui.playback.playing = False
    ui.playback.time = float(np.clip(ui.playback.time + frames / fps_of(session), 0, duration(session)))


def advance(session: Session, ui: UiState, dt: float) -> None:
    """Move the playhead by ``dt`` seconds of wall time (speed and loop range from the settings)."""
    pb = ui.playback
    end_all = duration(session)
    if not pb.playing or end_all <= 0:
        return
    pb.time += dt * session.settings.playback.speed
    start, end = loop_span(session)
    if pb.time > end:
        pb.time = start + (pb.time - start) % max(end - start, 1e-6) if pb.loop else end
        pb.playing = pb.playing and pb.loop


def selected_members(session: Session, ui: UiState) -> list[int]:
    """Model components of the selected grid cell (several after a merge)."""
    scenes = ui.views.scenes if ui.views is not None else None
    groups = scenes.groups.components if scenes is not None and scenes.groups else []
    return groups[ui.selected] if ui.selected is not None and ui.selected < len(groups) else []


def shown_of(session: Session, ui: UiState, component: int) -> int:
    """The shown component (grid cell) that holds a model component (merges group several)."""
    scenes = ui.views.scenes if ui.views is not None else None
    groups = scenes.groups.components if scenes is not None and scenes.groups else []
    return next((cell for cell, members in enumerate(groups) if component in members), component)


def live_edit(session: Session, ui: UiState, changed: bool, make_state) -> None:
    """For the widget just drawn: while it is dragged or typed in, ``make_state()`` is shown
    live; when it is released, the whole change becomes one undo step."""
    from imgui_bundle import imgui
    if imgui.is_item_activated():
        ui.slider_before = session.state
    if changed:
        if ui.slider_before is None:
            ui.slider_before = session.state
        session.state = make_state()
    if imgui.is_item_deactivated_after_edit() and ui.slider_before is not None:
        session.commit(ui.slider_before)
        ui.slider_before = None


def merge(session: Session, ui: UiState) -> None:
    """Merge the ticked shown components into one (5.1.2), with the typed weights if any."""
    from rtedit.edit.operations import Merge
    comps = tuple(sorted(ui.merge_ticked))
    if len(comps) < 2:
        raise RteditError("tick two or more components to merge")
    text = ui.merge_weights.replace(",", " ").split()
    try:
        weights = tuple(float(w) for w in text) if text else None
    except ValueError:
        raise RteditError(f"merge weights must be numbers, one per ticked component, not {ui.merge_weights!r}")
    record = Merge(comps, weights)
    session.edited(replace(session.state, records=session.state.records + (record,)))  # refused here if bad
    session.push_record(record)
    ui.merge_ticked = set()
    ui.selected = comps[0]


def copy_add(session: Session, ui: UiState) -> None:
    """Add a component of another model (5.1.5), checked before it enters the edit records."""
    from rtedit.decompose.model_file import load_model
    from rtedit.edit.operations import CopyAdd
    path, comp = ui.copy_path.strip(), ui.copy_component - 1
    try:
        other = load_model(path)
    except RteditError as e:
        session.report(str(e))
        return
    if session.results.model is None or other.mixing_.shape[0] != session.results.model.mixing_.shape[0]:
        session.report(f"{path}: its motion has other dims than the open model's")
    elif not 0 <= comp < other.n_components_:
        session.report(f"{path}: the model has no component {comp + 1} (it has {other.n_components_})")
    else:
        session.push_record(CopyAdd(str(Path(path).resolve()), comp, float(ui.copy_gain), ui.range))


def export(session: Session, ui: UiState) -> None:
    """Export by the path's suffix: the result (.bvh, .npz, .trc, .usd/.usda/.usdc), the main view (.png), a video."""
    path = ui.export_path
    if path.lower().endswith((".mp4", ".gif")):
        guard(session, lambda: start_video(session, ui))
    elif path.lower().endswith(".png") and ui.views is not None and ui.views.main is not None:
        from rtedit.render.encode import write_png
        img = ui.views.main.target.read()
        guard(session, lambda: write_png(img, path, inputs=tuple(session.paths)))
    else:
        guard(session, lambda: session.export(path))


def start_video(session: Session, ui: UiState) -> None:
    """Start an MP4 / GIF export; the frame loop advances it a few frames at a time."""
    from rtedit.app.video_export import VideoExport
    session.wait()
    if session.results.processed is None:
        raise RteditError("nothing to export yet")
    items = [m for m in session.motions[:2] if hasattr(m, "skeleton")] + [session.results.processed]
    labels = [f"{'AB'[i]}: {n}" for i, n in enumerate(session.names[:len(items) - 1])] + ["result"]
    ui.video = VideoExport(items, labels, ui.export_path, inputs=tuple(session.paths))


def advance_video(session: Session, ui: UiState) -> None:
    """One step of a running video export (called every frame, whichever panel is in front)."""
    v = ui.video
    if v is None:
        return
    if v.done:
        if v.error:
            session.report(v.error)
        else:
            session.messages.append(f"video written to {v.out}")
        ui.video = None
        return
    v.step()


def request_open(session: Session, ui: UiState, paths: list[str]) -> None:
    """Open files or a project; with unsaved edits the editor asks first (see chrome.questions)."""
    if not paths:
        return
    if session.unsaved:
        ui.pending_open = list(paths)
    else:
        open_now(session, ui, paths)


def open_now(session: Session, ui: UiState, paths: list[str]) -> None:
    from rtedit.app import recent
    if session.open(paths):
        recent.remember([str(Path(p).resolve()) for p in paths])


def save(session: Session, ui: UiState) -> None:
    """Save the project where it was saved or typed last, else ask where."""
    if ui.save_path.strip():
        guard(session, lambda: session.save_project(ui.save_path.strip()))
    else:
        save_dialog(session, ui, "project")


def _dialog_available(session: Session) -> bool:
    import shutil
    import sys
    if sys.platform.startswith("linux") and not any(shutil.which(t) for t in DIALOG_TOOLS):
        session.report("no file dialog on this system (install zenity or kdialog); "
                       "type the path in the File panel, or drop the file on the window")
        return False
    return True


def open_dialog(session: Session, ui: UiState) -> None:
    """Open the system's file dialog; it runs beside the editor, which keeps playing."""
    if ui.dialog is not None or not _dialog_available(session):
        return
    from imgui_bundle import portable_file_dialogs as pfd
    ui.dialog_kind = "open"
    ui.dialog = pfd.open_file("Open motion", str(Path.cwd()),
                              ["Motion files and projects", "*.bvh *.npz *.c3d *.trc *.usd *.usda *.usdc *.json",
                               "All files", "*"],
                              pfd.opt.multiselect)


def save_dialog(session: Session, ui: UiState, kind: str) -> None:
    """Ask where to save the project (``kind="project"``) or export the result (``"export"``)."""
    if ui.dialog is not None or not _dialog_available(session):
        return
    from imgui_bundle import portable_file_dialogs as pfd
    ui.dialog_kind = kind
    filters = (["rtedit project", "*.json"] if kind == "project" else
               ["Motion, image or video", "*.bvh *.npz *.trc *.usd *.usda *.usdc *.png *.mp4 *.gif"])
    ui.dialog = pfd.save_file("Save project" if kind == "project" else "Export", str(Path.cwd()), filters)


def poll_dialog(session: Session, ui: UiState) -> None:
    """Take a dialog's answer once it is ready (checked every frame; the editor never waits for it)."""
    if ui.dialog is None or not ui.dialog.ready(0):
        return
    answer, ui.dialog = ui.dialog.result(), None
    if ui.dialog_kind == "open":
        request_open(session, ui, list(answer))
    elif answer:  # a save dialog answers one path, or "" when cancelled
        if ui.dialog_kind == "project":
            ui.save_path = answer
            guard(session, lambda: session.save_project(answer))
        else:
            ui.export_path = answer
            export(session, ui)
