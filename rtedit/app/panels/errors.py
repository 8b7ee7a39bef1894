"""Errors: what failed (a file, a setting), and the offer to recover after a crash."""

from __future__ import annotations

from rtedit.app.session import Session, recovery_path
from rtedit.app.ui_state import UiState


def draw(session: Session, ui: UiState) -> None:
    from imgui_bundle import imgui
    s = session
    if ui.recovery_offered:
        imgui.text_colored(imgui.ImVec4(1, 0.8, 0.3, 1), "rtedit did not close cleanly last time.")
        if imgui.button("Recover the unsaved project"):
            ui.recovery_offered = False
            s.load_project(str(recovery_path()))
        imgui.same_line()
        if imgui.button("Discard"):
            ui.recovery_offered = False
            recovery_path().unlink(missing_ok=True)
    if not s.errors:
        imgui.text_disabled("no errors")
        return
    for e in s.errors[-8:]:
        imgui.text_colored(imgui.ImVec4(1, 0.45, 0.4, 1), e)
    if imgui.button("Clear"):
        s.errors.clear()
