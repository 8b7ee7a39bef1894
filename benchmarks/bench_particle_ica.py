"""Decomposition of the built-in explosion, 100,000 particles x 120 frames (300,000 dims), at k = 5, beside
scikit-learn's FastICA (n_components=5, random_state=0, other defaults) on the same matrix, in the same run.

Target (issue 16): the decomposition in at most 1 s. Timed, each with one BLAS thread and with the default
count (threadpoolctl), best and median of the rounds, the load average printed:

- ``rtedit pipeline``: :func:`rtedit.pipeline.decompose` from the loaded PointMotion (particle features,
  the Gram route's whitening, spatial ICA with its starts): what ``rtedit decompose`` does after reading;
- ``MotionICA spatial`` / ``MotionICA temporal``: the fit alone on the matrix;
- ``sklearn temporal``: ``FastICA().fit(X)``, X frames x dims (the frames the samples, as MotionICA's
  temporal ICA);
- ``sklearn spatial``: ``FastICA().fit(X.T)`` (the dims the samples, as MotionICA's spatial ICA; its time
  courses are ``mixing_``).

Also printed for each: the best component's |r| with the plume's height (98th percentile of particle height
per frame) and with the centroid's horizontal drift (rtedit.analysis.plume).

Run: python benchmarks/bench_particle_ica.py [PARTICLES]
"""

from __future__ import annotations

import os
import sys
import time
import warnings

import numpy as np

from _common import best_and_median

TARGET_S = 1.0


def best_r(courses: np.ndarray, signal: np.ndarray) -> float:
    u = courses - courses.mean(axis=0)
    s = signal - signal.mean()
    return float(np.max(np.abs(s @ u) / (np.linalg.norm(s) * np.linalg.norm(u, axis=0) + 1e-300)))


def main() -> None:
    from sklearn.decomposition import FastICA
    from threadpoolctl import threadpool_limits

    from rtedit import pipeline
    from rtedit.analysis.plume import plume_signals
    from rtedit.decompose import MotionICA
    from rtedit.edit.settings import Decomposition, Settings
    from rtedit.synth.explosion import explosion
    warnings.simplefilter("ignore")
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 100_000
    k, seed = 5, 0
    t = time.perf_counter()
    cloud = explosion(n, seed=seed)
    made = time.perf_counter() - t
    x = cloud.positions.reshape(cloud.n_frames, -1)
    signals = plume_signals(cloud.positions, cloud.alive)
    print(f"explosion: {n} particles x {cloud.n_frames} frames = {x.shape[0]} x {x.shape[1]} matrix "
          f"({x.nbytes / 2 ** 20:.0f} MiB), simulated in {made:.1f} s; load average "
          + " ".join(f"{v:.2f}" for v in os.getloadavg()) + f" on {os.cpu_count()} cores")
    settings = Settings(decomposition=Decomposition(k, seed=seed))

    def ours_pipeline():
        return pipeline.decompose([cloud], settings).model.sources_

    def ours(independence):
        return lambda: MotionICA(k, random_state=seed, independence=independence).fit(x).sources_

    def sk_temporal():
        return FastICA(n_components=k, random_state=seed).fit_transform(x)

    def sk_spatial():
        ica = FastICA(n_components=k, random_state=seed)
        ica.fit(x.T)
        return ica.mixing_

    methods = [("rtedit pipeline (spatial)", ours_pipeline, 5), ("MotionICA spatial", ours("spatial"), 5),
               ("MotionICA temporal", ours("temporal"), 5), ("sklearn temporal", sk_temporal, 2),
               ("sklearn spatial", sk_spatial, 2)]
    print(f"{'method':28} {'1 thread s (best/median)':>25} {'default s (best/median)':>25} "
          f"{'|r| height':>10} {'|r| drift':>9}")
    for name, fn, rounds in methods:
        times = []
        for threads in (1, None):
            with threadpool_limits(threads):
                best, median = best_and_median(fn, repeat=rounds, warmup=1)
            times.append(f"{best:.3f} / {median:.3f}")
        courses = fn()
        print(f"{name:28} {times[0]:>25} {times[1]:>25} {best_r(courses, signals.height):10.3f} "
              f"{best_r(courses, signals.drift):9.3f}")
    print(f"target: the decomposition (rtedit pipeline) in at most {TARGET_S:g} s")


if __name__ == "__main__":
    main()
