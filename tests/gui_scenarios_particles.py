"""GUI scenarios of the explosion demo (issue 17): ``rtedit demo explosion``'s session in the real editor.

Run through gui_scenarios.py as ``particles.NAME``.
"""

from __future__ import annotations

import time

import numpy as np
from gui_scenarios import show
from gui_scenarios_face import _save_screen

SIZES = {"height": (1280, 720), "playing": (1280, 720)}


PARTICLES = {"height": 20_000}  # the test's demo is smaller than the default 50,000, to stay within its time


def make_session(name, workdir):
    from rtedit.cli.app_commands import demo_explosion_session
    return demo_explosion_session(particles=PARTICLES.get(name))


def _wait_drawn(ctx, app, seconds: float = 40.0) -> None:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        ctx.yield_(1)
        if "main_pixels" in app.probe and not app.session.working and app.views.scenes.preview is not None:
            return
    raise AssertionError(f"nothing drawn in {seconds:.0f} s (errors: {app.session.errors[-1:]})")


def _save_pair(before, after) -> None:
    """The main view before and after the slider moved, side by side, to look at."""
    import sys

    from PIL import Image
    Image.fromarray(np.concatenate([before, after], axis=1)).save(sys.modules["__main__"].WORKDIR / "slider.png")


def _changed(before, after) -> float:
    """The share of the main view's pixels that changed by more than 20 levels in a channel."""
    if before.shape != after.shape:
        return 1.0
    return float((np.abs(after.astype(int) - before.astype(int)).max(axis=-1) > 20).mean())


def _gpu_against_edit(app) -> float:
    """How far the live preview's particles, as the GPU drew them, are from the edit's (the CPU replay of the
    records, anchored scales included) at the frame shown, in metres."""
    s, preview = app.session, app.views.scenes.preview
    model = s.results.model
    n = model.data_.reference.n_points
    t = min(app.ui.playback.time * preview.fps, preview.n_frames - 1)
    u = s.edited().sources
    i = int(np.floor(t))
    frac = t - i
    row = u[i] * (1 - frac) + u[min(i + 1, len(u) - 1)] * frac
    edit = (model.mean_[: 3 * n] + model.mixing_[: 3 * n] @ row).reshape(n, 3) + preview.offset
    return float(np.abs(app.probe["preview_gpu"] - edit).max())


def scenario_height(ctx, app, out):
    """The demo opens decomposed, its height component selected and scaled about frame 0; its slider moves the
    plume's pixels on the next frame; the trails toggle draws the trajectories."""
    from rtedit.app.panels.edits import record_text
    from rtedit.render.particle_tracks import ParticleModelTrack, ParticlePointsTrack
    s = app.session
    app.ui.playback.playing = False
    app.ui.playback.time = 2.0
    app.ui.camera.follow = False  # the camera stays: only what the slider moves moves
    _wait_drawn(ctx, app)
    ctx.yield_(3)
    views = app.views.main_views_drawn
    out["tracks"] = [type(tr).__name__ for v in views for tr in v.tracks]
    out["labels"] = [tr.layer.label for v in views for tr in v.tracks]
    out["preview_gpu"] = isinstance(app.views.scenes.preview, ParticleModelTrack)
    out["original_cpu"] = isinstance(app.views.scenes.inputs[0], ParticlePointsTrack)
    out["selected"] = app.ui.selected
    out["height"] = s.first_selection()
    out["weights"] = list(s.state.weights)
    out["records"] = [record_text(r.to_dict()) for r in s.state.edit_records()]
    out["gpu_cpu_max"] = _gpu_against_edit(app)
    before, h = app.probe["main_pixels"].copy(), out["height"]
    show(ctx, "Weights")
    ctx.item_input_value(f"**/scale {h + 1}", 0.5)
    frame_set = app.ui.frames
    ctx.yield_(1)  # the next frame draws with the new weight
    out["weight_after"], out["frames_after"] = s.state.weights[h], app.ui.frames - frame_set
    after = app.probe["main_pixels"].copy()
    out["tracks_after"] = [type(tr).__name__ for v in app.views.main_views_drawn for tr in v.tracks]
    out["slider_changed_share"] = _changed(before, after)
    _save_pair(before, after)
    # The plume's pixels: the result's half of the view changes, the original's (the left) does not.
    w = after.shape[1]
    out["left_changed_share"] = _changed(before[:, : w // 2], after[:, : w // 2])
    out["right_changed_share"] = _changed(before[:, w // 2:], after[:, w // 2:])
    out["gpu_cpu_max_after"] = _gpu_against_edit(app)
    out["records_after"] = [record_text(r.to_dict()) for r in s.state.edit_records()]
    app.views.scenes.trails = True
    ctx.yield_(2)
    out["trails_changed_share"] = _changed(after, app.probe["main_pixels"])
    _save_screen(ctx, app, "explosion_demo.png")


def _fps(ctx, app, settle: int, frames: int) -> float:
    """Frames per second over ``frames`` frames, after ``settle`` frames."""
    ctx.yield_(settle)
    start, first = time.perf_counter(), app.frames
    ctx.yield_(frames)
    return (app.frames - first) / (time.perf_counter() - start)


def scenario_playing(ctx, app, out):
    """Frames per second at 1280x720 with the explosion demo playing (benchmarks/bench_particle_view.py --editor):
    the original and the edited plume in the main view, the grid of components; with the trails; then the
    interface alone."""
    app.ui.playback.playing = True
    _wait_drawn(ctx, app)
    app.probe["enabled"] = False  # the tests' read-backs are not the editor's
    show(ctx, "Components")
    out["fps"] = _fps(ctx, app, 20, 90)
    app.views.scenes.trails = True
    out["fps_trails"] = _fps(ctx, app, 10, 60)
    app.views.scenes.trails = False
    app.ui.draw_views = False
    out["fps_ui_alone"] = _fps(ctx, app, 10, 90)
    app.ui.draw_views = True
    app.probe["enabled"] = True
    ctx.yield_(5)
    _save_screen(ctx, app, "explosion_demo_playing.png")
