"""Frame time of the face view in software (Mesa llvmpipe) at 1280x720 with live component weights.

The built-in neutral and sad takes (5 s each, 120 fps) joined and decomposed
(k = 9), drawn on the built-in face (11,248 vertices, 12,247 with the mouth
cavity, eyeballs and neck cap; 24,200 triangles) through the GPU path: per
frame the 9 coefficients and the head's transform are uploaded, two compute
passes deform the mesh and recompute its normals, then it is drawn. Every
frame changes a weight (a slider being dragged), so no frame is a repeat.

Baseline in the same run: the empty frame (clear + resolve). Also: the same
face through the CPU path (positions and normals from numpy each frame, the
fallback), with the heat map, with the markers, and the grid of component
faces (10 cells). Wall time per frame including ctx.finish(), the mean of
the best of several rounds (the 2-core machine is shared: the load average
is printed); antialiasing none (the interactive default on a software
rasteriser), FXAA and 4x MSAA (the export default). Target: the face view at
60 fps or more.

With ``--editor``: the face demo in the editor instead (``rtedit demo face``'s
session under Xvfb at 1280x720, playing: A, B and the result in the main
view, the Face panel's heat map, the component grid), frames per second
beside the interface alone (the same window with the 3-D views off) and
with the grid's cells drawn as faces; target 30 fps. The tests' read-backs are off
while it measures. ``--baseline COMMIT``: the same scenario on that commit's
code too (``git archive`` into a temporary folder, its own shaders), one after
the other in the same run.

Run: python benchmarks/bench_face_view.py [--frames N] [--rounds R] [--editor [--baseline COMMIT]]
"""

from __future__ import annotations

import argparse
import os
import time
import warnings

import numpy as np

SIZE = (1280, 720)
TARGET_FPS = 60.0


def timed(fr, views, tracks, frames: int, rounds: int, n_warm: int = 3) -> float:
    """Seconds per frame (the best round's mean), with a live weight change on every frame."""
    ctx = fr.ctx
    for i in range(n_warm):
        fr.draw(views, i / 30)
        ctx.finish()
    best = float("inf")
    for r in range(rounds):
        t = time.perf_counter()
        for i in range(frames):
            for tr in tracks:
                if hasattr(tr, "weights"):
                    tr.weights[i % tr.k] = 0.5 + 0.5 * np.cos(0.3 * (i + r * frames))  # a slider being dragged
            fr.draw(views, (i + r * frames) / 30)
            fr.target.resolve()
            ctx.finish()
        best = min(best, (time.perf_counter() - t) / frames)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=20, help="frames per round")
    parser.add_argument("--rounds", type=int, help="rounds (default 5; with --editor: runs of each, default 3)")
    parser.add_argument("--editor", action="store_true", help="the face demo in the editor under Xvfb instead")
    parser.add_argument("--baseline", metavar="COMMIT", help="with --editor: that commit's code measured too")
    args = parser.parse_args()
    if args.editor:
        editor(args.baseline, args.rounds or 3)
        return
    from rtedit.decompose import MotionICA
    from rtedit.decompose.marker_takes import join_takes
    from rtedit.render.compose import FrameRenderer, View
    from rtedit.render.context import headless_context
    from rtedit.render.face_layer import FaceModelTrack
    from rtedit.render.face_views import face_grid, face_view
    from rtedit.synth.face import face_takes
    warnings.simplefilter("ignore")
    ctx = headless_context()
    print(f"{ctx.info['GL_RENDERER']}, {SIZE[0]}x{SIZE[1]}; load average {os.getloadavg()[0]:.1f} on "
          f"{os.cpu_count()} cores")
    takes = face_takes(("neutral", "sad"))
    t = time.perf_counter()
    model = MotionICA(9, random_state=0).fit(join_takes([tk.markers for tk in takes.values()]))
    print(f"join + fit: {1e3 * (time.perf_counter() - t):.0f} ms")
    t = time.perf_counter()
    face = face_view(ctx, model, SIZE, take=1)
    print(f"face track (map, parts, bases, upload): {1e3 * (time.perf_counter() - t):.0f} ms; "
          f"{face[0].tracks[0].geometry.n_vertices} vertices, {len(face[0].tracks[0].geometry.triangles)} triangles")
    cpu = [View([FaceModelTrack(ctx, model, take=1, gpu=False)], face[0].camera, (0, 0) + SIZE, follow=False,
                ground=False)]
    heat = face_view(ctx, model, SIZE, take=1)
    heat[0].tracks[0].show_influence(0)
    markers = face_view(ctx, model, SIZE, take=1)
    markers[0].tracks[0].layer.show_markers = True
    grid = face_grid(ctx, model, SIZE, take=1)
    rows = [("empty frame (clear + resolve): baseline", []),
            ("face view, live weights (GPU path)", face),
            ("face view, live weights (CPU path, fallback)", cpu),
            ("face view with the heat map (GPU path)", heat),
            ("face view with the markers (GPU path)", markers),
            (f"grid of component faces, {len(grid)} cells (GPU path)", grid)]
    modes = ("none", "fxaa", "msaa")
    renderers = {m: FrameRenderer(ctx, SIZE, antialias=m) for m in modes}
    print(f"{'scene':52} " + " ".join(f"{m + ' ms':>9} {'fps':>6}" for m in modes))
    results = {}
    for name, views in rows:
        tracks = [tr for v in views for tr in v.tracks]
        cells = []
        for m in modes:
            dt = timed(renderers[m], views, tracks, args.frames, args.rounds or 5)
            results[(name, m)] = dt
            cells.append(f"{dt * 1e3:9.1f} {1 / dt:6.1f}")
        print(f"{name:52} " + " ".join(cells))
    fps = 1.0 / results[("face view, live weights (GPU path)", "none")]
    print(f"face view (GPU path, no antialiasing): {fps:.0f} fps; target {TARGET_FPS:.0f}: "
          f"{'met' if fps >= TARGET_FPS else 'NOT met'}; load average now {os.getloadavg()[0]:.1f}")


