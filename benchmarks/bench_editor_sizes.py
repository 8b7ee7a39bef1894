"""The editor under Xvfb (llvmpipe) at two window sizes, beside an earlier commit in the same run.

Each measurement runs the real editor window in its own process on the demo
(walk + sneak, the sneaky walk playing), with the main view, the component
grid and the curves visible and the editor's default antialiasing:

- ``play``: frames per second while playing;
- ``ui``: the same with the 3-D views off (the interface's own cost, the baseline);
- ``export``: frames per second of the interface while an MP4 export of the demo runs.

Run: python benchmarks/bench_editor_sizes.py [--baseline DIR] [--seconds S]
(DIR: a checkout of an earlier commit, e.g. ``git worktree add /tmp/base 38a379d``;
it runs with PYTHONPATH=DIR).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from bench_editor import with_display  # the same Xvfb start-up

REPO = Path(__file__).resolve().parent.parent
SIZES = ((1600, 960), (1280, 720))

# Runs inside the measured process; works with the editor before and after its split into panels.
MEASURE = r'''
import json, sys, tempfile, time
from pathlib import Path
mode, width, height, seconds = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
from imgui_bundle import hello_imgui
try:
    from rtedit.app.runner import run
except ImportError:
    from rtedit.app.editor import run
from rtedit.cli.app_commands import demo_session
out = {}

def test(ctx, app):
    ui = getattr(app, "ui", app)
    playback = ui.playback if hasattr(ui, "playback") else app.session.playback
    for _ in range(600):
        ctx.yield_(1)
        if app.session.processed_is_current and not app.session.working:
            break
    ui.draw_views = mode != "ui"
    playback.playing = True
    if mode == "export":  # typed and pressed as a user does (GL work must stay on the GUI thread)
        hello_imgui.get_runner_params().docking_params.dockable_window_of_name("File").focus_window_at_next_frame = True
        ctx.yield_(2)
        ctx.set_ref("File")
        ctx.item_input_value("**/##export", str(Path(tempfile.mkdtemp()) / "bench.mp4"))
        ctx.item_click("**/Export")
    ctx.yield_(10)
    f0, t0 = app.frames, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        ctx.yield_(1)
        if mode == "export" and getattr(ui, "video", None) is None:
            break
    out["fps"] = (app.frames - f0) / (time.perf_counter() - t0)
    hello_imgui.get_runner_params().app_shall_exit = True

run(demo_session(), test=test, size=(width, height))
print("RESULT " + json.dumps(out))
'''


def measure(code: Path, mode: str, size: tuple[int, int], seconds: float) -> float:
    env = dict(os.environ, PYTHONPATH=str(code), XDG_STATE_HOME=tempfile.mkdtemp())
    r = subprocess.run([sys.executable, "-c", MEASURE, mode, str(size[0]), str(size[1]), str(seconds)],
                       env=env, capture_output=True, text=True, timeout=600, cwd=tempfile.mkdtemp())
    line = next((ln for ln in r.stdout.splitlines() if ln.startswith("RESULT ")), None)
    if line is None:
        raise RuntimeError(f"{code} {mode} {size}: {r.stderr[-1500:]}")
    return json.loads(line[len("RESULT "):])["fps"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--baseline", type=Path, help="a checkout of an earlier commit, measured in the same run")
    parser.add_argument("--seconds", type=float, default=6.0, help="seconds per measurement (default 6)")
    args = parser.parse_args()
    with_display()
    codes = [("this checkout", REPO)] + ([("baseline", args.baseline.resolve())] if args.baseline else [])
    print(f"{'code':14} {'size':>9} {'ui alone':>9} {'playing':>8} {'exporting':>10}  (frames per second)")
    for size in SIZES:
        for name, code in codes:
            figures = [measure(code, mode, size, args.seconds) for mode in ("ui", "play", "export")]
            print(f"{name:14} {size[0]}x{size[1]:<4} " + " ".join(f"{f:9.1f}" for f in figures), flush=True)


if __name__ == "__main__":
    main()
