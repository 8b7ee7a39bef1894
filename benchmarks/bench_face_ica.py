"""ICA on four joined 5-second face takes (neutral, sad, angry, happy: 4 x 601 frames x 327 marker
coordinates, head motion taken off) beside scikit-learn's FastICA (n_components=k, random_state=seed,
other defaults) on the same matrix, in the same run.

Target (issue 14): MotionICA's fit in at most 50 ms. Both fits are timed with one BLAS thread and with
the default count (threadpoolctl, which scikit-learn brings): on a busy machine with few cores a
multi-threaded BLAS mostly waits. Also printed: the whole preparation (joining,
head motion off) and each method's recovery of the known sources (the best component's |correlation| with
the blinks and the brow emphasis; the emotions' intensities as a subspace).

Run: python benchmarks/bench_face_ica.py
"""

from __future__ import annotations

import warnings

import numpy as np

from _common import best_and_median

EMOTIONS = ("neutral", "sad", "angry", "happy")
TARGET_MS = 50.0


def recovery(takes: dict, sources: np.ndarray) -> dict:
    """How well the components hold the known sources over the joined takes.

    Blinks and brow emphasis: the best component's |correlation|. The three
    emotions' intensities, each non-zero in its own take only, are not
    independent of one another (where one is on the others are off), so ICA
    gives them as a subspace: its smallest canonical correlation with the
    components.
    """
    def signal(kind, only=None):
        return np.concatenate([t.sources[kind][:, 0] * (1.0 if only in (None, e) else 0.0)
                               for e, t in takes.items()])
    u = sources - sources.mean(axis=0)
    out = {}
    for name in ("blink", "emphasis"):
        s = signal(name) - signal(name).mean()
        out[name] = float(np.max(np.abs(s @ u) / (np.linalg.norm(s) * np.linalg.norm(u, axis=0))))
    emotions = np.stack([signal("emotion", e) for e in EMOTIONS[1:]], axis=1)
    qa = np.linalg.qr(emotions - emotions.mean(axis=0))[0]
    qb = np.linalg.qr(u)[0]
    out["emotions (subspace)"] = float(np.linalg.svd(qa.T @ qb, compute_uv=False).min())
    return out


def main() -> None:
    from sklearn.decomposition import FastICA

    from rtedit.decompose import MotionICA
    from rtedit.decompose.marker_takes import join_takes
    from rtedit.synth.face import face_takes
    from threadpoolctl import threadpool_info, threadpool_limits
    warnings.simplefilter("ignore")
    k, seed = 9, 0
    takes = face_takes(EMOTIONS)
    markers = [t.markers for t in takes.values()]
    x = join_takes(markers, names=EMOTIONS).x
    prep = best_and_median(lambda: join_takes(markers, names=EMOTIONS), repeat=7, warmup=1)[1]
    print(f"four joined 5 s takes ({', '.join(EMOTIONS)}): {x.shape[0]} frames x {x.shape[1]} dims, k = {k}")
    print(f"  joining + head motion off    {prep * 1e3:7.1f} ms")
    threads = max((p.get("num_threads", 1) for p in threadpool_info()), default=1)
    # A multi-threaded BLAS on a busy machine with few cores spends more time waiting than working: both methods
    # are timed with one BLAS thread and with the default count.
    for limit in (1, threads) if threads > 1 else (1,):
        with threadpool_limits(limit):
            ours = best_and_median(lambda: MotionICA(k, random_state=seed).fit(x), repeat=15, warmup=2)
            base = best_and_median(lambda: FastICA(n_components=k, random_state=seed).fit(x), repeat=15, warmup=2)
        print(f"  BLAS threads {limit}:")
        print(f"    rtedit MotionICA.fit       {ours[1] * 1e3:7.1f} ms median ({ours[0] * 1e3:.1f} best)  "
              f"target <= {TARGET_MS:g} ms: {'met' if ours[1] * 1e3 <= TARGET_MS else 'MISSED'}")
        print(f"    scikit-learn FastICA.fit   {base[1] * 1e3:7.1f} ms median ({base[0] * 1e3:.1f} best)  "
              f"speed-up {base[1] / ours[1]:.1f}x")
    r_ours = recovery(takes, MotionICA(k, random_state=seed).fit(x).sources_)
    r_base = recovery(takes, FastICA(n_components=k, random_state=seed).fit_transform(x))
    print(f"  {'known source':20} {'rtedit':>7} {'sklearn':>8}")
    for name in r_ours:
        print(f"  {name:20} {r_ours[name]:7.3f} {r_base[name]:8.3f}")

if __name__ == "__main__":
    main()
