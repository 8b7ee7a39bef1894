"""Weights: per component a name, scale and offset sliders, and mute / solo toggles.

Each component takes a few short rows, so that the panel fits a narrow dock
(1280x720 leaves it about 430 pixels) and scrolls instead of cutting controls off.
"""

from __future__ import annotations

from dataclasses import replace

from rtedit.app import actions
from rtedit.app.session import Session
from rtedit.app.ui_state import UiState
from rtedit.app.theme import SELECTED
from rtedit.edit.settings import named


def draw(session: Session, ui: UiState) -> None:
    from imgui_bundle import imgui
    s = session
    k = len(s.state.weights)
    if not k:
        imgui.text("decomposing..." if s.working else "no decomposition yet")
        return
    suggested = s.suggested_components()
    selected = actions.selected_members(s, ui)
    names = dict(s.settings.component_names)
    for i in range(k):
        imgui.push_id(f"c{i}")
        is_selected = i in selected
        label = f"component {i + 1}" + ("  (style)" if i in suggested else "")
        if is_selected:
            imgui.push_style_color(imgui.Col_.text, imgui.ImVec4(*SELECTED))
        clicked, _ = imgui.selectable(f"{label}##select", is_selected, 0, imgui.ImVec2(150, 0))
        if is_selected:
            imgui.pop_style_color()
        if clicked:
            ui.selected = actions.shown_of(s, ui, i)
        imgui.same_line()
        imgui.set_next_item_width(-1)
        changed, name = imgui.input_text_with_hint(f"##name{i + 1}", "name", names.get(i, ""))
        actions.live_edit(s, ui, changed, lambda: replace(s.state, settings=named(s.settings, i, name)))
        w, o = list(s.state.weights), list(s.state.offsets)
        imgui.set_next_item_width(-70)
        changed, w[i] = imgui.slider_float(f"scale {i + 1}", w[i], 0.0, 2.0, "%.2f")
        actions.live_edit(s, ui, changed, lambda: replace(s.state, weights=tuple(w)))
        imgui.set_next_item_width(-70)
        changed, o[i] = imgui.slider_float(f"offset {i + 1}", o[i], -3.0, 3.0, "%+.2f sd")
        actions.live_edit(s, ui, changed, lambda: replace(s.state, offsets=tuple(o)))
        muted = s.state.weights[i] == 0.0
        toggled, _ = imgui.checkbox(f"mute {i + 1}", muted)
        if toggled:
            s.set_weight(i, 1.0 if muted else 0.0)
        imgui.same_line()
        solo = muted is False and all(v == 0.0 for j, v in enumerate(s.state.weights) if j != i)
        toggled, _ = imgui.checkbox(f"solo {i + 1}", solo)
        if toggled:
            s.apply(replace(s.state, weights=(1.0,) * k if solo else tuple(1.0 if j == i else 0.0 for j in range(k))))
        imgui.same_line()
        if imgui.button(f"reset {i + 1}"):
            w2, o2 = list(s.state.weights), list(s.state.offsets)
            w2[i], o2[i] = 1.0, 0.0
            s.apply(replace(s.state, weights=tuple(w2), offsets=tuple(o2)))
        imgui.separator()
        imgui.pop_id()
