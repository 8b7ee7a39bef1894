"""Curves: the sources u_i(t) over the joined timeline, the clips as bands (Fig. 3), the edit range."""

from __future__ import annotations

import numpy as np

from rtedit.app.session import Session
from rtedit.app.ui_state import UiState

CLIP_TINTS = (0x38E0904A, 0x3850C060)  # ImGui ABGR: blue, green, at 22 % opacity


def draw(session: Session, ui: UiState) -> None:
    from imgui_bundle import imgui, implot
    s = session
    model = s.results.model
    if model is None:
        return
    u = model.sources_
    avail = imgui.get_content_region_avail()
    if implot.begin_plot("components u_i(t)", imgui.ImVec2(avail.x, max(avail.y - 28, 80))):
        implot.setup_axes("frame", "u")
        implot.setup_legend(implot.Location_.east, implot.LegendFlags_.outside.value)
        _shade_clips(implot, model.data_, ui)
        for i in range(u.shape[1]):
            implot.plot_line(f"u{i + 1}", np.ascontiguousarray(u[:, i]))
        implot.plot_inf_lines("playhead", np.array([ui.playback.time * model.data_.fps]))
        if ui.range is not None:
            a, b = ui.range
            ch_a, a = _drag_x(implot, 1, float(a))
            ch_b, b = _drag_x(implot, 2, float(b))
            if ch_a or ch_b:
                lo, hi = sorted((int(round(a)), int(round(b))))
                ui.range = (max(0, lo), max(lo + 1, hi))
        implot.end_plot()
    use, _ = imgui.checkbox("limit edits to a frame range (drag the two lines)", ui.range is not None)
    if use and ui.range is None:
        a0, a1 = model.data_.frame_ranges[0]
        ui.range = (a0 + (a1 - a0) // 4, a0 + 3 * (a1 - a0) // 4)
    elif not use and imgui.is_item_clicked():
        ui.range = None
    if ui.range is not None:
        imgui.same_line()
        imgui.text(f"{ui.range[0]}:{ui.range[1]}")


def _shade_clips(implot, fd, ui: UiState) -> None:
    """The joined clips' frame ranges as tinted bands behind the curves, named (the paper's Fig. 3)."""
    from imgui_bundle import imgui
    limits = implot.get_plot_limits()
    implot.push_plot_clip_rect()
    draw_list = implot.get_plot_draw_list()
    bands = []
    for c, (a, b) in enumerate(fd.frame_ranges):
        top_left = implot.plot_to_pixels(float(a), limits.y.max)
        bottom_right = implot.plot_to_pixels(float(b), limits.y.min)
        draw_list.add_rect_filled(top_left, bottom_right, CLIP_TINTS[c % len(CLIP_TINTS)])
        draw_list.add_text(imgui.ImVec2(top_left.x + 4, top_left.y + 2), 0xFFD0D0D0, f"{fd.names[c]} {a}:{b}")
        bands.append((top_left.x, top_left.y, bottom_right.x, bottom_right.y))
    implot.pop_plot_clip_rect()
    ui.probe["clip_bands"] = bands


def _drag_x(implot, ident: int, x: float) -> tuple[bool, float]:
    from imgui_bundle import imgui
    out = implot.drag_line_x(ident, x, imgui.ImVec4(1, 0.8, 0.2, 1), 2.0)
    return (out[0], out[1]) if isinstance(out, tuple) else (False, x)
