"""File: open (typed paths, the system dialog), projects, export."""

from __future__ import annotations

from rtedit.app import actions
from rtedit.app.session import Session
from rtedit.app.ui_state import UiState


def draw(session: Session, ui: UiState) -> None:
    from imgui_bundle import imgui
    s = session
    imgui.set_next_item_width(-120)
    _, ui.open_path = imgui.input_text("##open", ui.open_path)
    imgui.same_line()
    if imgui.button("Open files"):
        actions.request_open(s, ui, [p.strip() for p in ui.open_path.replace(";", ",").split(",") if p.strip()])
    if ui.dialog is None:
        if imgui.button("Browse..."):
            actions.open_dialog(s, ui)
    else:
        imgui.text_disabled("the file dialog is open")
        imgui.same_line()
        if imgui.button("Close the dialog"):
            ui.dialog.kill()
    imgui.separator()
    imgui.set_next_item_width(-120)
    _, ui.save_path = imgui.input_text("##project", ui.save_path)
    imgui.same_line()
    if imgui.button("Save project"):
        actions.guard(s, lambda: s.save_project(ui.save_path))
    imgui.same_line()
    if imgui.button("Load project"):
        actions.request_open(s, ui, [ui.save_path.strip()])
    imgui.set_next_item_width(-120)
    _, ui.export_path = imgui.input_text("##export", ui.export_path)
    imgui.same_line()
    if imgui.button("Export"):
        actions.export(s, ui)
    imgui.text_disabled("export: .bvh, .npz or .usd (the result), .png (the main view), .mp4 or .gif (video)")
    v = ui.video
    if v is not None and not v.done:
        imgui.progress_bar(v.progress, imgui.ImVec2(-80, 0), f"{v.done_frames}/{v.total} frames")
        imgui.same_line()
        if imgui.button("Cancel"):
            v.cancel()
    for m in s.messages[-3:]:
        imgui.text_disabled(m)
