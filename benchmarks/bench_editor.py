"""The editor under Xvfb with software rendering at 1280x720, main view + 6-cell
component grid + curves panel visible, the demo playing.

Prints frames per second while playing, beside a baseline in the same
process (the same window with the 3-D views switched off: the GUI's own
cost), and the delay in frames from moving a weight slider (through the
ImGui Test Engine) to changed pixels in the main view. Antialiasing: none
(the default on a software rasteriser). Starts its own Xvfb when there is
no display.

Run: python benchmarks/bench_editor.py
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time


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


def main() -> None:
    with_display()
    import numpy as np
    from imgui_bundle import hello_imgui

    from rtedit.app.runner import run
    from rtedit.cli.app_commands import demo_session
    results = {}

    def measure(ctx, app, frames=150):
        t0, f0 = time.perf_counter(), app.frames
        ctx.yield_(frames)
        return (app.frames - f0) / (time.perf_counter() - t0)

    def bench(ctx, app):
        for name in ("Curves", "Components", "Main view", "Weights"):
            hello_imgui.get_runner_params().docking_params.dockable_window_of_name(name).focus_window_at_next_frame = True
        app.probe["enabled"] = False  # read-backs only for the latency part below
        ctx.yield_(30)
        app.ui.draw_views = False
        results["baseline"] = measure(ctx, app)
        app.ui.draw_views = True
        ctx.yield_(10)
        results["playing"] = measure(ctx, app)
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
