"""Weights: per component a scale and an offset slider, mute, solo and reset."""

from __future__ import annotations

from dataclasses import replace

from rtedit.app import actions
from rtedit.app.session import Session
from rtedit.app.ui_state import UiState


def draw(session: Session, ui: UiState) -> None:
    from imgui_bundle import imgui
    s = session
    k = len(s.state.weights)
    if not k:
        imgui.text("no decomposition yet")
        return
    suggested = s.suggested_components()
    selected = actions.selected_members(s, ui)
    for i in range(k):
        imgui.push_id(f"c{i}")
        mark = "  (style)" if i in suggested else ""
        sel = " <" if i in selected else ""
        imgui.text(f"component {i + 1}{mark}{sel}")
        w = list(s.state.weights)
        o = list(s.state.offsets)
        imgui.set_next_item_width(160)
        changed, w[i] = imgui.slider_float(f"scale {i + 1}", w[i], 0.0, 2.0)
        actions.slider_edit(s, ui, changed, weights=w)
        imgui.same_line()
        imgui.set_next_item_width(160)
        changed, o[i] = imgui.slider_float(f"offset {i + 1}", o[i], -3.0, 3.0)
        actions.slider_edit(s, ui, changed, offsets=o)
        imgui.same_line()
        if imgui.button(f"mute {i + 1}"):
            s.set_weight(i, 0.0 if s.state.weights[i] != 0.0 else 1.0)
        imgui.same_line()
        if imgui.button(f"solo {i + 1}"):
            s.apply(replace(s.state, weights=tuple(1.0 if j == i else 0.0 for j in range(k))))
        imgui.same_line()
        if imgui.button(f"reset {i + 1}"):
            w2, o2 = list(s.state.weights), list(s.state.offsets)
            w2[i], o2[i] = 1.0, 0.0
            s.apply(replace(s.state, weights=tuple(w2), offsets=tuple(o2)))
        imgui.pop_id()
