"""GUI scenarios of the main view (issue 11): lanes, camera controls, frame overlay.

Run through gui_scenarios.py as ``views.NAME``. They record what the
window drew (the camera of the last draw, projected positions, pixels read
on the GL thread into ``app.probe``), not the interface's own fields, so
that they say what a user sees.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from imgui_bundle import imgui

from gui_scenarios import scenario_weight, settle, show, wait_processed

MOCAP = Path(os.environ.get("RTEDIT_SHARED_DATA", Path(__file__).resolve().parent.parent.parent / "shared" / "data")) \
    / "mocap"
XIA = ("xia/neutral_01_000.bvh", "xia/depressed_13_000.bvh")
BANDAI = ("bandai/dataset-1_walk_normal_001.bvh", "bandai/dataset-1_walk_old_001.bvh")


def make_session(name, workdir):
    from rtedit.cli.app_commands import demo_session
    if name == "late":  # opened, still decomposing when the window comes up
        import threading

        from rtedit.app.session import Session
        from rtedit.synth import generate
        s = Session(autosave=False)
        s.held = threading.Event()  # keeps the one worker busy, as a slow machine would
        s._submit("held", s.held.wait, lambda _: None)
        s.open_motions([generate("walk", cycles=3), generate("sneak", cycles=3)], ["walk", "sneak"])
        return s
    if name not in ("lane", "game_rig"):
        return demo_session()
    from rtedit.app.session import Session
    from rtedit.edit.transfer import TransferSpec
    s = Session(autosave=False)
    s.open_files([str(MOCAP / p) for p in (BANDAI if name == "game_rig" else XIA)])
    s.wait(120)
    s.set_transfer(TransferSpec())
    s.wait(120)
    return s


def _view(app):
    view = app.views.main_views_drawn[0]
    return view, view.camera_now, app.views.main.size


def _screen_box(track, cam, size):
    px = cam.project(track.positions_at(track.current), *size)
    return [float(v) for v in (*px.min(axis=0), *px.max(axis=0))]


def _result(app) -> dict:
    """Which result the main view shows, where it stands (world, screen), and A's and B's screen boxes."""
    scenes = app.views.scenes
    view, cam, size = _view(app)
    result = view.tracks[-1]
    root = result.positions_at(result.current)[0]
    return {"which": "processed" if result is scenes.processed else "preview" if result is scenes.preview else "?",
            "root": [float(root[0]), float(root[2])], "offset": [float(v) for v in result.offset],
            "frame": float(result.current), "boxes": [_screen_box(tr, cam, size) for tr in view.tracks],
            "height": float(np.ptp(view.tracks[0].positions_at(0)[:, 1]))}


def scenario_lane(ctx, app, out):
    """Drag a weight slider: the preview replaces the processed result, and back on release."""
    s = app.session
    settle(ctx, app)
    out["before"] = _result(app)
    style = s.suggested_components()[0]
    show(ctx, "Weights")
    ctx.mouse_move(f"**/scale {style + 1}")
    ctx.mouse_down(0)
    pos = imgui.get_mouse_pos()
    ctx.mouse_move_to_pos(imgui.ImVec2(pos.x - 40, pos.y))
    ctx.yield_(4)
    out["during"] = _result(app)
    out["weight_during"] = s.state.weights[style]
    ctx.mouse_up(0)
    wait_processed(ctx, app)
    ctx.yield_(3)
    out["after"] = _result(app)
    # Animate lambda: the preview is rebuilt for every new lambda as the clip plays.
    show(ctx, "Transfer")
    ctx.item_check("**/animate")
    app.ui.playback.playing = True
    animated = []
    for _ in range(12):
        ctx.yield_(2)
        animated.append(_result(app))
    app.ui.playback.playing = False
    out["animated"] = animated


def _camera(app) -> dict:
    """The camera of the last draw and where the result's centre was on screen."""
    view, cam, size = _view(app)
    result = view.tracks[-1]
    centre = cam.project(result.center_at(result.current)[None], *size)[0]
    return {"yaw": cam.yaw, "pitch": cam.pitch, "distance": cam.distance, "target": [float(v) for v in cam.target],
            "result_screen": [float(v) for v in centre], "pixels": app.probe["main_pixels"].copy(),
            "boxes": [_screen_box(tr, cam, size) for tr in view.tracks]}


def _changed(a, b) -> float:
    """Share of main-view pixels that changed between two records."""
    if a["pixels"].shape != b["pixels"].shape:
        return 1.0
    return float((np.abs(a["pixels"].astype(int) - b["pixels"].astype(int)).max(axis=-1) > 24).mean())


def _over_view(ctx) -> None:
    """The mouse to the middle of the main view's window (the 3-D view fills most of it)."""
    w = ctx.get_window_by_ref("//Main view")
    ctx.mouse_move_to_pos(imgui.ImVec2(w.pos.x + w.size.x / 2, w.pos.y + w.size.y * 0.55))


