"""GUI scenarios of the Curves and Timeline panels (run as ``curves.NAME`` by gui_scenarios.py).

They drive the real window with the mouse (clicks, drags, the wheel) and
read what the GUI thread drew: the screen, and what the panels leave in
``app.probe`` (``clip_bands``, ``curves``, ``timeline``). Every scenario
records plain figures; the assertions are in test_gui_curves.py.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from gui_scenarios import screenshot, settle, show, wait_processed

from rtedit.app.session import Session
from rtedit.cli.app_commands import demo_session
from rtedit.synth import generate

LONG_CYCLES = 60  # the walk of 60 cycles (7,800 frames) and the sneak of 3: a long clip that fits a 30 s test
LONG = ("decimate", "timeline_zoom")


def make_session(name, workdir):
    if name not in LONG:
        return demo_session()
    session = Session(autosave=False)
    session.open_motions([generate("walk", cycles=LONG_CYCLES), generate("sneak")], ["walk", "sneak"])
    session.wait(120)
    return session


def park_mouse(ctx) -> None:
    """The mouse out of the way: over the main view's tab, where hovering shows nothing."""
    ctx.mouse_move_to_pos((4, 4))


def plot_area(app):
    """The Curves plot's data area on the screen, from the clip bands it shades: x0, y0, x1, y1."""
    bands = app.probe["clip_bands"]
    return bands[0][0], bands[0][1], bands[-1][2], bands[0][3]


def frame_to_px(app, frame: float) -> float:
    """Screen x of a frame of the joined timeline in the Curves plot (the clip bands span known frames)."""
    (x0, _, x1, _), (a, b) = app.probe["clip_bands"][0], app.session.results.model.data_.frame_ranges[0]
    return x0 + (frame - a) / (b - a) * (x1 - x0)


def changed_share(before, after, area) -> float:
    x0, y0, x1, y1 = (round(v) for v in area)
    diff = np.abs(before[y0:y1, x0:x1].astype(int) - after[y0:y1, x0:x1].astype(int)).max(axis=-1)
    return float((diff > 30).mean())


def drawn(app, component: int, kind: str):
    """What the Curves panel drew for a component ('edited' or 'original'), or None."""
    curves = app.probe.get("curves")
    if curves is None:
        return None
    for line in curves["lines"]:
        if line["component"] == component and line["kind"] == kind:
            return line
    return None


def playhead_frame(app) -> float:
    return app.ui.playback.time * app.session.results.model.data_.fps


def scenario_edited(ctx, app, out):
    """Mute component 1 and offset component 2: the edited curves change, the unedited stay."""
    s = app.session
    settle(ctx, app)
    app.ui.selected = None  # every curve at full strength
    show(ctx, "Curves")
    ctx.yield_(3)
    area = plot_area(app)
    before = screenshot(ctx, app)
    show(ctx, "Weights")
    ctx.item_click("**/mute 1")
    wait_processed(ctx, app)
    show(ctx, "Curves")
    ctx.yield_(3)
    out["muted_changed_share"] = changed_share(before, screenshot(ctx, app), area)
    out["weights"] = list(s.state.weights)
    show(ctx, "Weights")
    ctx.item_input_value("**/offset 2", 1.0)
    wait_processed(ctx, app)
    show(ctx, "Curves")
    ctx.yield_(3)
    out["offsets"] = list(s.state.offsets)
    n = s.results.model.sources_.shape[0]
    out["n_frames"] = n
    u = s.results.model.sources_
    u_edited = s.edited(replace(s.state, weights=(), offsets=())).sources  # the records only
    w, o = np.array(s.state.weights), np.array(s.state.offsets)
    lines = {(c, kind): drawn(app, c, kind) for c in range(u.shape[1]) for kind in ("edited", "original")}
    out["drawn"] = all(lines[c, "edited"] is not None for c in range(u.shape[1]))
    if out["drawn"]:
        out["unedited_drawn_for"] = [c for c in range(u.shape[1]) if lines[c, "original"] is not None]
        out["points"] = [len(lines[c, "edited"]["xs"]) for c in range(u.shape[1])]
        out["edited_error"] = max(float(np.abs(lines[c, "edited"]["ys"] - (w[c] * u_edited[:, c] + o[c])).max())
                                  for c in range(u.shape[1]))
        out["original_error"] = max(float(np.abs(lines[c, "original"]["ys"] - u[:, c]).max())
                                    for c in out["unedited_drawn_for"])
        out["muted_max"] = float(np.abs(lines[0, "edited"]["ys"]).max())
        diff = lines[1, "edited"]["ys"] - lines[1, "original"]["ys"]
        out["offset_diff"] = [float(diff.min()), float(diff.max())]
        # Computed once per edit, not every frame.
        count = app.probe["curves"]["edited_computed"]
        ctx.yield_(20)
        out["recomputed_while_idle"] = app.probe["curves"]["edited_computed"] - count


