"""Face: the base take's face with the live weights and the selected component's influence as a heat map.

For marker models that a face rig knows (rtedit's layout, OpenFace's 68
landmarks): the main view then shows A, B and the result as faces side by
side (the paper's Fig. 5 and 6). Here: the heat map on or off, the markers
on or off, the Components panel's cells as faces, and the emotion's mix in
percent once B's emotion is transferred onto A (the paper's lambda), with
the interpolation continuum played on the result (0 to 100 % and back over
the take, shown only).
"""

from __future__ import annotations

from rtedit.app import actions
from rtedit.app.session import Session
from rtedit.app.ui_state import UiState


def draw(session: Session, ui: UiState) -> None:
    from imgui_bundle import imgui
    s, views = session, ui.views
    if s.results.model is None:
        imgui.text("decomposing..." if s.working else "open marker takes of a face to see it here")
        return
    if views is None or not views.faces.active():
        imgui.text_wrapped("faces are drawn for marker takes in rtedit's layout (rtedit demo face writes them) "
                           "or OpenFace's 68 landmarks; rtedit render --mesh draws other meshes")
        return
    ui.face_heat = imgui.checkbox("heat map", ui.face_heat)[1]
    imgui.same_line()
    ui.face_markers = imgui.checkbox("markers", ui.face_markers)[1]
    imgui.same_line()
    ui.face_grid = imgui.checkbox("components as faces", ui.face_grid)[1]
    _mix(s, ui)
    members = actions.selected_members(s, ui)
    if ui.face_heat:
        which = "+".join(str(i + 1) for i in members) if members else "none (select one in Components or Weights)"
        imgui.text(f"influence of component {which}: |G_i| per vertex, dark to light")
    avail = imgui.get_content_region_avail()
    views.face_size = (avail.x, max(avail.y - 4, 64))
    if views.face is None or not ui.draw_views:
        return
    views.show(views.face)


def _mix(s: Session, ui: UiState) -> None:
    """The emotion's share in percent while B's emotion is transferred onto A; a button to start it."""
    from imgui_bundle import imgui
    if s.state.transfer is None:
        if len(s.results.model.data_.frame_ranges) >= 2 and imgui.button("transfer B's emotion onto A"):
            from rtedit.edit.transfer import TransferSpec
            s.set_transfer(TransferSpec())
        return
    imgui.set_next_item_width(-110)
    changed, percent = imgui.slider_float("emotion mix", 100.0 * s.state.amount, 0.0, 100.0, "%.0f %%")
    actions.live_edit(s, ui, changed, lambda: s.state.with_amount(percent / 100.0))
    faces = ui.views.faces
    if faces.can_play_continuum():
        _, ui.playback.animate_amount = imgui.checkbox("play the continuum", ui.playback.animate_amount)
        if imgui.is_item_hovered():
            imgui.set_tooltip("the result sweeps from A (0 %) to A with B's emotion (100 %) and back over the take "
                              "while playing: only the view changes; Export writes the mix set here")
        faces.continuum = ui.playback.animate_amount
        if faces.shown_amount is not None:
            imgui.same_line()
            imgui.text(f"result at {100 * faces.shown_amount:.0f} %")
