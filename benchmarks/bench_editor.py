"""The editor under Xvfb with software rendering at 1280x720, main view + 6-cell
component grid + curves panel visible, the demo playing.

Prints frames per second while playing, beside a baseline in the same
process (the same window with the 3-D views switched off: the GUI's own
cost), and the delay in frames from moving a weight slider (through the
ImGui Test Engine) to changed pixels in the main view. Antialiasing: none
(the default on a software rasteriser). Starts its own Xvfb when there is
no display.

The long clip: the built-in walk of LONG_CYCLES cycles (62,010 frames at
120 fps), decomposed, with the Curves panel in front, playing;
frames per second with every view drawn and with the 3-D views off (the
interface alone). Each measurement runs in its own process with a fresh
layout; with ``--baseline DIR`` (a checkout of an earlier commit, e.g.
``git worktree add /tmp/base <commit>``) the same measurement runs on that
code too (PYTHONPATH=DIR), in the same run.

Run: python benchmarks/bench_editor.py [--baseline DIR] [--long-clip-only]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
LONG_CYCLES = 477  # the built-in walk: 130 frames a cycle at 120 fps, 62,010 frames


def with_display() -> None:
    if os.environ.get("DISPLAY"):
        return
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        sys.exit("needs a display or Xvfb (apt-get install xvfb)")
    proc = subprocess.Popen([xvfb, ":77", "-screen", "0", "1600x1000x24", "-nolisten", "tcp"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(1.0)
    os.environ["DISPLAY"] = ":77"
    import atexit
    atexit.register(proc.terminate)


def measure(ctx, app, frames: int = 120) -> float:
    """Frames per second over the next ``frames`` frames (called from the test thread)."""
    t0, f0 = time.perf_counter(), app.frames
    ctx.yield_(frames)
    return (app.frames - f0) / (time.perf_counter() - t0)


def show_measured_panels(hello_imgui) -> None:
    """Bring the panels every measurement draws to the front."""
    for name in ("Curves", "Components", "Main view", "Weights"):
        hello_imgui.get_runner_params().docking_params.dockable_window_of_name(name).focus_window_at_next_frame = True


def long_clip_session():
    """The built-in walk of ``LONG_CYCLES`` cycles, decomposed (one clip, no transfer)."""
    from rtedit.app.session import Session
    from rtedit.synth import generate
    session = Session(autosave=False)
    session.open_motions([generate("walk", cycles=LONG_CYCLES)], ["walk"])
    session.wait(600)
    return session


def measure_long_clip() -> dict:
    """In this process (on whichever rtedit is imported): fps with the Curves panel on the long clip."""
    from imgui_bundle import hello_imgui

    import rtedit
    from rtedit.app.runner import run
    results = {"rtedit": str(Path(rtedit.__file__).resolve().parent.parent)}

    def bench(ctx, app):
        show_measured_panels(hello_imgui)
        app.probe["enabled"] = False
        app.ui.playback.playing = True
        ctx.yield_(30)
        app.ui.draw_views = False
        results["interface"] = measure(ctx, app)
        app.ui.draw_views = True
        ctx.yield_(10)
        results["playing"] = measure(ctx, app)
        hello_imgui.get_runner_params().app_shall_exit = True

    session = long_clip_session()
    results["frames"] = int(session.results.model.sources_.shape[0])
    run(session, test=bench, size=(1280, 720))
    return results


def long_clip_in(checkout: Path) -> dict:
    """:func:`measure_long_clip` in its own process on the code of ``checkout``, with a fresh layout."""
    with tempfile.TemporaryDirectory() as state:
        env = dict(os.environ, PYTHONPATH=str(checkout), XDG_STATE_HOME=state)
        r = subprocess.run([sys.executable, __file__, "--long-clip-json"], env=env, capture_output=True, text=True,
                           check=False, timeout=900)
    if r.returncode != 0:
        sys.exit(f"long-clip benchmark on {checkout} failed:\n{r.stderr[-3000:]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def report_long_clip(baseline: Path | None) -> None:
    runs = [("this checkout", REPO)] + ([(f"baseline {baseline}", baseline)] if baseline else [])
    figures = [(label, long_clip_in(path)) for label, path in runs]
    frames = figures[0][1]["frames"]
    print(f"long clip: the built-in walk, {LONG_CYCLES} cycles = {frames} frames; Curves in front, playing")
    for (label, path), (_, r) in zip(runs, figures):
        if Path(r["rtedit"]) != path.resolve():
            sys.exit(f"{label}: imported rtedit from {r['rtedit']}, not {path}")
        print(f"  {label:34} interface alone (3-D views off) {r['interface']:6.1f} fps   "
              f"all views drawn {r['playing']:6.1f} fps")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--baseline", type=Path, help="a checkout of an earlier commit, measured on the long clip too")
    parser.add_argument("--long-clip-only", action="store_true", help="only the long-clip figures")
    parser.add_argument("--long-clip-json", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    with_display()
    if args.long_clip_json:
        print(json.dumps(measure_long_clip()))
        return
    if not args.long_clip_only:
        demo_figures()
    report_long_clip(args.baseline)


def demo_figures() -> None:
    import numpy as np
    from imgui_bundle import hello_imgui

    from rtedit.app.runner import run
    from rtedit.cli.app_commands import demo_session
    results = {}

    def bench(ctx, app):
        show_measured_panels(hello_imgui)
        app.probe["enabled"] = False  # read-backs only for the latency part below
        ctx.yield_(30)
        app.ui.draw_views = False
        results["baseline"] = measure(ctx, app, 150)
        app.ui.draw_views = True
        ctx.yield_(10)
        results["playing"] = measure(ctx, app, 150)
        # Latency: pixels read back on the GUI thread every frame from here on.
        app.probe["enabled"] = True
        s = app.session
        app.ui.playback.playing = False
        ctx.yield_(5)
        delays = []
        for trial, value in enumerate((0.0, 1.0, 0.0, 1.0, 0.0)):
            before = app.probe["main_pixels"].copy()
            start = app.frames
            ctx.set_ref("Weights")
            ctx.item_input_value(f"**/scale {s.suggested_components()[0] + 1}", value)
            set_at = app.frames
            for _ in range(60):
                ctx.yield_(1)
                if not np.array_equal(app.probe["main_pixels"], before):
                    break
            delays.append(app.frames - set_at)
            del start
        results["delays"] = delays
        hello_imgui.get_runner_params().app_shall_exit = True

    session = demo_session()
    app = run(session, test=bench, size=(1280, 720))
    del app
    print("editor at 1280x720 under Xvfb, Mesa llvmpipe, antialiasing none; main view, 6-cell grid, curves visible")
    print(f"{'GUI only (3-D views off): baseline':44} {results['baseline']:6.1f} fps")
    print(f"{'playing the demo (all views drawn)':44} {results['playing']:6.1f} fps")
    print(f"{'weight slider -> changed main-view pixels':44} {results['delays']} frames after the slider was set")


if __name__ == "__main__":
    main()