def scenario_select(ctx, app, out):
    """Clicking a grid cell selects its component; its curve is drawn thicker and brighter, the others dimmed."""
    settle(ctx, app)
    show(ctx, "Curves")
    app.ui.selected = None
    park_mouse(ctx)
    ctx.yield_(3)
    area = plot_area(app)
    before = screenshot(ctx, app)
    grid = app.views.scenes.grid
    origin = ctx.get_window_by_ref("//Components").dc.cursor_start_pos
    vx, vy, vw, vh = grid[2].viewport
    ctx.mouse_move_to_pos((origin.x + vx + vw / 2, origin.y + vy + vh / 2))
    ctx.mouse_click(0)
    ctx.yield_(2)
    out["selected"] = app.ui.selected
    park_mouse(ctx)
    ctx.yield_(3)
    after = screenshot(ctx, app)
    out["changed_share"] = changed_share(before, after, area)
    lines = [drawn(app, c, "edited") for c in range(5)]
    out["drawn"] = all(line is not None for line in lines)
    if not out["drawn"]:
        return
    out["weights"] = [line["weight"] for line in lines]
    out["alphas"] = [line["colour"][3] for line in lines]
    # Pixels of the selected curve's colour at full strength, before and after selecting it.
    colour = np.array(lines[2]["colour"][:3]) * 255
    x0, y0, x1, y1 = (round(v) for v in area)

    def count(img):
        return int((np.abs(img[y0:y1, x0:x1].astype(float) - colour).max(axis=-1) < 24).sum())

    out["selected_colour_pixels"] = [count(before), count(after)]


def scenario_scrub(ctx, app, out):
    """Click and drag in the plot: the playhead follows (paused), within the base clip."""
    s = app.session
    settle(ctx, app)
    show(ctx, "Curves")
    ctx.yield_(3)
    _, y0, _, y1 = plot_area(app)
    y = y0 + 0.6 * (y1 - y0)
    (a0, a1), (b0, b1) = s.results.model.data_.frame_ranges
    out["ranges"] = [[a0, a1], [b0, b1]]
    bands_before = [list(b) for b in app.probe["clip_bands"]]
    app.ui.playback.playing = True
    ctx.mouse_move_to_pos((frame_to_px(app, 100), y))
    ctx.mouse_click(0)
    ctx.yield_(2)
    out["clicked_frame"] = playhead_frame(app)
    out["playing_after_click"] = app.ui.playback.playing
    ctx.mouse_move_to_pos((frame_to_px(app, 50), y))
    ctx.mouse_down(0)
    seen = []
    for f in (120, 200, 300):
        ctx.mouse_move_to_pos((frame_to_px(app, f), y))
        ctx.yield_(2)
        seen.append(playhead_frame(app))
    ctx.mouse_up(0)
    ctx.yield_(2)
    out["drag_frames"] = seen
    out["bands_kept"] = np.allclose(bands_before, app.probe["clip_bands"], atol=0.5)  # dragging did not pan
    ctx.mouse_move_to_pos((frame_to_px(app, b0 + 100), y))  # in the style clip: the playhead stops at the base's end
    ctx.mouse_click(0)
    ctx.yield_(2)
    out["clamped_frame"] = playhead_frame(app)


def scenario_decimate(ctx, app, out):
    """A long clip: at most two points a pixel column, recomputed when the view zooms or pans; exact up close."""
    s = app.session
    settle(ctx, app)
    show(ctx, "Curves")
    ctx.yield_(3)
    u = s.results.model.sources_
    out["n_frames"] = int(u.shape[0])
    if app.probe.get("curves") is None:
        out["views"] = None
        return
    x0, y0, x1, y1 = plot_area(app)
    views = []

    def record():
        c = app.probe["curves"]
        v0, v1 = c["view"]
        lo, hi = int(max(np.floor(v0), 0)), int(min(np.ceil(v1) + 1, u.shape[0]))
        line = drawn(app, 0, "edited")  # no edits: the curve is u
        v = {"view": [v0, v1], "columns": c["columns"], "visible": hi - lo, "mode": line["mode"]}
        if line["mode"] == "image":  # each pixel column's extent, painted
            painted = np.isfinite(line["lo"])
            v.update(painted=int(painted.sum()),
                     max_error=float(abs(line["hi"][painted].max() - u[lo:hi, 0].max())),
                     min_error=float(abs(line["lo"][painted].min() - u[lo:hi, 0].min())))
        else:
            v.update(points=len(line["xs"]), inside=bool(line["xs"].min() >= lo and line["xs"].max() < hi),
                     max_error=float(abs(line["ys"].max() - u[lo:hi, 0].max())),
                     min_error=float(abs(line["ys"].min() - u[lo:hi, 0].min())),
                     exact=bool(len(line["xs"]) == hi - lo and np.array_equal(line["ys"], u[lo:hi, 0])))
        views.append(v)

    record()
    # The painted image on the screen: the selected curve (painted last) in its colour, texel for pixel.
    c = app.probe["curves"]
    image, (px, py) = c["painted"], c["plot_pos"]
    top = next(line for line in c["lines"] if line["component"] in c["selected"] and line["kind"] == "edited")
    colour = np.array(top["colour"][:3]) * 255
    rgba = np.round(np.array(top["colour"]) * 255).astype(np.uint32)
    mine = image == (rgba[0] | rgba[1] << 8 | rgba[2] << 16 | rgba[3] << 24)
    screen = screenshot(ctx, app)[int(py):int(py) + image.shape[0], int(px):int(px) + image.shape[1]]
    close = np.abs(screen.astype(float) - colour).max(axis=-1) < 12
    out["selected_texels"] = int(mine.sum())
    out["texels_on_screen"] = float(close[mine].mean()) if mine.any() else 0.0
    out["selected_columns"] = float(mine.any(axis=0).mean())
    ctx.mouse_move_to_pos((x0 + 0.3 * (x1 - x0), y0 + 0.5 * (y1 - y0)))
    ctx.yield_(2)
    for _ in range(3):
        ctx.mouse_wheel_y(1)
        ctx.yield_(2)
    ctx.yield_(2)
    record()
    ctx.mouse_down(1)  # right-drag pans
    ctx.mouse_move_to_pos((x0 + 0.1 * (x1 - x0), y0 + 0.5 * (y1 - y0)))
    ctx.mouse_up(1)
    ctx.yield_(3)
    record()
    for _ in range(40):
        if views[-1]["visible"] < views[-1]["columns"]:
            break
        ctx.mouse_wheel_y(1)
        ctx.yield_(2)
        record()
    out["views"] = views


