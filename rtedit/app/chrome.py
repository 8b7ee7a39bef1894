"""What sits around the panels: the menu bar, error notices, and the questions the editor asks."""

from __future__ import annotations

import time

from rtedit.app import actions, recent
from rtedit.app.session import Session
from rtedit.app.theme import ERROR, WARNING
from rtedit.app.ui_state import UiState

NOTICE_SECONDS = 8.0
KEYS = (("Space", "play / pause"), ("Left / Right", "step a frame"), ("Home / End", "first / last frame"),
        ("F", "frame all in the main view"), ("Keypad 1 3 7", "front / side / top view"),
        ("Left drag", "orbit"), ("Middle or Shift+left drag", "pan"), ("Wheel", "zoom"), ("Ctrl+Z", "undo"), ("Ctrl+Shift+Z", "redo"),
        ("Ctrl+O", "open"), ("Ctrl+S", "save the project"))


def menus(session: Session, ui: UiState, windows) -> None:
    """The menu bar: File, Edit, View (every panel, reset layout), Help.

    Parameters
    ----------
    windows : list of hello_imgui.DockableWindow
    """
    from imgui_bundle import hello_imgui, imgui
    s = session
    if imgui.begin_menu("File"):
        if imgui.menu_item("Open...", "Ctrl+O", False)[0]:
            actions.open_dialog(s, ui)
        if imgui.begin_menu("Open recent", bool(recent.recent())):
            for paths in recent.recent():
                if imgui.menu_item(" + ".join(paths), "", False)[0]:
                    actions.request_open(s, ui, paths)
            imgui.end_menu()
        imgui.separator()
        if imgui.menu_item("Save project", "Ctrl+S", False, bool(s.paths))[0]:
            actions.save(s, ui)
        if imgui.menu_item("Save project as...", "", False, bool(s.paths))[0]:
            actions.save_dialog(s, ui, "project")
        if imgui.menu_item("Export...", "", False, s.results.processed is not None)[0]:
            actions.save_dialog(s, ui, "export")
        imgui.separator()
        if imgui.menu_item("Quit", "", False)[0]:
            hello_imgui.get_runner_params().app_shall_exit = True
        imgui.end_menu()
    if imgui.begin_menu("Edit"):
        if imgui.menu_item("Undo", "Ctrl+Z", False, bool(s.undo_stack))[0]:
            s.undo()
        if imgui.menu_item("Redo", "Ctrl+Shift+Z", False, bool(s.redo_stack))[0]:
            s.redo()
        imgui.end_menu()
    if imgui.begin_menu("View"):
        for w in windows:
            clicked, on = imgui.menu_item(panel_name(w.label), "", w.is_visible)
            if clicked:
                w.is_visible = on
                w.focus_window_at_next_frame = on
        imgui.separator()
        if imgui.menu_item("Reset layout", "", False)[0]:
            for w in windows:
                w.is_visible = True
            hello_imgui.get_runner_params().docking_params.layout_reset = True
        imgui.end_menu()
    if imgui.begin_menu("Help"):
        if imgui.menu_item("Keys", "", False)[0]:
            ui.show_keys = True
        imgui.end_menu()
    if s.errors:
        unseen = len(s.errors) - ui.errors_seen
        imgui.push_style_color(imgui.Col_.text, imgui.ImVec4(*(ERROR if unseen else WARNING)))
        if imgui.menu_item(f"{len(s.errors)} error(s)" + (f", {unseen} new" if unseen else ""), "", False)[0]:
            focus(windows, "Errors")
        imgui.pop_style_color()


def panel_name(label: str) -> str:
    """A dock label without its badge and ImGui id: ``"Errors (2)###Errors"`` -> ``"Errors"``."""
    return label.split("###")[-1]


def focus(windows, name: str) -> None:
    for w in windows:
        if panel_name(w.label) == name:
            w.is_visible = True
            w.focus_window_at_next_frame = True


