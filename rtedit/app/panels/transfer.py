"""Transfer: style components, time warp, timing, post-processing, lambda."""

from __future__ import annotations

from dataclasses import replace

from rtedit.app import actions
from rtedit.app.session import Session
from rtedit.app.ui_state import UiState
from rtedit.edit.postprocess import PostOptions
from rtedit.edit.transfer import TransferSpec


def draw(session: Session, ui: UiState) -> None:
    from imgui_bundle import imgui
    s = session
    model = s.results.model
    if model is None and s.working:
        imgui.text("decomposing...")
        return
    if model is None or len(model.data_.frame_ranges) < 2:
        imgui.text_wrapped("Open two motions (A, the base, and B, the style) to transfer style from B onto A.")
        return
    spec = s.state.transfer or TransferSpec()
    imgui.text(f"direction: style of B ({s.names[1]}) onto A ({s.names[0]})")
    imgui.same_line()
    if imgui.button("Swap A and B"):
        actions.guard(s, s.swap_inputs)
        return
    comps = spec.components if spec.components != "auto" else s.suggested_components()
    imgui.text("style component(s):")
    new = list(comps)
    for i in range(model.n_components_):
        imgui.same_line()
        score = s.results.scores[i] if s.results.scores is not None else 0.0
        on, _ = imgui.checkbox(f"{i + 1}##style", i in comps)
        if imgui.is_item_hovered():
            imgui.set_tooltip(f"style score {score:.2f}")
        if on != (i in comps):
            new = [c for c in new if c != i] if not on else sorted(set(new) | {i})
    from rtedit.edit.align import dof_choices
    imgui.set_next_item_width(220)
    if imgui.begin_combo("time-warp DOF", spec.align_dof):
        for c in dof_choices(model.data_.clips[0].motion):
            if imgui.selectable(c, c == spec.align_dof)[0]:
                spec = replace(spec, align_dof=c)
        imgui.end_combo()
    if imgui.radio_button("base timing", spec.timing == "base"):
        spec = replace(spec, timing="base")
    imgui.same_line()
    if imgui.radio_button("style timing", spec.timing == "style"):
        spec = replace(spec, timing="style")
    _post_options(s)
    # "auto" stays auto until the user ticks another set: a saved project keeps choosing by score.
    picked = spec.components if spec.components == "auto" and new == list(comps) else (tuple(new) or "auto")
    candidate = replace(spec, components=picked, frames=ui.range)
    if s.state.transfer is None:
        if imgui.button("Transfer style B -> A"):
            s.set_transfer(candidate)
    else:
        if candidate != s.state.transfer and not imgui.is_any_item_active():
            s.set_transfer(candidate)
        if imgui.button("Remove transfer"):
            s.set_transfer(None)
    imgui.separator()
    imgui.set_next_item_width(240)
    changed, lam = imgui.slider_float("lambda (original -> stylised)", s.state.amount, 0.0, 1.0, "%.2f")
    actions.live_edit(s, ui, changed, lambda: s.state.with_amount(lam))
    imgui.same_line()
    _, ui.playback.animate_amount = imgui.checkbox("animate", ui.playback.animate_amount)
    if imgui.is_item_hovered():
        imgui.set_tooltip("sweep lambda while playing: only the preview changes; Export writes the lambda set here")
    if s.results.transfer is not None:
        fig = s.results.transfer.figures
        imgui.text(f"trunk lean {fig['base']['trunk_lean']:.1f} -> {fig['result']['trunk_lean']:.1f} deg "
                   f"(B {fig['style']['trunk_lean']:.1f}); knee {fig['base']['knee_flexion']:.1f} -> "
                   f"{fig['result']['knee_flexion']:.1f} (B {fig['style']['knee_flexion']:.1f})")


def _post_options(s: Session) -> None:
    """Post-processing switches: settings of every result, so each change is one undo step."""
    from imgui_bundle import imgui
    post = s.settings.post
    _, f = imgui.checkbox("low-pass filter", post.filter)
    imgui.same_line()
    imgui.set_next_item_width(100)
    _, cutoff = imgui.slider_float("cutoff Hz", post.cutoff, 1.0, 20.0)
    _, bl = imgui.checkbox("restore bone lengths", post.bone_lengths)
    imgui.same_line()
    _, ik = imgui.checkbox("foot clean-up (IK)", post.foot_ik)
    new_post = PostOptions(f, cutoff, bl, ik)
    if new_post != post:
        s.set_settings(replace(s.settings, post=new_post))