def _drag(ctx, button: int, dx: float, dy: float, shift: bool = False) -> None:
    _over_view(ctx)
    if shift:
        ctx.key_down(imgui.Key.mod_shift)
    ctx.mouse_down(button)
    pos = imgui.get_mouse_pos()
    ctx.mouse_move_to_pos(imgui.ImVec2(pos.x + dx, pos.y + dy))
    ctx.mouse_up(button)
    if shift:
        ctx.key_up(imgui.Key.mod_shift)
    ctx.yield_(3)


def scenario_camera(ctx, app, out):
    """Orbit, pan (middle and shift+left), zoom, F, presets, follow/fixed, reset; keypad 1."""
    settle(ctx, app)
    show(ctx, "Main view")
    ctx.yield_(3)
    steps = {"start": _camera(app)}
    _drag(ctx, 0, 60, 20)
    steps["orbit"] = _camera(app)
    _drag(ctx, 2, 40, 0)
    steps["pan_middle"] = _camera(app)
    _drag(ctx, 0, 0, 30, shift=True)
    steps["pan_shift"] = _camera(app)
    _over_view(ctx)
    ctx.mouse_wheel(imgui.ImVec2(0, 2))
    ctx.yield_(3)
    steps["wheel"] = _camera(app)
    ctx.key_press(imgui.Key.f)
    ctx.yield_(3)
    steps["frame_all"] = _camera(app)
    out["buttons"] = {b: ctx.item_exists(f"**/{b}") for b in ("Front", "Side", "Top", "Three-quarter", "Back",
                                                            "Frame all (F)", "Reset", "Follow")}
    for preset in ("Front", "Side", "Top", "Back", "Three-quarter"):
        if out["buttons"][preset]:
            ctx.item_click(f"**/{preset}")
            ctx.yield_(3)
        steps[preset] = _camera(app)
    # Fixed camera: the characters walk on while the camera stays; following again, it moves with them.
    if out["buttons"]["Follow"]:
        ctx.item_click("**/Follow")
        ctx.yield_(2)
    steps["fixed"] = _camera(app)
    app.ui.playback.time = 2.0  # the playhead moved on (Timeline): 1.6 s later
    ctx.yield_(3)
    steps["fixed_later"] = _camera(app)
    if out["buttons"]["Follow"]:
        ctx.item_click("**/Follow")
        ctx.yield_(2)
    steps["follow"] = _camera(app)
    app.ui.playback.time = 0.4
    ctx.yield_(3)
    steps["follow_later"] = _camera(app)
    _drag(ctx, 0, -50, 0)
    _over_view(ctx)
    ctx.mouse_wheel(imgui.ImVec2(0, -3))
    ctx.yield_(2)
    if out["buttons"]["Reset"]:
        ctx.item_click("**/Reset")
        ctx.yield_(3)
    steps["reset"] = _camera(app)
    _over_view(ctx)
    ctx.key_press(imgui.Key.keypad1)
    ctx.yield_(3)
    steps["keypad1"] = _camera(app)
    names = list(steps)
    out["steps"] = {k: {f: v for f, v in steps[k].items() if f != "pixels"} for k in names}
    out["changed"] = {f"{a}>{b}": _changed(steps[a], steps[b]) for a, b in zip(names, names[1:])}
    out["errors"] = list(app.session.errors)


def scenario_overlay(ctx, app, out):
    """The frame-number toggle writes the frame and time into the main view's corner, and nothing else."""
    settle(ctx, app)
    show(ctx, "Main view")
    ctx.yield_(3)
    before = app.probe["main_pixels"].copy()
    out["toggle"] = ctx.item_exists("**/Frame no.")
    if not out["toggle"]:
        return
    from rtedit.render.overlay import caption_image, corner, frame_caption, overlay_scale
    ctx.item_click("**/Frame no.")
    ctx.yield_(3)
    after = app.probe["main_pixels"].copy()
    view = app.views.main_views_drawn[0]
    track = view.tracks[0]
    text = frame_caption(int(round(track.current)), track.fps)
    h, w = after.shape[:2]
    cap = caption_image(text, overlay_scale(h))
    x, y = corner((w, h), (cap.shape[1], cap.shape[0]))
    changed = np.abs(after.astype(int) - before.astype(int)).max(axis=-1) > 0
    inside = np.zeros_like(changed)
    inside[y:y + cap.shape[0], x:x + cap.shape[1]] = True
    out["text"] = text
    out["changed_inside"] = int(changed[inside].sum())
    out["changed_outside"] = int(changed[~inside].sum())
    out["caption_matches"] = bool(np.array_equal(after[y:y + cap.shape[0], x:x + cap.shape[1]], cap))
    out["frame"] = float(track.current)


def scenario_late(ctx, app, out):
    """The window comes up before the result: once it is there, the view shows its lane too."""
    ctx.yield_(5)
    out["result_at_start"] = bool(app.views.main_views_drawn and len(app.views.main_views_drawn[0].tracks) == 3)
    app.session.held.set()
    wait_processed(ctx, app)
    app.ui.playback.playing = False
    ctx.yield_(3)
    view, cam, size = _view(app)
    out["size"] = list(size)
    out["boxes"] = [_screen_box(tr, cam, size) for tr in view.tracks]


# The style weight to zero on a game rig (Bandai: a ground root, rest bones along X): the live preview's
# GPU positions equal the CPU's, the pixels change.
scenario_game_rig = scenario_weight
