"""The explosion simulation: 100,000 particles x 120 frames at 33 fps (issue 16: at most 5 s on this
2-core machine, so that the demo starts quickly), beside the 60-line blob it replaced, in the same run.

The old blob (``old_blob`` below, as it was in rtedit.synth.explosion) integrated every particle with
its own forces, one explicit Euler step a frame, and made a mound of dots; the new one
(rtedit.synth.explosion.explosion) reads an axisymmetric vortex-ring flow from an (r, y) grid with the
midpoint rule and substeps. Also printed: the substeps the new one took, its cap-to-stem ratio at
mid-sequence and the old blob's on the same measure (rtedit.synth.explosion.plume_shape).

Run: python benchmarks/bench_explosion.py [PARTICLES] [--repeat N]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

TARGET_S = 5.0


def old_blob(n_particles: int = 2000, *, frames: int = 100, fps: float = 33.0, seed: int = 0,
             lift: float = 9.0, burst: float = 6.0, drag: float = 1.2, swirl: float = 1.5):
    """The explosion before issue 16, verbatim but for its return (positions only)."""
    rng = np.random.default_rng(seed)
    direction = rng.normal(size=(n_particles, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    direction[:, 1] = np.abs(direction[:, 1])
    speed = burst * rng.gamma(2.0, 0.5, size=n_particles)
    pos = rng.normal(scale=0.15, size=(n_particles, 3)) + [0.0, 0.2, 0.0]
    vel = direction * speed[:, None]
    buoyancy = lift * rng.uniform(0.6, 1.4, size=n_particles)
    dt = 1.0 / fps
    out = np.empty((frames, n_particles, 3))
    for f in range(frames):
        out[f] = pos
        t = f * dt
        radial = pos * np.array([1.0, 0.0, 1.0])
        r = np.linalg.norm(radial, axis=1, keepdims=True) + 1e-6
        height = pos[:, 1:2]
        top = np.clip((height - height.mean()) / (height.std() + 1e-6), -2, 2)
        roll = swirl * np.tanh(top) * np.exp(-t / 3.0)
        acc = np.zeros_like(pos)
        acc[:, 1] = buoyancy * np.exp(-t / 1.0) - 9.81 * 0.15
        acc += (radial / r) * roll
        acc[:, 1:2] -= np.abs(roll) * 0.3 * (top > 0)
        vel = vel + dt * (acc - drag * vel)
        pos = pos + dt * vel
        pos[:, 1] = np.maximum(pos[:, 1], 0.0)
    return out


def timed(fn, repeat: int):
    times, result = [], None
    for _ in range(repeat):
        result = None  # free the previous run's arrays first
        t = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t)
    return min(times), statistics.median(times), result


def main() -> None:
    from rtedit.synth.explosion import explosion, plume_shape
    ap = argparse.ArgumentParser()
    ap.add_argument("particles", nargs="?", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    n, frames, fps = args.particles, 120, 33.0
    best_old, med_old, old = timed(lambda: old_blob(n, frames=frames, fps=fps), args.repeat)
    old_shape = plume_shape(old[frames // 2])
    old = None
    best, med, new = timed(lambda: explosion(n, frames=frames, fps=fps), args.repeat)
    shape = plume_shape(new, frames // 2)
    print(f"{n} particles x {frames} frames at {fps:g} fps, best / median of {args.repeat}")
    print(f"  new explosion (vortex ring, grid, midpoint):  {best:6.2f} s / {med:6.2f} s   "
          f"(target {TARGET_S:g} s: {'met' if med <= TARGET_S else 'NOT met'})")
    print(f"  old blob (per-particle forces, Euler):        {best_old:6.2f} s / {med_old:6.2f} s")
    print(f"  cap / stem radius at frame {frames // 2}: new {shape['ratio']:.2f} "
          f"(cap {shape['cap_radius']:.2f} m, stem {shape['stem_radius']:.2f} m, top {shape['top']:.1f} m); "
          f"old {old_shape['ratio']:.2f} (top {old_shape['top']:.1f} m)")


if __name__ == "__main__":
    main()
