"""Timeline: play, step, loop, speed, and a zoomable ruler of the joined timeline.

The ruler shows frame numbers and seconds, the joined clips as tinted
bands (the base clip first), the ranged-edit range and the playhead, which
plays in the base clip. A click or left drag moves the playhead; the wheel
zooms about the mouse, a right (or middle) drag or shift+wheel pans; the
strip below shows the whole timeline with the view in it (drag it, or
click where to look). While playing, the view pages along with the playhead.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from rtedit.app import actions
from rtedit.app.session import Session
from rtedit.app.ui_state import UiState
from rtedit.render.encode import frame_count

CLIP_TINTS = (0xA0E0904A, 0xA050C060)  # ImGui ABGR: the Curves panel's blue and green, stronger
RANGE_FILL, RANGE_EDGE = 0x6030C0FF, 0xFF30C0FF  # orange
PLAYHEAD = 0xFFFFFFFF
RULER, LANE, OVERVIEW = 36.0, 22.0, 12.0  # heights in pixels: ruler (ticks and two label rows), clips, overview
MIN_SPAN = 10.0           # frames across the ruler at the closest zoom
ZOOM_STEP = 0.8           # span factor per wheel notch
FRAME_STEPS = (1, 2, 5)   # ticks at these times a power of ten frames
TIME_STEPS = (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 15, 30, 60, 120, 300, 600, 1800, 3600)


def draw(session: Session, ui: UiState) -> None:
    from imgui_bundle import imgui
    s, pb = session, ui.playback
    fps = actions.fps_of(s)
    n = frame_count(actions.duration(s), fps)
    if imgui.button(("pause" if pb.playing else "play") + "###play", imgui.ImVec2(imgui.get_frame_height() * 2.4, 0)):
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
    imgui.text(f"frame {round(pb.time * fps)} / {max(n - 1, 0)}   {pb.time:6.2f} s")
    clips = _clips(s, n)
    total = clips[-1][2] if clips else 0
    if total < 2:
        return
    imgui.same_line()
    if imgui.button("-##zoom"):
        _zoom(ui, total, 1 / ZOOM_STEP ** 2, 0.5)
    imgui.same_line()
    if imgui.button("+##zoom"):
        _zoom(ui, total, ZOOM_STEP ** 2, 0.5)
    imgui.same_line()
    if imgui.button("fit##zoom"):
        ui.timeline_view = None
    ruler(s, ui, clips, fps)


def _clips(session: Session, base_frames: int) -> list[tuple[str, int, int]]:
    """(name, start, stop) of the joined timeline's clips; the base clip alone before a decomposition."""
    model = session.results.model
    if model is not None:
        fd = model.data_
        return [(name, int(a), int(b)) for name, (a, b) in zip(fd.names, fd.frame_ranges)]
    return [(session.names[0], 0, base_frames)] if session.names and base_frames > 0 else []


def view_of(ui: UiState, total: int) -> tuple[float, float]:
    """The frames the ruler spans, within ``[0, total - 1]`` and at least ``MIN_SPAN`` (or all) wide."""
    last = float(total - 1)
    if ui.timeline_view is None:
        return 0.0, last
    v0, v1 = ui.timeline_view
    span = min(max(v1 - v0, min(MIN_SPAN, last)), last)
    v0 = min(max(v0, 0.0), last - span)
    return v0, v0 + span


def _set_view(ui: UiState, total: int, v0: float, v1: float) -> None:
    ui.timeline_view = (v0, v1)
    v0, v1 = view_of(ui, total)
    ui.timeline_view = None if v0 <= 0 and v1 >= total - 1 else (v0, v1)


def _zoom(ui: UiState, total: int, factor: float, at: float) -> None:
    """Zoom by ``factor`` (of the span) about the point ``at`` (0..1 across the ruler)."""
    v0, v1 = view_of(ui, total)
    pivot = v0 + at * (v1 - v0)
    span = min(max((v1 - v0) * factor, min(MIN_SPAN, total - 1)), total - 1)
    _set_view(ui, total, pivot - at * span, pivot - at * span + span)


