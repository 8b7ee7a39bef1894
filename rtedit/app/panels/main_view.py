"""Main view: A, B and the result, with a camera toolbar.

Mouse over the view: left-drag orbits, middle-drag or shift+left-drag pans,
the wheel zooms; F frames all (Home and End stay the playhead's start and
end, as in the rest of the editor); keypad 1, 3, 7 look from the front, the
side and the top, as in Blender. The toolbar (and a right-click menu on the
view) has the presets of ``rtedit render --camera``, frame all, reset, follow
the characters or stay fixed, the frame-number overlay and, for particles,
their trails (``rtedit render --trails``).
"""

from __future__ import annotations

from rtedit.app import actions
from rtedit.app.session import Session
from rtedit.app.ui_state import UiState
from rtedit.render.particle_layer import ParticleLayer

PRESET_NAMES = (("three-quarter", "Three-quarter"), ("front", "Front"), ("side", "Side"), ("top", "Top"),
                ("back", "Back"))
KEYPAD_PRESETS = (("keypad1", "front"), ("keypad3", "side"), ("keypad7", "top"))


def draw(session: Session, ui: UiState) -> None:
    from imgui_bundle import imgui
    views = ui.views
    drawn = views.main_views_drawn if views is not None else []
    status = actions.status_text(session, ui) if drawn else "no motion open"
    imgui.text(f"{status}   {ui.fps():5.1f} fps")
    _toolbar(ui, drawn)
    avail = imgui.get_content_region_avail()
    if views is not None:
        views.main_size = (avail.x, max(avail.y - 4, 64))
    if not drawn or views.main is None or not ui.draw_views:
        return
    origin = imgui.get_cursor_screen_pos()
    views.show(views.main)
    imgui.set_cursor_screen_pos(origin)
    buttons = imgui.ButtonFlags_.mouse_button_left.value | imgui.ButtonFlags_.mouse_button_middle.value
    imgui.invisible_button("##mainview", imgui.ImVec2(*views.main.size), buttons)
    _mouse(ui, drawn[0], views.main.size)
    if imgui.begin_popup_context_item("##viewmenu"):
        _menu(ui, drawn)
        imgui.end_popup()
    _keys(ui, drawn)
    _labels(drawn, origin)


def _toolbar(ui: UiState, drawn) -> None:
    from imgui_bundle import imgui
    right = imgui.get_cursor_screen_pos().x + imgui.get_content_region_avail().x
    for i, (preset, text) in enumerate(PRESET_NAMES):
        if i:
            _wrap(right, text)
        if imgui.small_button(text):
            ui.camera.look(preset)
    _wrap(right, "Frame all (F)")
    if imgui.small_button("Frame all (F)"):
        ui.camera.reframe = True
    _wrap(right, "Reset")
    if imgui.small_button("Reset"):
        ui.camera.reset()
    _wrap(right, "Follow", check=True)
    follow = imgui.checkbox("Follow", ui.camera.follow)[1]
    if follow != ui.camera.follow:
        set_follow(ui, drawn, follow)
    _wrap(right, "Frame no.", check=True)
    ui.frame_overlay = imgui.checkbox("Frame no.", ui.frame_overlay)[1]
    scenes = ui.views.scenes if ui.views is not None else None
    if scenes is not None and any(isinstance(tr.layer, ParticleLayer) for v in drawn for tr in v.tracks):
        _wrap(right, "Trails", check=True)
        scenes.trails = imgui.checkbox("Trails", scenes.trails)[1]
        if imgui.is_item_hovered():
            imgui.set_tooltip("the trajectories of some particles and the path of the plume's top (Fig. 12)")


def _wrap(right: float, text: str, check: bool = False) -> None:
    """Stay on the toolbar's line when the next item fits before ``right``, else start a new one."""
    from imgui_bundle import imgui
    style = imgui.get_style()
    width = imgui.calc_text_size(text).x + 2 * style.frame_padding.x + (imgui.get_frame_height() if check else 0)
    if imgui.get_item_rect_max().x + style.item_spacing.x + width < right:
        imgui.same_line()


def _menu(ui: UiState, drawn) -> None:
    from imgui_bundle import imgui
    for preset, text in PRESET_NAMES:
        if imgui.menu_item(text, "", ui.camera.preset == preset)[0]:
            ui.camera.look(preset)
    imgui.separator()
    if imgui.menu_item("Frame all", "F", False)[0]:
        ui.camera.reframe = True
    if imgui.menu_item("Reset", "", False)[0]:
        ui.camera.reset()
    clicked, follow = imgui.menu_item("Follow the characters", "", ui.camera.follow)
    if clicked:
        set_follow(ui, drawn, follow)
    clicked, shown = imgui.menu_item("Frame number", "", ui.frame_overlay)
    if clicked:
        ui.frame_overlay = shown


def set_follow(ui: UiState, drawn, follow: bool) -> None:
    """Follow the characters (centred on them again) or stay fixed where the camera is now."""
    cam, scenes = ui.camera, ui.views.scenes if ui.views is not None else None
    now = drawn[0].camera_now if drawn else None
    if not follow and now is not None and scenes is not None and scenes.main_camera is not None:
        cam.pan = tuple(float(a - b) for a, b in zip(now.target, scenes.main_camera.target))
    elif follow:
        cam.pan = (0.0, cam.pan[1], 0.0)
    cam.follow = follow


def _mouse(ui: UiState, view, size) -> None:
    from imgui_bundle import imgui
    io = imgui.get_io()
    cam = ui.camera
    if imgui.is_item_active():
        dx, dy = io.mouse_delta.x, io.mouse_delta.y
        panning = imgui.is_mouse_down(imgui.MouseButton_.middle) or (
            io.key_shift and imgui.is_mouse_down(imgui.MouseButton_.left))
        if (dx or dy) and panning:
            now = view.camera_now or view.camera
            cam.pan_by(dx, dy, now.distance, now.fov, size[1])
        elif (dx or dy) and imgui.is_mouse_down(imgui.MouseButton_.left):
            cam.orbit(dx, dy)
    if imgui.is_item_hovered() and io.mouse_wheel:
        cam.dolly(io.mouse_wheel)


def _keys(ui: UiState, drawn) -> None:
    from imgui_bundle import imgui
    io = imgui.get_io()
    if io.want_text_input or not (imgui.is_window_hovered() or imgui.is_window_focused()):
        return
    if imgui.is_key_pressed(imgui.Key.f, False) and not io.key_ctrl:
        ui.camera.reframe = True
    for key, preset in KEYPAD_PRESETS:
        if imgui.is_key_pressed(getattr(imgui.Key, key), False):
            ui.camera.look(preset)


def _labels(views, origin) -> None:
    """Character labels over the main view, at the projected top of each character (in each view's cell:
    faces stand side by side in cells of their own)."""
    from imgui_bundle import imgui

    from rtedit.render.compose import label_places
    draw_list = imgui.get_window_draw_list()
    for view in views:
        vx, vy = view.viewport[:2]
        tracks = [tr for tr in view.tracks if tr.layer.label]
        widths = [imgui.calc_text_size(tr.layer.label).x for tr in tracks]
        for tr, (x, y) in zip(tracks, label_places(view, tracks, widths, imgui.get_text_line_height() + 2)):
            draw_list.add_text(imgui.ImVec2(origin.x + vx + x, origin.y + vy + y), 0xFFEEEEEE, tr.layer.label)

