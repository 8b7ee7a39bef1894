"""Edits: the records, undo and redo, merging, ranged edits, projection, copy and add, re-decompose."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from rtedit.app import actions
from rtedit.app.session import Session
from rtedit.app.ui_state import UiState
from rtedit.motion.representations import REPRESENTATIONS
from rtedit.render.views import group_name


def draw(session: Session, ui: UiState) -> None:
    from imgui_bundle import imgui
    s = session
    if imgui.button("Undo"):
        s.undo()
    imgui.same_line()
    if imgui.button("Redo"):
        s.redo()
    imgui.same_line()
    imgui.text(f"{len(s.undo_stack)} undo, {len(s.redo_stack)} redo")
    _records(s)
    imgui.separator()
    _merge_controls(s, ui)
    _ranged_edits(s, ui)
    imgui.separator()
    imgui.set_next_item_width(-160)
    _, ui.project_path = imgui.input_text("##projectmotion", ui.project_path)
    imgui.same_line()
    if imgui.button("Project into model"):
        s.project_file(ui.project_path.strip())
    imgui.set_next_item_width(-160)
    _, ui.copy_path = imgui.input_text("##copymodel", ui.copy_path)
    imgui.same_line()
    imgui.set_next_item_width(60)
    _, ui.copy_component = imgui.input_int("##copycomp", ui.copy_component, 0)
    imgui.same_line()
    if imgui.button("Copy and add"):
        actions.copy_add(s, ui)
    imgui.text_disabled("copy and add: another model (.npz), its component number")
    imgui.separator()
    _redecompose(s, ui)


def _records(s: Session) -> None:
    from imgui_bundle import imgui
    records = s.state.edit_records()
    if not records and s.state.transfer is None:
        imgui.text("no edits: the result is the input")
    for r in records:
        imgui.bullet_text(record_text(r.to_dict()))
    if s.state.transfer is not None:
        t = s.state.transfer
        comps = t.components if t.components == "auto" else ",".join(str(c + 1) for c in t.components)
        imgui.bullet_text(f"transfer B -> A: components {comps}, {t.align_dof}, {t.timing} timing, "
                          f"lambda {s.state.amount:.2f}")


def record_text(d: dict) -> str:
    """An edit record for people: ``scale component 2 x1.92, frames 10:80 (fade 0.2 s)``."""
    parts = [d["op"].replace("_", " ")]
    if "component" in d:
        parts.append(f"component {d['component'] + 1}")
    if "components" in d:
        parts.append(f"components {group_name(d['components'])}")
    text = " ".join(parts)
    details = []
    if "factor" in d:
        details.append(f"x{d['factor']:.3g}")
    if "amount" in d:
        details.append(f"{d['amount']:+.3g} sd")
    if d.get("weights"):
        details.append("weights " + ", ".join(f"{w:.3g}" for w in d["weights"]))
    if "source" in d:
        details.append(f"frames {d['source'][0]}:{d['source'][1]} to frame {d['target']}")
    if "model" in d:
        details.append(f"from {Path(d['model']).name}, gain {d['gain']:.3g}")
    if d.get("anchor") is not None:
        details.append(f"about frame {d['anchor']}")
    if d.get("frames") is not None:
        details.append(f"frames {d['frames'][0]}:{d['frames'][1]}")
    if d.get("fade") and (d.get("frames") is not None or "source" in d):
        details.append(f"fade {d['fade']:.2g} s")
    return text + (": " + ", ".join(details) if details else "")


def _merge_controls(s: Session, ui: UiState) -> None:
    """Tick shown components, optionally give their weights, merge them into one (5.1.2)."""
    from imgui_bundle import imgui
    scenes = ui.views.scenes if ui.views is not None else None
    groups = scenes.groups.components if scenes is not None and scenes.groups else []
    imgui.text("merge")
    for shown, members in enumerate(groups):
        imgui.same_line()
        ticked, on = imgui.checkbox(f"{group_name(members)}##merge{shown}", shown in ui.merge_ticked)
        if ticked:
            ui.merge_ticked = (ui.merge_ticked | {shown}) if on else (ui.merge_ticked - {shown})
    imgui.same_line()
    imgui.set_next_item_width(90)
    _, ui.merge_weights = imgui.input_text_with_hint("##mergeweights", "weights", ui.merge_weights)
    imgui.same_line()
    if imgui.button("Merge ticked"):
        actions.guard(s, lambda: actions.merge(s, ui))


def _ranged_edits(s: Session, ui: UiState) -> None:
    from imgui_bundle import imgui
    sel = ui.selected
    if sel is not None and ui.range is not None:
        from rtedit.edit.operations import Replace, Scale
        a, b = ui.range
        name = group_name(actions.selected_members(s, ui))
        if imgui.button(f"zero component {name} in {a}:{b}"):
            s.push_record(Scale(sel, 0.0, (a, b)))
        imgui.same_line()
        if imgui.button(f"copy {a}:{b} of component {name} to the playhead"):
            s.push_record(Replace(sel, (a, b), int(ui.playback.time * actions.fps_of(s))))
    elif sel is None:
        imgui.text_disabled("click a cell of the component grid to select a component")


def _redecompose(s: Session, ui: UiState) -> None:
    from imgui_bundle import imgui
    pending = ui.pending_decomposition or s.settings.decomposition
    k = pending.n_components or (s.results.model.n_components_ if s.results.model is not None else 5)
    imgui.set_next_item_width(120)
    _, k = imgui.slider_int("components", k, 1, 12)
    imgui.same_line()
    imgui.set_next_item_width(100)
    _, seed = imgui.input_int("seed", pending.seed)
    imgui.same_line()
    imgui.set_next_item_width(120)
    representation = pending.representation
    if imgui.begin_combo("representation", representation):
        for name in REPRESENTATIONS:
            if imgui.selectable(name, name == representation)[0]:
                representation = name
        imgui.end_combo()
    if imgui.is_item_hovered():
        imgui.set_tooltip("points: live GPU preview and component grid; rotation representations show the "
                          "processed result only")
    ui.pending_decomposition = replace(pending, n_components=k, seed=seed, representation=representation)
    imgui.same_line()
    if imgui.button("Re-decompose"):
        s.redecompose(ui.pending_decomposition)
        ui.pending_decomposition = None
