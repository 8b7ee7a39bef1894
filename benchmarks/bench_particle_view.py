"""Frame time of particles drawn as soft sprites in software (Mesa llvmpipe) at 1280x720 with live weights.

The built-in explosion (100,000 particles, 120 frames; 1,000,000 particles,
24 frames: the frame count does not change what a frame draws) decomposed
(k = 5) and drawn through the GPU path: per frame only the 5 coefficients
go up (a weight changes every frame, as a slider being dragged), positions
and temperatures are reconstructed in the vertex shader, the sprites are
the product's defaults (``particle_layer.sprite_size``: one mean spacing of
the particles in their volume, wider as they cool; ``sprite_intensity``).
The frames played run over the whole clip, so the fireball, the cap and
the smoke all count.

Baseline in the same run: the plain point path of before (``ModelTrack``'s
point cloud: round height-coloured points, splatted by a compute shader
above 20,000 points) on the same model, camera and frames. Antialiasing:
the editor's default on a software rasteriser (``auto``: none) and
``rtedit render``'s (4x MSAA). Wall time per frame including ctx.finish(),
and this process's CPU time (llvmpipe's threads included: steadier than the
wall time when the 2-core machine is shared), the best round's mean, the
two scenes taking turns round by round; the load average is printed. Targets: 100,000 particles at 50 fps or more, 1,000,000 at 10.

With ``--editor``: the explosion demo (``rtedit demo explosion``'s session,
50,000 particles) playing in the editor under Xvfb at 1280x720: the original
and the edit in the main view, the component grid; frames per second
beside the interface alone (the same window with the 3-D views off) and
with the trails on; target 30 fps, the best of ``--rounds`` runs.

Run: python benchmarks/bench_particle_view.py [--frames N] [--rounds R] [--only 100k|1m] [--editor]
"""

from __future__ import annotations

import argparse
import os
import time
import warnings

import numpy as np

SIZE = (1280, 720)
TARGETS = {100_000: 50.0, 1_000_000: 10.0}
FRAMES_OF = {100_000: 120, 1_000_000: 24}


