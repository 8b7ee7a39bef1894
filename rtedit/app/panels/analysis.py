"""Analysis: per component what ``rtedit analyze`` prints (the paper's 4.3), as a table with bars.

Columns: share of the variance, style score, spread ratio, ``d_emotion`` and the
influence on each body region (Eq. 5, the style components as the emotion
subset). A bar shows each value against the largest magnitude in its column.
"""

from __future__ import annotations

from rtedit.app.session import Session
from rtedit.app.theme import SELECTED
from rtedit.app.ui_state import UiState
from rtedit.render.views import group_name

COLUMNS = (("explained_variance", "variance"), ("style_score", "style score"), ("spread_ratio", "spread"),
           ("d_emotion", "d_emotion"))


def columns(rows: list[dict]) -> list[tuple[str, str]]:
    """(key, heading) of the columns the rows hold, regions last."""
    keys = [c for c in COLUMNS if c[0] in rows[0]]
    return keys + [(k, k[len("d_region["):-1]) for k in rows[0] if k.startswith("d_region[")]


def draw(session: Session, ui: UiState) -> None:
    from imgui_bundle import imgui
    rows = session.results.analysis
    if not rows:
        imgui.text("analysing..." if session.working else "decompose a motion to see its components' figures")
        return
    cols = columns(rows)
    scale = {k: max(abs(r.get(k, 0.0)) for r in rows) or 1.0 for k, _ in cols}
    names = dict(session.settings.component_names)
    flags = imgui.TableFlags_.borders_inner_v | imgui.TableFlags_.row_bg | imgui.TableFlags_.scroll_x
    if not imgui.begin_table("analysis", len(cols) + 1, flags):
        return
    imgui.table_setup_column("component")
    for _, heading in cols:
        imgui.table_setup_column(heading)
    imgui.table_headers_row()
    selected = set()
    if ui.views is not None and ui.views.scenes.groups and ui.selected is not None \
            and ui.selected < len(ui.views.scenes.groups.components):
        selected = set(ui.views.scenes.groups.components[ui.selected])
    for r in rows:
        i = r["component"] - 1
        imgui.table_next_row()
        imgui.table_next_column()
        label = group_name([i]) + (f" {names[i]}" if i in names else "") + (" (style)" if r.get("style") else "")
        if i in selected:
            imgui.text_colored(imgui.ImVec4(*SELECTED), label)
        else:
            imgui.text(label)
        for key, _ in cols:
            imgui.table_next_column()
            value = r.get(key, 0.0)
            text = f"{100 * value:.1f} %" if key == "explained_variance" else f"{value:+.3f}"
            imgui.progress_bar(min(abs(value) / scale[key], 1.0), imgui.ImVec2(-1, 0), text)
    imgui.end_table()
    ui.probe["analysis_drawn"] = (len(rows), [heading for _, heading in cols])
