"""GUI scenarios of the face demo (issue 15): ``rtedit demo face``'s session in the real editor.

Run through gui_scenarios.py as ``face.NAME``.
"""

from __future__ import annotations

import time

import numpy as np
from gui_scenarios import screenshot, show

SIZES = {"weight": (1280, 720), "playing": (1280, 720), "continuum": (1280, 720)}


def make_session(name, workdir):
    from rtedit.cli.app_commands import demo_face_session
    return demo_face_session()


def _save_screen(ctx, app, name: str) -> None:
    """The window as a PNG in the scenario's folder, to look at (gui_scenarios.py runs as ``__main__``)."""
    import sys

    from PIL import Image
    Image.fromarray(screenshot(ctx, app)).save(sys.modules["__main__"].WORKDIR / name)


def _wait_drawn(ctx, app, key: str, seconds: float = 40.0) -> None:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        ctx.yield_(1)
        if key in app.probe and not app.session.working:
            return
    raise AssertionError(f"nothing drawn into {key} in {seconds:.0f} s (errors: {app.session.errors[-1:]})")


def scenario_weight(ctx, app, out):
    s = app.session
    app.ui.playback.playing = False
    app.ui.playback.time = 1.2
    _wait_drawn(ctx, app, "main_pixels")
    _wait_drawn(ctx, app, "face_pixels")
    ctx.yield_(3)
    out["faces"] = app.views.faces.active()
    out["sides"] = len(app.views.main_views_drawn)
    out["selected"] = app.ui.selected
    out["suggested"] = list(s.suggested_components())
    out["face_panel_in_front"] = "face_pixels" in app.probe and app.probe["face_frame"] >= app.ui.frames - 2
    before_main, before_face = app.probe["main_pixels"].copy(), app.probe["face_pixels"].copy()
    style = s.suggested_components()[0]
    show(ctx, "Weights")
    ctx.item_input_value(f"**/scale {style + 1}", 0.0)
    frame_set = app.ui.frames
    ctx.yield_(1)  # the next frame draws with the new weight
    out["weight_after"] = s.state.weights[style]
    out["frames_after"] = app.ui.frames - frame_set
    after_main = app.probe["main_pixels"]
    changed = np.abs(after_main.astype(int) - before_main.astype(int)).max(axis=-1) > 20
    out["main_changed_share"] = float(changed.mean())
    show(ctx, "Face")
    ctx.yield_(3)
    after_face = app.probe["face_pixels"]
    out["face_changed_share"] = float((np.abs(after_face.astype(int) - before_face.astype(int)).max(axis=-1)
                                       > 20).mean()) if after_face.shape == before_face.shape else None
    # The heat of the selected component is on the Face panel's face: its colours are not the skin's.
    r, _, b = (after_face[..., i].astype(int) for i in range(3))
    out["heat_share"] = float(((b > r) & (b > 60)).mean())
    _save_screen(ctx, app, "face_demo.png")


def scenario_playing(ctx, app, out):
    """Frames per second at 1280x720 with the face demo playing (benchmarks/bench_face_view.py --editor):
    A, B and the result in the main view, the Face panel's heat map, the grid of point-cloud components;
    then with the grid's cells as faces; then the interface alone (no 3-D views)."""
    app.ui.playback.playing = True
    _wait_drawn(ctx, app, "main_pixels")
    _wait_drawn(ctx, app, "face_pixels")
    app.probe["enabled"] = False  # the tests' read-backs are not the editor's (bench_editor.py does the same)
    ctx.yield_(20)
    t0, f0 = time.perf_counter(), app.frames
    ctx.yield_(90)
    out["fps"] = (app.frames - f0) / (time.perf_counter() - t0)
    app.ui.face_grid = True
    show(ctx, "Components")
    ctx.yield_(20)
    t0, f0 = time.perf_counter(), app.frames
    ctx.yield_(60)
    out["fps_faces_grid"] = (app.frames - f0) / (time.perf_counter() - t0)
    app.ui.draw_views = False
    ctx.yield_(10)
    t0, f0 = time.perf_counter(), app.frames
    ctx.yield_(90)
    out["fps_ui_alone"] = (app.frames - f0) / (time.perf_counter() - t0)
    app.ui.draw_views = True
    ctx.yield_(5)
    app.probe["enabled"] = True
    _save_screen(ctx, app, "face_demo_grid.png")


def _cells(app) -> list:
    """The main view's pixels cut into its face cells (A, B, the result), as drawn last."""
    img = app.probe["main_pixels"]
    out = []
    for v in app.views.main_views_drawn:
        x, y, w, h = v.viewport
        out.append(img[y:y + h, x:x + w].astype(int))
    return out


def scenario_continuum(ctx, app, out):
    """The Face panel plays the interpolation continuum on the result: at lambda 0 the result is A, half a
    take later lambda 1, the emotion in full, as the core computes it; the edit and its mix stay as set."""
    from dataclasses import replace

    from rtedit.app.actions import duration
    from rtedit.edit.face_emotion import transfer_emotion
    from rtedit.edit.stack import EditStack
    s, faces = app.session, app.views.faces
    app.ui.playback.playing = False
    app.ui.playback.time = 0.0
    _wait_drawn(ctx, app, "main_pixels")
    _wait_drawn(ctx, app, "face_pixels")
    ctx.yield_(3)
    a, b, result = _cells(app)
    out["off_result_minus_a"] = float(np.abs(result - a).mean())  # the transfer's own mix: not A
    show(ctx, "Face")
    amount, processed = s.state.amount, s.results.processed
    ctx.item_check("**/play the continuum")
    ctx.yield_(3)
    out["lambda_at_0"] = faces.shown_amount
    out["coeff_result_minus_a_at_0"] = float(np.abs(faces.result.coefficients(0.0)
                                                    - faces.sides[0].coefficients(0.0)).max())
    a, b, result = _cells(app)
    out["on_result_minus_a"] = float(np.abs(result - a).mean())
    half = duration(s) / 2
    app.ui.playback.time = half
    ctx.yield_(3)
    out["lambda_at_half"] = faces.shown_amount
    records = EditStack(list(s.state.records)).replay(s.results.model)
    full = transfer_emotion(s.results.model, replace(s.state.transfer, amount=1.0), records).sources
    out["coeff_vs_core_at_half"] = float(np.abs(faces.result.sources - full).max())
    out["amount_kept"] = s.state.amount == amount and s.results.processed is processed
    ctx.item_uncheck("**/play the continuum")
    ctx.yield_(3)
    out["lambda_off"] = faces.shown_amount
    mixed = transfer_emotion(s.results.model, s.state.transfer, records).sources
    out["sources_back"] = float(np.abs(faces.result.sources - mixed).max())
    _save_screen(ctx, app, "face_continuum.png")
