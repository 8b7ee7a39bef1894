"""Components: the grid of component motions (Fig. 4); hover for figures, click to select."""

from __future__ import annotations

from rtedit.app.session import Session
from rtedit.app.theme import SELECTED_ABGR, TEXT_ABGR
from rtedit.app.ui_state import UiState
from rtedit.render.views import group_name


def fit_title(title: str, width: float, measure) -> str:
    """``title`` shortened with an ellipsis to fit ``width`` pixels (cells are small at k = 8 and more)."""
    if measure(title) <= width:
        return title
    for cut in range(len(title) - 1, 0, -1):
        short = title[:cut].rstrip() + "..."
        if measure(short) <= width:
            return short
    return ""


def draw(session: Session, ui: UiState) -> None:
    from imgui_bundle import imgui
    s, views = session, ui.views
    avail = imgui.get_content_region_avail()
    if views is not None:
        views.grid_size = (avail.x, avail.y)
    if s.results.model is None:
        imgui.text("decomposing..." if s.working else "open a motion to see its components")
        return
    if views is None or not views.scenes.grid or views.grid is None:
        imgui.text("the grid shows point-based models (points or markers)")
        return
    if not ui.draw_views:
        return
    origin = imgui.get_cursor_screen_pos()
    views.show(views.grid)
    draw_list = imgui.get_window_draw_list()
    grid = views.scenes.grid
    names = dict(s.settings.component_names)
    groups = views.scenes.groups.components
    for cell, v in enumerate(grid):
        x, y, w, h = v.viewport
        title = v.title
        if cell < len(groups) and any(m in names for m in groups[cell]):
            title += "  " + " + ".join(names[m] for m in groups[cell] if m in names)
        if cell == ui.selected:
            draw_list.add_rect(imgui.ImVec2(origin.x + x + 1, origin.y + y + 1),
                               imgui.ImVec2(origin.x + x + w - 1, origin.y + y + h - 1), SELECTED_ABGR, rounding=0.0,
                               thickness=2.0)
        colour = SELECTED_ABGR if cell == ui.selected else TEXT_ABGR
        title = fit_title(title, w - 12, lambda t: imgui.calc_text_size(t).x)
        draw_list.add_text(imgui.ImVec2(origin.x + x + 6, origin.y + y + 4), colour, title)
        ui.probe.setdefault("grid_titles", {})[cell] = (title, imgui.calc_text_size(title).x, w)
    if not imgui.is_item_hovered():
        return
    mouse = imgui.get_io().mouse_pos
    x, y = mouse.x - origin.x, mouse.y - origin.y
    for cell, v in enumerate(grid):
        vx, vy, vw, vh = v.viewport
        if not (vx <= x < vx + vw and vy <= y < vy + vh):
            continue
        if cell < len(groups):
            members = groups[cell]
            score = "" if s.results.scores is None else \
                f", style score {max(s.results.scores[i] for i in members):.2f}"
            share = 100 * s.results.model.explained_variance_[members].sum()
            imgui.set_tooltip(f"component {group_name(members)}: {share:.1f} % of the variance{score}"
                              "\nclick to select")
            if imgui.is_mouse_clicked(imgui.MouseButton_.left):
                ui.selected = cell
        else:
            imgui.set_tooltip("reconstruction from all components")
