"""Analysis: per component what ``rtedit analyze`` prints (the paper's 4.3), as a table with bars.

Columns: share of the variance, style score, spread ratio, ``d_emotion`` and the
influence on each body region (Eq. 5, the style components as the emotion
subset). A bar shows each value against the largest magnitude in its column.
"""

from __future__ import annotations

from rtedit.app.session import Session
from rtedit.app.theme import SELECTED_ABGR
from rtedit.app.ui_state import UiState
from rtedit.render.views import group_name

COLUMNS = (("explained_variance", "variance"), ("style_score", "style score"), ("spread_ratio", "spread"),
           ("d_emotion", "d_emotion"))


def columns(rows: list[dict]) -> list[tuple[str, str]]:
    """(key, heading) of the columns the rows hold, regions last."""
    keys = [c for c in COLUMNS if c[0] in rows[0]]
    return keys + [(k, k[len("d_region["):-1]) for k in rows[0] if k.startswith("d_region[")]


NAME_WIDTH = 150   # pixels of the component column
CELL_WIDTH = 96    # pixels of each figure's column
BAR_ABGR = 0x66D08040
TEXT_ABGR = 0xFFE6E4E1


def draw(session: Session, ui: UiState) -> None:
    """A table drawn straight into the window's draw list (ImGui tables and progress bars
    cost the editor about 3 ms a frame on a software rasteriser)."""
    from imgui_bundle import imgui
    rows = session.results.analysis
    if not rows:
        imgui.text("analysing..." if session.working else "decompose a motion to see its components' figures")
        return
    cols = columns(rows)
    scale = {k: max(abs(r.get(k, 0.0)) for r in rows) or 1.0 for k, _ in cols}
    names = dict(session.settings.component_names)
    selected = set()
    if ui.views is not None and ui.views.scenes.groups and ui.selected is not None \
            and ui.selected < len(ui.views.scenes.groups.components):
        selected = set(ui.views.scenes.groups.components[ui.selected])
    line = imgui.get_text_line_height_with_spacing()
    origin = imgui.get_cursor_screen_pos()
    draw_list = imgui.get_window_draw_list()
    draw_list.add_text(origin, TEXT_ABGR, "component")
    for c, (_, heading) in enumerate(cols):
        draw_list.add_text(imgui.ImVec2(origin.x + NAME_WIDTH + c * CELL_WIDTH, origin.y), TEXT_ABGR, heading)
    for row, r in enumerate(rows):
        i = r["component"] - 1
        y = origin.y + (row + 1) * line
        label = group_name([i]) + (f" {names[i]}" if i in names else "") + (" (style)" if r.get("style") else "")
        draw_list.add_text(imgui.ImVec2(origin.x, y), SELECTED_ABGR if i in selected else TEXT_ABGR, label)
        for c, (key, _) in enumerate(cols):
            x = origin.x + NAME_WIDTH + c * CELL_WIDTH
            value = r.get(key, 0.0)
            bar = (CELL_WIDTH - 8) * min(abs(value) / scale[key], 1.0)
            draw_list.add_rect_filled(imgui.ImVec2(x, y + 1), imgui.ImVec2(x + bar, y + line - 2), BAR_ABGR)
            text = f"{100 * value:.1f} %" if key == "explained_variance" else f"{value:+.3f}"
            draw_list.add_text(imgui.ImVec2(x + 3, y), TEXT_ABGR, text)
    imgui.dummy(imgui.ImVec2(NAME_WIDTH + len(cols) * CELL_WIDTH, (len(rows) + 1) * line))
    ui.probe["analysis_drawn"] = (len(rows), [heading for _, heading in cols])