def ruler_rect(ctx):
    r = ctx.item_info("**/##frame").rect_full
    return r.min.x, r.min.y, r.max.x, r.max.y


def scenario_timeline_zoom(ctx, app, out):
    """Frames a pixel on a long clip, before and after zooming with the wheel, and a pan."""
    s = app.session
    settle(ctx, app)
    show(ctx, "Timeline")
    ctx.yield_(3)
    x0, y0, x1, y1 = ruler_rect(ctx)
    out["ruler_rect"] = [x0, y0, x1, y1]
    y = 0.5 * (y0 + y1)
    fps = s.results.model.data_.fps

    def frame_at(px):
        ctx.mouse_move_to_pos((px, y))
        ctx.mouse_click(0)
        ctx.yield_(2)
        return round(app.ui.playback.time * fps)

    at = x0 + 0.2 * (x1 - x0)
    out["fpp_before"] = (frame_at(at + 40) - frame_at(at)) / 40
    out["frame_at"] = frame_at(at)
    ctx.mouse_move_to_pos((at, y))
    for _ in range(12):
        ctx.mouse_wheel_y(1)
        ctx.yield_(1)
    ctx.yield_(2)
    out["frame_at_after_zoom"] = frame_at(at)  # zoomed about the mouse: the frame under it stays
    out["fpp_after"] = (frame_at(at + 40) - frame_at(at)) / 40
    ctx.mouse_move_to_pos((at + 100, y))
    ctx.mouse_down(1)  # right-drag pans: 100 px to the left shows later frames
    ctx.mouse_move_to_pos((at, y))
    ctx.mouse_up(1)
    ctx.yield_(2)
    out["pan_shift"] = frame_at(at) - out["frame_at_after_zoom"]
    out["timeline"] = _plain(app.probe.get("timeline"))
    out["total_frames"] = int(s.results.model.data_.frame_ranges[-1][1])


def scenario_timeline_marks(ctx, app, out):
    """The joined clips, the ranged-edit range and a ruler of frames and seconds on the timeline."""
    s = app.session
    settle(ctx, app)
    app.ui.range = (100, 600)
    show(ctx, "Timeline")
    ctx.yield_(3)
    x0, y0, x1, y1 = ruler_rect(ctx)
    out["ruler_rect"] = [x0, y0, x1, y1]
    park_mouse(ctx)
    ctx.yield_(3)
    ranges = [list(r) for r in s.results.model.data_.frame_ranges]
    total = ranges[-1][1]
    out["ranges"], out["fps"] = ranges, s.results.model.data_.fps
    screen = screenshot(ctx, app)
    lane = app.probe.get("timeline", {}).get("clips_lane", (y0 + 0.75 * (y1 - y0), y1))

    def colour(frame):  # the median of a small patch of the clips lane at a frame (the whole clip fits)
        px = x0 + frame / (total - 1) * (x1 - x0)
        ya, yb = int(lane[0]) + 2, int(lane[1]) - 2
        return np.median(screen[ya:yb, int(px) - 2:int(px) + 3].reshape(-1, 3), axis=0).tolist()

    out["colours"] = {name: colour(f) for name, f in (("a", 50), ("a_in_range", 350), ("b_in_range", 500),
                                                        ("b", 800))}
    out["timeline"] = _plain(app.probe.get("timeline"))


def _plain(value):
    """A probe entry as JSON-able lists."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value
