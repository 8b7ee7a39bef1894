"""Errors: what failed (a file, a setting), newest last; looking at them clears the tab's badge."""

from __future__ import annotations

from rtedit.app.session import Session
from rtedit.app.theme import ERROR
from rtedit.app.ui_state import UiState


def draw(session: Session, ui: UiState) -> None:
    from imgui_bundle import imgui
    s = session
    ui.errors_seen = len(s.errors)
    if not s.errors:
        imgui.text_disabled("no errors")
        return
    for e in s.errors[-8:]:
        imgui.text_colored(imgui.ImVec4(*ERROR), e)
    if imgui.button("Clear"):
        s.errors.clear()
        ui.errors_seen = ui.errors_noticed = 0
