"""MotionICA beside scikit-learn's FastICA (n_components=k, random_state=seed, other defaults),
on the same matrices, in the same run.

Targets: joined clips no slower than the baseline; 200 frames x 30,000 dims
of known sources at least 5x faster with equal or better recovery.

Run: python benchmarks/bench_ica.py
"""

from __future__ import annotations

import warnings

import numpy as np

from _common import best_and_median, clip


def recovery(true: np.ndarray, found: np.ndarray) -> float:
    k = true.shape[1]
    return float(np.abs(np.corrcoef(true.T, found.T)[:k, k:]).max(axis=1).min())


def known_sources(n=200, dims=30000, k=5, seed=0):
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 8, n)
    s = np.c_[np.sin(2 * t), np.sign(np.sin(3 * t)), (t * 1.7) % 2 - 1, np.sin(5 * t) ** 3, rng.laplace(size=n)][:, :k]
    return s, s @ rng.normal(size=(dims, k)).T + 0.01 * rng.normal(size=(n, dims))


def main() -> None:
    from sklearn.decomposition import FastICA

    from rtedit.decompose import MotionICA, join
    from rtedit.io import load
    warnings.simplefilter("ignore")
    k, seed = 5, 0
    cases = []
    for a, b in (("xia/neutral_01_000.bvh", "xia/depressed_13_000.bvh"), ("cmu/35_01.bvh", "cmu/35_17.bvh")):
        x = join([load(clip(a)), load(clip(b))]).x
        cases.append((f"{a} + {b}", x, None))
    s, x = known_sources()
    cases.append(("known sources 200 x 30000", x, s))
    print(f"{'matrix':48} {'frames x dims':>14} {'rtedit ms':>10} {'sklearn ms':>10} {'speed-up':>8} {'recovery':>17}")
    for name, x, truth in cases:
        repeat = 3 if x.shape[1] > 1000 else 15
        ours = best_and_median(lambda: MotionICA(k, random_state=seed).fit(x), repeat=repeat, warmup=1)[1]
        base = best_and_median(lambda: FastICA(n_components=k, random_state=seed).fit(x), repeat=repeat, warmup=1)[1]
        rec = ""
        if truth is not None:
            r_ours = recovery(truth, MotionICA(k, random_state=seed).fit(x).sources_)
            r_base = recovery(truth, FastICA(n_components=k, random_state=seed).fit_transform(x))
            rec = f"{r_ours:.4f} vs {r_base:.4f}"
        print(f"{name:48} {x.shape[0]:6d} x {x.shape[1]:<6d} {ours * 1e3:10.1f} {base * 1e3:10.1f} "
              f"{base / ours:7.1f}x {rec:>17}")


if __name__ == "__main__":
    main()