def badge(session: Session, ui: UiState, windows) -> None:
    """The Errors tab counts the errors not yet looked at."""
    unseen = len(session.errors) - ui.errors_seen
    for w in windows:
        if panel_name(w.label) == "Errors":
            w.label = f"Errors ({unseen})###Errors" if unseen > 0 else "Errors###Errors"


def notices(session: Session, ui: UiState, windows) -> None:
    """A new error shows over the main view for a few seconds, where the user is looking."""
    from imgui_bundle import imgui
    s = session
    if len(s.errors) > ui.errors_noticed:
        ui.errors_noticed = len(s.errors)
        ui.notice_until = time.monotonic() + NOTICE_SECONDS
    if not s.errors or time.monotonic() > ui.notice_until:
        return
    main = imgui.internal.find_window_by_name("Main view")
    x, y, width = (main.pos.x, main.pos.y, main.size.x) if main is not None else (0.0, 20.0, 600.0)
    imgui.set_next_window_pos(imgui.ImVec2(x + 12, y + 36))
    imgui.set_next_window_size_constraints(imgui.ImVec2(0, 0), imgui.ImVec2(max(width - 24, 200), 200))
    imgui.set_next_window_bg_alpha(0.92)
    flags = (imgui.WindowFlags_.no_decoration | imgui.WindowFlags_.always_auto_resize
             | imgui.WindowFlags_.no_focus_on_appearing | imgui.WindowFlags_.no_nav
             | imgui.WindowFlags_.no_saved_settings | imgui.WindowFlags_.no_docking)
    if imgui.begin("##notice", None, flags):
        imgui.text_colored(imgui.ImVec4(*ERROR), s.errors[-1])
        if imgui.small_button("Show errors"):
            focus(windows, "Errors")
            ui.notice_until = 0.0
        imgui.same_line()
        if imgui.small_button("Dismiss"):
            ui.notice_until = 0.0
    imgui.end()


def questions(session: Session, ui: UiState) -> None:
    """Modal questions: recover after a crash (at start), discard unsaved edits (before opening)."""
    from imgui_bundle import imgui
    s = session
    if ui.recovery_offered and not imgui.is_popup_open("Recover unsaved work?"):
        imgui.open_popup("Recover unsaved work?")
    if imgui.begin_popup_modal("Recover unsaved work?", None, imgui.WindowFlags_.always_auto_resize)[0]:
        imgui.text(s.recovery_reason)
        imgui.text_disabled(str(s.recovery_offer))
        if imgui.button("Recover"):
            ui.recovery_offered = False
            if s.load_project(str(s.recovery_offer)):
                s.recovery_offer.unlink(missing_ok=True)
            imgui.close_current_popup()
        imgui.same_line()
        if imgui.button("Discard"):
            ui.recovery_offered = False
            s.recovery_offer.unlink(missing_ok=True)
            imgui.close_current_popup()
        imgui.same_line()
        if imgui.button("Not now"):
            ui.recovery_offered = False
            imgui.close_current_popup()
        imgui.end_popup()
    if ui.pending_open and not imgui.is_popup_open("Discard unsaved edits?"):
        imgui.open_popup("Discard unsaved edits?")
    if imgui.begin_popup_modal("Discard unsaved edits?", None, imgui.WindowFlags_.always_auto_resize)[0]:
        imgui.text("The open project has edits that are not saved.")
        imgui.text(f"Open {' + '.join(ui.pending_open)} instead? (Undo brings the edits back.)")
        if imgui.button("Open"):
            paths, ui.pending_open = ui.pending_open, []
            actions.open_now(s, ui, paths)
            imgui.close_current_popup()
        imgui.same_line()
        if imgui.button("Cancel"):
            ui.pending_open = []
            imgui.close_current_popup()
        imgui.end_popup()
    if ui.show_keys:
        imgui.open_popup("Keys")
        ui.show_keys = False
    if imgui.begin_popup_modal("Keys", None, imgui.WindowFlags_.always_auto_resize)[0]:
        for key, what in KEYS:
            imgui.text(f"{key:14} {what}")
        if imgui.button("Close"):
            imgui.close_current_popup()
        imgui.end_popup()
