"""Benchmark: writing USD beside writing the same data as NPZ, in the same run, with the file sizes.

Two inputs: the built-in explosion (100,000 particles x 120 frames: positions,
ids, births, temperature and age) and a 4,000-frame, 31-joint CMU skeleton
(139_33's captured frames repeated). Each is written through ``rtedit.io.save``
as ``.npz`` (the baseline), ``.usdc`` (USD's binary crate, what ``.usd``
writes) and, for the skeleton, ``.usda`` (text), taking turns in each round;
best and median over the rounds. Target: USD within 2x the NPZ time.

Usage: python benchmarks/bench_usd_write.py [--particles N] [--rounds R]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import clip


def _inputs(n_particles: int):
    from rtedit.io import load
    from rtedit.motion.motion import concatenate
    from rtedit.synth.explosion import explosion
    t = time.perf_counter()
    particles = explosion(n_particles, frames=120)
    print(f"explosion: {particles.n_points} particles x {particles.n_frames} frames "
          f"({time.perf_counter() - t:.1f} s to simulate)")
    walk = load(clip("cmu/139_33_first600.bvh"))[1:]
    skeleton = concatenate([walk] * (4000 // walk.n_frames + 1))[:4000]
    print(f"skeleton: {skeleton.n_frames} frames, {len(skeleton.skeleton.body_joints)} joints "
          f"(+{sum(skeleton.skeleton.end_sites)} End Sites)")
    return particles, skeleton


def _rows(label: str, data, folder: Path, suffixes: tuple, rounds: int) -> dict:
    """Best and median seconds per suffix, the suffixes taking turns in every round (the machine is
    shared: a busy moment then costs each of them alike)."""
    from rtedit.io import save
    times = {s: [] for s in suffixes}
    for r in range(rounds + 1):  # the first round warms up
        for s in suffixes:
            t = time.perf_counter()
            save(data, folder / f"{label}{s}", force=True)
            if r:
                times[s].append(time.perf_counter() - t)
    for s in suffixes:
        size = os.path.getsize(folder / f"{label}{s}") / 2 ** 20
        print(f"  {s:6} best {min(times[s]):7.3f} s  median {statistics.median(times[s]):7.3f} s  {size:8.1f} MiB")
    return {s: min(v) for s, v in times.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--particles", type=int, default=100_000)
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    particles, skeleton = _inputs(args.particles)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for label, data, suffixes in (("particles", particles, (".npz", ".usdc")),
                                      ("skeleton", skeleton, (".npz", ".usdc", ".usda"))):
            print(f"{label}:")
            times = _rows(label, data, folder, suffixes, args.rounds)
            ratio = times[".usdc"] / times[".npz"]
            print(f"  USD / NPZ = {ratio:.2f} (target <= 2): {'met' if ratio <= 2 else 'NOT met'}")


if __name__ == "__main__":
    main()