def editor(baseline: str | None = None, rounds_n: int = 3) -> None:
    """The face demo playing in the editor (tests/gui_scenarios_face.py's ``playing``), under Xvfb, the
    best of ``rounds_n`` runs; with ``baseline`` (a commit) the same scenario on that commit's code, the
    two taking turns."""
    import shutil
    import subprocess
    import sys
    import tempfile
    from pathlib import Path
    repo = Path(__file__).resolve().parent.parent
    env = dict(os.environ)
    xvfb = None
    if not env.get("DISPLAY"):
        if shutil.which("Xvfb") is None:
            sys.exit("--editor needs a display or Xvfb (apt-get install xvfb)")
        xvfb = subprocess.Popen(["Xvfb", ":78", "-screen", "0", "1600x1000x24", "-nolisten", "tcp"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(1.0)
        env["DISPLAY"] = ":78"
    try:
        with tempfile.TemporaryDirectory() as work:
            codes = {"this checkout": None}
            if baseline:
                code = codes[f"baseline {baseline}"] = Path(work) / "base"
                code.mkdir()
                archive = subprocess.run(["git", "-C", str(repo), "archive", baseline], check=True,
                                         capture_output=True).stdout
                subprocess.run(["tar", "-x", "-C", str(code)], input=archive, check=True)
                (code / "rtedit" / "shaders").symlink_to("../shaders")  # its own shaders, not this checkout's
            rounds = {name: [] for name in codes}
            for i in range(rounds_n):  # taking turns, so that the shared machine's load falls on both
                for j, (name, code) in enumerate(codes.items()):
                    rounds[name].append(_playing(repo, env, Path(work) / f"run{i}_{j}", code))
            runs = [(name, {key: max(r[key] for r in rs) for key in rs[0]}) for name, rs in rounds.items()]
    finally:
        if xvfb is not None:
            xvfb.terminate()
    print(f"the face demo in the editor, 1280x720, playing, the best of {rounds_n} runs each "
          f"(load average {os.getloadavg()[0]:.1f}):")
    for name, r in runs:
        print(f"  {name}:")
        print(f"    the interface alone (3-D views off): baseline  {r['fps_ui_alone']:6.1f} fps")
        print(f"    A, B and the result, the Face panel, the grid   {r['fps']:6.1f} fps; target 30: "
              f"{'met' if r['fps'] >= 30 else 'NOT met'}")
        print(f"    the same with the grid's cells as faces         {r['fps_faces_grid']:6.1f} fps")


def _playing(repo, env: dict, work, code) -> dict:
    """The ``face.playing`` scenario in its own editor process with a fresh layout, on ``code``'s rtedit
    (a folder for PYTHONPATH) or this checkout's."""
    import json
    import subprocess
    import sys
    work.mkdir()
    env = dict(env, XDG_STATE_HOME=str(work), **({"PYTHONPATH": str(code)} if code else {}))
    subprocess.run([sys.executable, str(repo / "tests" / "gui_scenarios.py"), "face.playing", str(work)],
                   env=env, check=True, capture_output=True, timeout=600)
    r = json.loads((work / "face.playing.json").read_text())
    if "exception" in r:
        sys.exit(r["exception"])
    return r


if __name__ == "__main__":
    main()