def _pan(ui: UiState, total: int, frames: float) -> None:
    v0, v1 = view_of(ui, total)
    _set_view(ui, total, v0 + frames, v1 + frames)


def nice_step(span: float, pixels: float, min_gap: float, steps) -> float:
    """The smallest step in ``steps`` (times powers of ten when they run out) whose ticks are ``min_gap`` apart."""
    need = span * min_gap / max(pixels, 1.0)
    for step in steps:
        if step >= need:
            return step
    scale = 10.0 ** np.ceil(np.log10(need / steps[-1]))
    return next(step * scale for step in steps if step * scale >= need)


def frame_ticks(v0: float, v1: float, pixels: float, min_gap: float) -> list[int]:
    """Frames of the labelled ticks in ``[v0, v1]``: a 1-2-5 step at least ``min_gap`` pixels apart."""
    step = int(nice_step(v1 - v0, pixels, min_gap, FRAME_STEPS))
    return list(range(int(np.ceil(v0 / step)) * step, int(np.floor(v1)) + 1, step))


def time_ticks(v0: float, v1: float, fps: float, pixels: float, min_gap: float) -> list[float]:
    """Seconds (``frame / fps``) of the time labels in ``[v0, v1]``, at a round step."""
    step = nice_step((v1 - v0) / fps, pixels, min_gap, TIME_STEPS)
    first, last = int(np.ceil(v0 / fps / step - 1e-9)), int(np.floor(v1 / fps / step + 1e-9))
    return [round(i * step, 6) for i in range(first, last + 1)]


def time_label(seconds: float, step: float | None = None) -> str:
    digits = 0 if step is None or step >= 1 else 1 if step >= 0.1 else 2
    return f"{seconds:.{digits}f} s"


