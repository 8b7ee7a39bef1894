"""Frame time of the renderer in software (Mesa llvmpipe) at 1280x720, wall time per
frame including ctx.finish(), for each antialiasing mode: none (the interactive
default on a software rasteriser), FXAA, and 4x MSAA (the export default).

Baseline in the same run: an empty frame (clear + MSAA resolve). Cases: one
CMU skeleton (CPU path: FK positions uploaded per frame); the 6-cell
component grid (GPU path: coefficients per frame); a 100,000-point cloud
from 5 components through the GPU path and through the CPU path.
Targets: 60, 30 and 30 fps.

Run: python benchmarks/bench_render.py
"""

from __future__ import annotations

import time
import warnings


from _common import clip

SIZE = (1280, 720)


def timed(fr, views, frames: int = 40, n_warm: int = 3) -> float:
    ctx = fr.ctx
    for i in range(n_warm):
        fr.draw(views, i / 30)
        ctx.finish()
    t = time.perf_counter()
    for i in range(frames):
        fr.draw(views, i / 30)
        fr.target.resolve()
        ctx.finish()
    return (time.perf_counter() - t) / frames


def main() -> None:
    from rtedit.decompose import MotionICA, join
    from rtedit.io import load
    from rtedit.render.compose import FrameRenderer, View
    from rtedit.render.context import headless_context
    from rtedit.render.tracks import ModelTrack, PointsTrack
    from rtedit.render.views import component_grid, motions_view
    from rtedit.synth.explosion import explosion
    warnings.simplefilter("ignore")
    ctx = headless_context()
    print(f"{ctx.info['GL_RENDERER']}, {SIZE[0]}x{SIZE[1]}")
    walk, run = load(clip("cmu/35_01.bvh")), load(clip("cmu/35_17.bvh"))
    model = MotionICA(5).fit(join([walk, run]))
    cloud = explosion(100_000, frames=40)
    cloud_model = MotionICA(5).fit(cloud)
    skeleton = motions_view(ctx, [walk[1:]], SIZE)
    grid = component_grid(ctx, model, SIZE)
    cam = motions_view(ctx, [cloud], SIZE)[0].camera
    gpu_cloud = [View([ModelTrack(ctx, cloud_model)], cam, (0, 0) + SIZE)]
    cpu_cloud = [View([PointsTrack(ctx, cloud)], cam, (0, 0) + SIZE)]
    rows = [("empty frame (clear + resolve): baseline", []),
            ("one CMU skeleton (CPU path)", skeleton),
            ("component grid, 6 cells (GPU path)", grid),
            ("100k-point cloud, 5 components, GPU path", gpu_cloud),
            ("100k-point cloud, CPU path (positions per frame)", cpu_cloud)]
    modes = ("none", "fxaa", "msaa")
    renderers = {m: FrameRenderer(ctx, SIZE, antialias=m) for m in modes}
    print(f"{'scene':52} " + " ".join(f"{m + ' ms':>9} {'fps':>6}" for m in modes))
    for name, views in rows:
        cells = []
        for m in modes:
            dt = timed(renderers[m], views)
            cells.append(f"{dt * 1e3:9.1f} {1 / dt:6.1f}")
        print(f"{name:52} " + " ".join(cells))


if __name__ == "__main__":
    main()