def frame_costs(fr, scenes: dict, frames: int, rounds: int) -> dict:
    """Per scene, the best round's mean wall time and CPU time (this process's, llvmpipe's threads included)
    per frame, a weight changing every frame, over the whole clip; the scenes take turns round by round, so
    that the shared machine's load falls on each alike."""
    best = {name: (float("inf"), float("inf")) for name in scenes}
    for r in range(rounds + 1):  # the first round warms up
        for name, views in scenes.items():
            tracks = [tr for v in views for tr in v.tracks]
            n, fps = tracks[0].n_frames, tracks[0].fps
            step = max(1, n // frames)
            wall, cpu = time.perf_counter(), time.process_time()
            for i in range(frames):
                for tr in tracks:
                    tr.weights[i % tr.k] = 1.0 + 0.4 * np.sin(0.7 * (i + r * frames))
                fr.draw(views, ((i * step + r) % n) / fps)
                fr.target.resolve()
                fr.ctx.finish()
            cost = ((time.perf_counter() - wall) / frames, (time.process_time() - cpu) / frames)
            if r:
                best[name] = tuple(min(a, b) for a, b in zip(best[name], cost))
    return best


def measure(ctx, n: int, frames: int, rounds: int) -> dict:
    """(wall, CPU) seconds per frame of the sprites and of the plain points for ``n`` particles, per
    antialiasing mode."""
    from rtedit import pipeline
    from rtedit.edit.settings import Decomposition, Settings
    from rtedit.render.compose import FrameRenderer, View, frame_view
    from rtedit.render.particle_tracks import ParticleModelTrack
    from rtedit.render.tracks import ModelTrack
    from rtedit.synth.explosion import explosion
    t = time.perf_counter()
    cloud = explosion(n, frames=FRAMES_OF[n], seed=0)
    model = pipeline.decompose([cloud], Settings(decomposition=Decomposition(5, seed=0))).model
    del cloud
    print(f"{n:,} particles x {FRAMES_OF[n]} frames simulated and decomposed: {time.perf_counter() - t:.1f} s")
    sprites = ParticleModelTrack(ctx, model)
    plain = ModelTrack(ctx, model)
    cam = frame_view([sprites], SIZE, follow=False)
    layer = sprites.layer
    print(f"  sprites: {layer.size:.3f} m across when hot, {layer.intensity:.3f} intensity (the defaults), "
          f"{'splatted by a compute pass' if layer.splatted else 'point sprites'}")
    scenes = {name: [View([track], cam, (0, 0) + SIZE, follow=False)]
              for name, track in (("plain points (baseline)", plain), ("soft sprites", sprites))}
    out = {}
    for mode in ("auto", "msaa"):
        fr = FrameRenderer(ctx, SIZE, antialias=mode)
        for name, cost in frame_costs(fr, scenes, frames, rounds).items():
            out[(name, mode)] = cost
        fr.release()
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=24, help="frames per round")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--only", choices=["100k", "1m"], default=None)
    parser.add_argument("--editor", action="store_true", help="the explosion demo in the editor under Xvfb")
    args = parser.parse_args()
    if args.editor:
        editor(args.rounds)
        return
    from rtedit.render.context import headless_context
    warnings.simplefilter("ignore")
    ctx = headless_context()
    print(f"{ctx.info['GL_RENDERER']}, {SIZE[0]}x{SIZE[1]}; load average {os.getloadavg()[0]:.1f} on "
          f"{os.cpu_count()} cores")
    counts = {"100k": [100_000], "1m": [1_000_000], None: [100_000, 1_000_000]}[args.only]
    for n in counts:
        r = measure(ctx, n, args.frames, args.rounds)
        print(f"  {'':26} {'auto (none): ms':>15} {'fps':>6} {'CPU ms':>7}   {'msaa: ms':>9} {'fps':>6} {'CPU ms':>7}")
        for name in ("plain points (baseline)", "soft sprites"):
            cells = [f"{w * 1e3:15.1f} {1 / w:6.1f} {c * 1e3:7.1f}" for w, c in (r[(name, m)] for m in ("auto", "msaa"))]
            print(f"  {name:26} " + "   ".join(cells))
        fps = 1 / r[("soft sprites", "auto")][0]
        ratio = r[("soft sprites", "auto")][1] / r[("plain points (baseline)", "auto")][1]
        print(f"  {n:,} soft sprites at the editor's default: {fps:.1f} fps (CPU {ratio:.2f} x the baseline's); "
              f"target {TARGETS[n]:.0f}: {'met' if fps >= TARGETS[n] else 'NOT met'}; "
              f"load average now {os.getloadavg()[0]:.1f}")


def editor(rounds: int) -> None:
    """The ``particles.playing`` scenario of tests/gui_scenarios_particles.py, the best of ``rounds`` runs
    (without a display, the benchmark runs itself again under xvfb-run)."""
    import json
    import shutil
    import subprocess
    import sys
    import tempfile
    from pathlib import Path
    if not os.environ.get("DISPLAY"):
        if shutil.which("xvfb-run") is None:
            sys.exit("--editor needs a display or xvfb-run (apt-get install xvfb)")
        os.execvp("xvfb-run", ["xvfb-run", "-a", "-s", "-screen 0 1600x1000x24", sys.executable, *sys.argv])
    scenarios = Path(__file__).resolve().parent.parent / "tests" / "gui_scenarios.py"
    runs = []
    with tempfile.TemporaryDirectory() as work:
        for i in range(rounds):
            folder = Path(work) / f"run{i}"
            folder.mkdir()
            subprocess.run([sys.executable, str(scenarios), "particles.playing", str(folder)], check=True,
                           env=dict(os.environ, XDG_STATE_HOME=str(folder)), capture_output=True, timeout=600)
            r = json.loads((folder / "particles.playing.json").read_text())
            if "exception" in r:
                sys.exit(r["exception"])
            runs.append(r)
    best = {key: max(r[key] for r in runs) for key in runs[0]}
    print(f"the explosion demo (50,000 particles) in the editor, 1280x720, playing, the best of {rounds} runs "
          f"(load average {os.getloadavg()[0]:.1f}):")
    print(f"  the interface alone (3-D views off): baseline   {best['fps_ui_alone']:6.1f} fps")
    print(f"  the original and the edit, the component grid  {best['fps']:6.1f} fps; target 30: "
          f"{'met' if best['fps'] >= 30 else 'NOT met'}")
    print(f"  the same with the trails                        {best['fps_trails']:6.1f} fps")


if __name__ == "__main__":
    main()