def ruler(session: Session, ui: UiState, clips, fps: float) -> None:
    """The ruler and clip lane (one widget, ``##frame``) and the overview strip below it."""
    from imgui_bundle import imgui
    pb = ui.playback
    total = clips[-1][2]
    base0, base1 = clips[0][1], clips[0][2]
    playhead = base0 + pb.time * fps
    io = imgui.get_io()
    width = max(imgui.get_content_region_avail().x, 50.0)
    v0, v1 = view_of(ui, total)
    if pb.playing and not v0 <= playhead <= v1:  # page along with the playhead
        span = v1 - v0
        _set_view(ui, total, playhead - 0.05 * span, playhead + 0.95 * span)
        v0, v1 = view_of(ui, total)

    top_left = imgui.get_cursor_screen_pos()
    buttons = (imgui.ButtonFlags_.mouse_button_left | imgui.ButtonFlags_.mouse_button_right
               | imgui.ButtonFlags_.mouse_button_middle)
    imgui.invisible_button("##frame", imgui.ImVec2(width, RULER + LANE), buttons)
    x0, y0 = top_left.x, top_left.y
    x1, y1 = x0 + width, y0 + RULER + LANE
    per_pixel = (v1 - v0) / width

    def to_px(frame: float) -> float:
        return x0 + (frame - v0) / (v1 - v0) * width

    if imgui.is_item_hovered():
        imgui.set_item_key_owner(imgui.Key.mouse_wheel_y)  # the wheel zooms here; it does not scroll the window
        imgui.set_item_key_owner(imgui.Key.mouse_wheel_x)
        at = min(max((io.mouse_pos.x - x0) / width, 0.0), 1.0)
        if io.mouse_wheel and not io.key_shift:
            _zoom(ui, total, ZOOM_STEP ** io.mouse_wheel, at)
        pan = io.mouse_wheel_h or (io.mouse_wheel if io.key_shift else 0.0)
        if pan:
            _pan(ui, total, -0.1 * pan * (v1 - v0))
    if imgui.is_item_activated():
        ui.timeline_drag = "scrub" if imgui.is_mouse_down(imgui.MouseButton_.left) else "pan"
    if imgui.is_item_active():
        if ui.timeline_drag == "scrub":
            frame = v0 + (io.mouse_pos.x - x0) * per_pixel
            pb.playing = False
            pb.time = float(np.clip(round(frame) - base0, 0, max(base1 - base0 - 1, 0))) / fps
        elif ui.timeline_drag == "pan" and io.mouse_delta.x:
            _pan(ui, total, -io.mouse_delta.x * per_pixel)
    elif ui.timeline_drag in ("scrub", "pan"):
        ui.timeline_drag = ""
    v0, v1 = view_of(ui, total)
    per_pixel = (v1 - v0) / width

    dl = imgui.get_window_draw_list()
    dl.push_clip_rect(imgui.ImVec2(x0, y0), imgui.ImVec2(x1, y1), True)
    dl.add_rect_filled(imgui.ImVec2(x0, y0), imgui.ImVec2(x1, y1), imgui.get_color_u32(imgui.Col_.frame_bg))
    lane = (y0 + RULER, y1)
    probe_clips = []
    for c, (name, a, b) in enumerate(clips):
        pa, pb_ = to_px(a), to_px(b)
        probe_clips.append((pa, pb_, name))
        if pb_ < x0 or pa > x1:
            continue
        dl.add_rect_filled(imgui.ImVec2(pa, lane[0]), imgui.ImVec2(pb_, lane[1]), CLIP_TINTS[c % len(CLIP_TINTS)])
        dl.add_line(imgui.ImVec2(pa, y0), imgui.ImVec2(pa, y1), 0xFFD0D0D0)
        dl.add_text(imgui.ImVec2(max(pa, x0) + 4, lane[0] + 3), 0xFFFFFFFF, f"{name} {a}:{b}")
    range_px = None
    if ui.range is not None:
        a, b = ui.range
        range_px = (to_px(a), to_px(b))
        dl.add_rect_filled(imgui.ImVec2(range_px[0], lane[0]), imgui.ImVec2(range_px[1], lane[1]), RANGE_FILL)
        dl.add_rect_filled(imgui.ImVec2(range_px[0], lane[1] - 3), imgui.ImVec2(range_px[1], lane[1]), RANGE_EDGE)
        for p in range_px:
            dl.add_line(imgui.ImVec2(p, y0 + RULER * 0.5), imgui.ImVec2(p, y1), RANGE_EDGE, 2.0)

    # The ruler: frame numbers on ticks, seconds in the row below.
    text = imgui.get_color_u32(imgui.Col_.text)
    faint = imgui.get_color_u32(imgui.Col_.text_disabled)
    line_h = imgui.get_text_line_height()
    label_gap = imgui.calc_text_size(str(total)).x + 18
    ticks = frame_ticks(v0, v1, width, label_gap)
    step = ticks[1] - ticks[0] if len(ticks) > 1 else 1
    minor = step // 5 if step % 5 == 0 and step >= 5 else step // 2 if step % 2 == 0 else 0
    if minor and width * minor / (v1 - v0) >= 4:
        for f in range(int(np.ceil(v0 / minor)) * minor, int(v1) + 1, minor):
            dl.add_line(imgui.ImVec2(to_px(f), y0), imgui.ImVec2(to_px(f), y0 + 4), faint)
    probe_ticks = []
    for f in ticks:
        p = to_px(f)
        dl.add_line(imgui.ImVec2(p, y0), imgui.ImVec2(p, y0 + 8), text)
        dl.add_text(imgui.ImVec2(p + 3, y0 + 1), text, str(f))
        probe_ticks.append((p, f, str(f)))
    t_gap = imgui.calc_text_size(time_label(total / fps, 0.01)).x + 18
    seconds = time_ticks(v0, v1, fps, width, t_gap)
    t_step = seconds[1] - seconds[0] if len(seconds) > 1 else 1.0
    probe_times = []
    for t in seconds:
        p = to_px(t * fps)
        label = time_label(t, t_step)
        dl.add_line(imgui.ImVec2(p, y0 + RULER - 6), imgui.ImVec2(p, y0 + RULER), faint)
        dl.add_text(imgui.ImVec2(p + 3, y0 + RULER - line_h - 1), faint, label)
        probe_times.append((p, t, label))
    ph = to_px(playhead)
    dl.add_line(imgui.ImVec2(ph, y0), imgui.ImVec2(ph, y1), PLAYHEAD, 2.0)
    dl.add_triangle_filled(imgui.ImVec2(ph - 5, y0), imgui.ImVec2(ph + 5, y0), imgui.ImVec2(ph, y0 + 7), PLAYHEAD)
    dl.pop_clip_rect()
    if imgui.is_item_hovered() and not imgui.is_item_active():
        f = round(v0 + (io.mouse_pos.x - x0) * per_pixel)
        imgui.set_tooltip(f"frame {f}   {f / fps:.2f} s\nclick or drag: playhead   wheel: zoom   "
                          "right drag or shift+wheel: pan")

    overview = _overview(ui, clips, total, width, (v0, v1), playhead)
    ui.probe["timeline"] = {"rect": (x0, y0, x1, y1), "view": view_of(ui, total), "frames_per_pixel": per_pixel,
                            "clips_lane": lane, "clips": probe_clips, "range_px": range_px, "playhead_px": ph,
                            "ticks": probe_ticks, "time_ticks": probe_times, "overview": overview}


