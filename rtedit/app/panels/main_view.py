"""Main view: A, B and the result, with orbit and zoom."""

from __future__ import annotations

from rtedit.app.session import Session
from rtedit.app.ui_state import UiState


def draw(session: Session, ui: UiState) -> None:
    from imgui_bundle import imgui
    views = ui.views
    avail = imgui.get_content_region_avail()
    if views is not None:
        views.main_size = (avail.x, max(avail.y - 24, 64))
    drawn = views.main_views_drawn if views is not None else []
    status = "no motion open" if not drawn else (
        "result: processed (what Export writes)" if session.processed_is_current else
        "result: PREVIEW, unprocessed (post-processing is running)" if session.working else "result: preview")
    imgui.text(f"{status}   {ui.fps():5.1f} fps" + (f"   {session.busy}..." if session.busy else ""))
    if not drawn or views.main is None or not ui.draw_views:
        return
    origin = imgui.get_cursor_screen_pos()
    views.show(views.main)
    if imgui.is_item_hovered():
        io = imgui.get_io()
        if imgui.is_mouse_dragging(imgui.MouseButton_.left):
            ui.camera_delta[0] -= io.mouse_delta.x * 0.3
            ui.camera_delta[1] += io.mouse_delta.y * 0.3
        if io.mouse_wheel:
            ui.camera_delta[2] *= 0.9 ** io.mouse_wheel
    _labels(drawn, origin)


def _labels(views, origin) -> None:
    """Character labels over the main view, at the projected top of each character."""
    from imgui_bundle import imgui

    from rtedit.render.compose import label_places
    draw_list = imgui.get_window_draw_list()
    tracks = [tr for tr in views[0].tracks if tr.layer.label]
    widths = [imgui.calc_text_size(tr.layer.label).x for tr in tracks]
    for tr, (x, y) in zip(tracks, label_places(views[0], tracks, widths, imgui.get_text_line_height() + 2)):
        draw_list.add_text(imgui.ImVec2(origin.x + x, origin.y + y), 0xFFEEEEEE, tr.layer.label)
