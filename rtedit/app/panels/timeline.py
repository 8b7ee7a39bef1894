"""Timeline: play, step, loop, speed and the frame slider of the base clip."""

from __future__ import annotations

from dataclasses import replace

from rtedit.app import actions
from rtedit.app.session import Session
from rtedit.app.ui_state import UiState
from rtedit.render.encode import frame_count


def draw(session: Session, ui: UiState) -> None:
    from imgui_bundle import imgui
    s, pb = session, ui.playback
    fps = actions.fps_of(s)
    n = frame_count(actions.duration(s), fps)
    if imgui.button("pause" if pb.playing else "play"):
        pb.playing = not pb.playing
    imgui.same_line()
    if imgui.button("<"):
        actions.step(s, ui, -1)
    imgui.same_line()
    if imgui.button(">"):
        actions.step(s, ui, 1)
    imgui.same_line()
    _, pb.loop = imgui.checkbox("loop", pb.loop)
    imgui.same_line()
    imgui.set_next_item_width(120)
    changed, speed = imgui.slider_float("speed", s.settings.playback.speed, 0.1, 2.0)
    if changed:
        s.set_settings(replace(s.settings, playback=replace(s.settings.playback, speed=float(speed))),
                       record_undo=False)
    imgui.same_line()
    imgui.text(f"frame {int(round(pb.time * fps))} / {max(n - 1, 0)}   {pb.time:6.2f} s")
    imgui.set_next_item_width(-1)
    changed, frame = imgui.slider_int("##frame", int(round(pb.time * fps)), 0, max(n - 1, 0))
    if changed:
        pb.time = frame / fps
        pb.playing = False
    if ui.range is not None and n > 1:  # the frame range ranged edits act on, over the base clip
        lo, hi = imgui.get_item_rect_min(), imgui.get_item_rect_max()
        a, b = (min(max(f, 0), n - 1) / (n - 1) for f in ui.range)
        imgui.get_window_draw_list().add_rect_filled(imgui.ImVec2(lo.x + a * (hi.x - lo.x), lo.y),
                                                     imgui.ImVec2(lo.x + b * (hi.x - lo.x), hi.y), 0x5030C0FF)