def _overview(ui: UiState, clips, total: int, width: float, view, playhead: float) -> tuple:
    """The whole timeline in a thin strip with the shown part boxed: drag the box, or click to look there."""
    from imgui_bundle import imgui
    io = imgui.get_io()
    top_left = imgui.get_cursor_screen_pos()
    imgui.invisible_button("##overview", imgui.ImVec2(width, OVERVIEW))
    x0, y0 = top_left.x, top_left.y
    x1, y1 = x0 + width, y0 + OVERVIEW
    last = total - 1

    def to_px(frame: float) -> float:
        return x0 + frame / last * width

    v0, v1 = view
    if imgui.is_item_activated():
        inside = to_px(v0) <= io.mouse_pos.x <= to_px(v1)
        ui.timeline_drag = "overview"
        if not inside:  # centre the view where clicked
            centre = (io.mouse_pos.x - x0) / width * last
            _set_view(ui, total, centre - (v1 - v0) / 2, centre + (v1 - v0) / 2)
    if imgui.is_item_active() and ui.timeline_drag == "overview" and io.mouse_delta.x:
        _pan(ui, total, io.mouse_delta.x / width * last)
    elif not imgui.is_item_active() and ui.timeline_drag == "overview":
        ui.timeline_drag = ""
    v0, v1 = view_of(ui, total)
    dl = imgui.get_window_draw_list()
    dl.add_rect_filled(imgui.ImVec2(x0, y0), imgui.ImVec2(x1, y1), imgui.get_color_u32(imgui.Col_.frame_bg))
    for c, (_, a, b) in enumerate(clips):
        dl.add_rect_filled(imgui.ImVec2(to_px(a), y0 + 2), imgui.ImVec2(to_px(b), y1 - 2),
                           CLIP_TINTS[c % len(CLIP_TINTS)])
    if ui.range is not None:
        dl.add_rect_filled(imgui.ImVec2(to_px(ui.range[0]), y0 + 2), imgui.ImVec2(to_px(ui.range[1]), y1 - 2),
                           RANGE_FILL)
    dl.add_line(imgui.ImVec2(to_px(playhead), y0), imgui.ImVec2(to_px(playhead), y1), PLAYHEAD)
    dl.add_rect(imgui.ImVec2(to_px(v0), y0), imgui.ImVec2(max(to_px(v1), to_px(v0) + 3), y1), 0xFFFFFFFF,
                thickness=1.5)
    return x0, y0, x1, y1
