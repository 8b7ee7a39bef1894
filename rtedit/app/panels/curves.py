"""Curves: each component's edited curve ``c_i = w_i u_i' + o_i`` beside its unedited ``u_i(t)``.

Over the joined timeline, with the clips as bands (Fig. 3), the edit range
and the playhead. The selected component is drawn thicker and brighter and
the others dimmed. A click or left drag moves the playhead (in the base
clip); the wheel zooms, a right drag pans, *fit* shows everything.

Curves are decimated for display (:mod:`rtedit.app.plot_decimation`). While
the visible range holds at most two samples a pixel column they are drawn
exactly, as ImPlot lines. With more, each pixel column's extent (min to max)
is painted into an image, one span a column, shown with ``plot_image``: a
62,000-frame clip would otherwise be thousands of tall thin segments a
frame, which a software rasteriser draws at a few frames a second. The
image is painted again only when the view, the size, the edits or the
selection change, not while the playhead moves.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from rtedit.app.plot_decimation import (
    column_extents,
    minmax_columns,
    paint_spans,
    visible_samples,
)
from rtedit.app.session import Session
from rtedit.app.ui_state import UiState
from rtedit.errors import RteditError

CLIP_TINTS = (0x38E0904A, 0x3850C060)  # ImGui ABGR: blue, green, at 22 % opacity
MIN_SPAN = 10.0                         # frames: the closest zoom
DIM, UNEDITED = 0.3, 0.45               # alpha of unselected curves while one is selected; of an unedited curve


@dataclass
class CurvesCache:
    """What the panel keeps between frames.

    Attributes
    ----------
    key : tuple
        What ``sources`` were computed for: the model and the edit records.
    sources : ndarray of shape (n_frames, 2 k)
        ``u`` beside ``u'`` (the sources after the records, before the live
        weights and offsets).
    groups : list of list of int
        Model components of each shown component (grid cell).
    recorded : list of bool
        Per model component: do the records change it (``u' != u``)?
    computed : int
        How often ``sources`` were computed (tests check it does not happen every frame).
    lines_key : tuple
        The visible range and pixel width the lines or extents were made for.
    image : bool
        Painted extents (many samples a column) rather than lines.
    xs, ys : ndarray of shape (m, 2 k)
        The lines: :func:`minmax_columns` of ``sources``.
    lo, hi : ndarray of shape (columns, 2 k)
        The extents: :func:`column_extents` of ``sources``.
    paint_key : tuple
        What ``texture`` was painted for.
    painted : ndarray of shape (rows, columns), uint32
        Its texels (RGBA bytes), rows from the top.
    texture : moderngl.Texture or None
    fit : bool
        Show the whole timeline on the next frame.
    """

    key: tuple = ()
    sources: np.ndarray | None = None
    groups: list | None = None
    recorded: list | None = None
    computed: int = 0
    lines_key: tuple = ()
    image: bool = False
    xs: np.ndarray | None = None
    ys: np.ndarray | None = None
    lo: np.ndarray | None = None
    hi: np.ndarray | None = None
    paint_key: tuple = ()
    painted: np.ndarray | None = None
    texture: object = None
    fit: bool = False


def edited_sources(session: Session, cache: CurvesCache) -> CurvesCache:
    """``u`` and ``u'`` of the current state, recomputed only when the model or the records change.

    The live weights and offsets (slider drags) are applied when drawing, so
    a drag costs no replay.
    """
    s = session
    model = s.results.model
    key = (id(model), s.state.records)
    if cache.key == key:
        return cache
    u = model.sources_
    try:
        result = s.edited(replace(s.state, weights=(), offsets=()))
        u_edited, groups = result.sources, result.groups.components
    except RteditError:  # a record that no longer applies: shown unedited (the Errors panel has the reason)
        u_edited, groups = u, [[i] for i in range(u.shape[1])]
    cache.key, cache.groups, cache.computed = key, groups, cache.computed + 1
    cache.recorded = [not np.array_equal(u[:, i], u_edited[:, i]) for i in range(u.shape[1])]
    cache.sources = np.ascontiguousarray(np.concatenate([u, u_edited], axis=1), dtype=np.float64)
    cache.lines_key = ()
    return cache


def draw(session: Session, ui: UiState) -> None:
    from imgui_bundle import imgui, implot
    s = session
    model = s.results.model
    if model is None:
        return
    cache = ui.curves_cache = edited_sources(s, ui.curves_cache or CurvesCache())
    fd = model.data_
    n = cache.sources.shape[0]
    avail = imgui.get_content_region_avail()
    inputs = implot.get_input_map()
    saved = inputs.pan, inputs.fit
    inputs.pan, inputs.fit = imgui.MouseButton_.right, imgui.MouseButton_.middle  # the left button scrubs
    flags = implot.Flags_.no_box_select.value | implot.Flags_.no_menus.value
    if implot.begin_plot("components u_i(t)", imgui.ImVec2(avail.x, max(avail.y - 28, 80)), flags):
        last = float(max(n - 1, 1))
        implot.setup_axes("frame", "u", 0, implot.AxisFlags_.auto_fit.value | implot.AxisFlags_.range_fit.value)
        implot.setup_axis_limits(implot.ImAxis_.x1, 0.0, last,
                                 implot.Cond_.always.value if cache.fit else implot.Cond_.once.value)
        implot.setup_axis_limits_constraints(implot.ImAxis_.x1, 0.0, last)
        implot.setup_axis_zoom_constraints(implot.ImAxis_.x1, min(MIN_SPAN, last), last)
        implot.setup_legend(implot.Location_.east, implot.LegendFlags_.outside.value)
        cache.fit = False
        _shade_clips(implot, fd, ui)
        limits = implot.get_plot_limits()
        size = implot.get_plot_size()
        columns = max(int(size.x), 1)
        view = (limits.x.min, limits.x.max)
        lines_key = (cache.key, view, columns)
        if cache.lines_key != lines_key:
            a, b = visible_samples(n, *view)
            cache.image = b - a > 2 * columns and ui.views is not None
            if cache.image:
                cache.lo, cache.hi = column_extents(cache.sources, *view, columns)
            else:
                cache.xs, cache.ys = minmax_columns(cache.sources, *view, columns)
            cache.lines_key = lines_key
        _plot_curves(implot, s, cache, _selected(cache, ui), ui, limits, (columns, max(int(size.y), 1)))
        base = fd.frame_ranges[0]
        playhead = base[0] + ui.playback.time * fd.fps
        implot.plot_inf_lines("playhead", np.array([playhead]),
                              implot.Spec(line_color=imgui.ImVec4(1, 1, 1, 0.9), line_weight=1.5,
                                          flags=implot.ItemFlags_.no_legend.value))
        on_line = False
        if ui.range is not None:
            a, b = ui.range
            ch_a, a, hover_a = _drag_x(implot, 1, float(a))
            ch_b, b, hover_b = _drag_x(implot, 2, float(b))
            on_line = hover_a or hover_b
            if ch_a or ch_b:
                lo, hi = sorted((round(a), round(b)))
                ui.range = (max(0, lo), max(lo + 1, hi))
        _scrub(implot, imgui, ui, base, fd.fps, on_line)
        if ui.probe.get("enabled"):
            ui.probe["curves"]["playhead_px"] = implot.plot_to_pixels(playhead, 0.0).x
        implot.end_plot()
    inputs.pan, inputs.fit = saved
    if imgui.button("fit"):
        cache.fit = True
    imgui.same_line()
    use, _ = imgui.checkbox("limit edits to a frame range (drag the two lines)", ui.range is not None)
    if use and ui.range is None:
        a0, a1 = fd.frame_ranges[0]
        ui.range = (a0 + (a1 - a0) // 4, a0 + 3 * (a1 - a0) // 4)
    elif not use and imgui.is_item_clicked():
        ui.range = None
    imgui.same_line()
    imgui.text_disabled(("" if ui.range is None else f"{ui.range[0]}:{ui.range[1]}   ") +
                        "solid: edited w u_i' + o, faint: unedited u_i   click or drag: playhead   "
                        "wheel: zoom   right drag: pan")


def _selected(cache: CurvesCache, ui: UiState) -> list[int]:
    """Model components of the selected grid cell."""
    groups = cache.groups or []
    return groups[ui.selected] if ui.selected is not None and 0 <= ui.selected < len(groups) else []


def _styles(session: Session, cache: CurvesCache, selected: list[int]):
    """What to draw, in order: (component, kind, source column, w, o, colour RGBA, weight).

    Per component its edited curve and, when edits change it, the unedited
    one beside it, faint, under it; the selected components last, thicker
    and brighter, the others dimmed.
    """
    from imgui_bundle import implot
    k = cache.sources.shape[1] // 2
    st = session.state
    w = np.asarray(st.weights, dtype=np.float64) if len(st.weights) == k else np.ones(k)
    o = np.asarray(st.offsets, dtype=np.float64) if len(st.offsets) == k else np.zeros(k)
    out = []
    for i in sorted(range(k), key=lambda i: i in selected):
        c = implot.get_colormap_color(i)
        on = bool(selected) and i in selected
        strong = not selected or on
        bright = 0.35 if on else 0.0  # towards white
        rgb = tuple(v + (1.0 - v) * bright for v in (c.x, c.y, c.z))
        if cache.recorded[i] or w[i] != 1.0 or o[i] != 0.0:
            out.append((i, "original", i, 1.0, 0.0, (*rgb, UNEDITED if strong else DIM * UNEDITED), 1.0))
        out.append((i, "edited", k + i, w[i], o[i], (*rgb, 1.0 if strong else DIM), 3.0 if on else 1.5))
    return out


def _plot_curves(implot, session: Session, cache: CurvesCache, selected: list[int], ui: UiState, limits,
                 size) -> None:
    """The curves as lines or as a painted image, with one legend entry a component."""
    from imgui_bundle import imgui
    styles = _styles(session, cache, selected)
    probe = ui.probe.get("enabled")
    lines = []
    if cache.image:
        for i in sorted({st[0] for st in styles}):  # legend entries (toggling one hides its curves)
            c = next(st[5] for st in styles if st[0] == i and st[1] == "edited")
            implot.plot_dummy(f"u{i + 1}", implot.Spec(line_color=imgui.ImVec4(*c[:3], 1.0)))
        shown = [st for st in styles if _shown(implot, st[0])]
        extents = []
        for i, kind, column, w, o, colour, weight in shown:
            empty = ~np.isfinite(cache.lo[:, column])  # columns without samples stay empty, whatever w is
            a, b = w * cache.lo[:, column] + o, w * cache.hi[:, column] + o
            lo, hi = np.where(empty, np.inf, np.minimum(a, b)), np.where(empty, -np.inf, np.maximum(a, b))
            extents.append((lo, hi))
            if probe:
                lines.append({"component": i, "kind": kind, "colour": colour, "weight": weight, "mode": "image",
                              "lo": lo, "hi": hi})
        _fit_to(implot, imgui, limits, extents)
        _plot_image(implot, imgui, cache, ui, shown, extents, limits, size)
    else:
        for i, kind, column, w, o, colour, weight in styles:
            xs = np.ascontiguousarray(cache.xs[:, column])
            ys = np.ascontiguousarray(w * cache.ys[:, column] + o)
            implot.plot_line(f"u{i + 1}", xs, ys, implot.Spec(line_color=imgui.ImVec4(*colour), line_weight=weight))
            if probe:
                lines.append({"component": i, "kind": kind, "colour": colour, "weight": weight, "mode": "lines",
                              "xs": xs, "ys": ys})
    if probe:
        pos = implot.get_plot_pos()
        ui.probe["curves"] = {"lines": lines, "view": (limits.x.min, limits.x.max), "columns": size[0],
                              "rows": size[1], "plot_pos": (pos.x, pos.y), "selected": list(selected),
                              "edited_computed": cache.computed, "painted": cache.painted if cache.image else None}


def _shown(implot, component: int) -> bool:
    """Is the component's legend entry on (a click on it hides the curves)?"""
    from imgui_bundle.implot import internal
    item = internal.get_item(f"u{component + 1}")
    return item is None or item.show


def _fit_to(implot, imgui, limits, extents) -> None:
    """Two invisible points at the painted curves' lowest and highest values, for the y axis to fit."""
    finite = [e[np.isfinite(e)] for pair in extents for e in pair]
    values = np.concatenate(finite) if finite else np.zeros(0)
    if values.size:
        xs = np.array([limits.x.min, limits.x.max])
        implot.plot_line("##fit", xs, np.array([values.min(), values.max()]),
                         implot.Spec(line_color=imgui.ImVec4(0, 0, 0, 0), flags=implot.ItemFlags_.no_legend.value))


def _plot_image(implot, imgui, cache: CurvesCache, ui: UiState, shown, extents, limits, size) -> None:
    """Paint the extents into the plot-sized image (again only when something in it changed) and show it."""
    columns, rows = size
    y0, y1 = limits.y.min, limits.y.max
    key = (cache.lines_key, y0, y1, rows, tuple((st[1:3], st[3], st[4], st[5], st[6]) for st in shown))
    if cache.texture is None or cache.texture.size != (columns, rows):
        if cache.texture is not None:
            cache.texture.release()
        cache.texture = ui.views.ctx.texture((columns, rows), 4)
        cache.texture.filter = (ui.views.ctx.NEAREST, ui.views.ctx.NEAREST)
        cache.paint_key = ()
    if cache.paint_key != key:
        image = np.zeros((rows, columns), np.uint32)
        per_row = rows / max(y1 - y0, 1e-12)
        for (lo, hi), st in zip(extents, shown):
            r, g, b, a = (round(255 * min(max(v, 0.0), 1.0)) for v in st[5])
            half = st[6] / 2
            paint_spans(image, (y1 - hi) * per_row - half, (y1 - lo) * per_row + half,
                        np.uint32(r | g << 8 | b << 16 | a << 24))
        cache.texture.write(image.tobytes())
        cache.paint_key, cache.painted = key, image
    implot.plot_image("##curves", imgui.ImTextureRef(cache.texture.glo), implot.Point(limits.x.min, y0),
                      implot.Point(limits.x.max, y1))


def _scrub(implot, imgui, ui: UiState, base, fps: float, on_line: bool) -> None:
    """A click or a left drag in the plot puts the playhead there (clamped to the base clip)."""
    left = imgui.MouseButton_.left
    if implot.is_plot_hovered() and imgui.is_mouse_clicked(left) and not on_line:
        ui.curves_scrub = True
    if not ui.curves_scrub:
        return
    if not imgui.is_mouse_down(left):
        ui.curves_scrub = False
        return
    frame = implot.get_plot_mouse_pos().x - base[0]
    ui.playback.playing = False
    ui.playback.time = float(np.clip(round(frame), 0, max(base[1] - base[0] - 1, 0))) / fps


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


def _drag_x(implot, ident: int, x: float) -> tuple[bool, float, bool]:
    """A draggable range edge: (changed, x, hovered or held)."""
    from imgui_bundle import imgui
    out = implot.drag_line_x(ident, x, imgui.ImVec4(1, 0.8, 0.2, 1), 2.0, 0, False, False, False)
    changed, x, _clicked, hovered, held = out
    return changed, x, bool(hovered or held)
