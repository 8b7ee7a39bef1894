"""Style transfer against ground truth on the Bandai-Namco set: how far each way moves the normal run's
posture toward the run performed in the style, beside the constant-offset baseline in the same run.

The base is run_normal_001 tiled to four cycles, the truth run_S_001, the style from walk_S_001:
joined with the base (the paper's way), learned from walk_normal_001 and walk_S_001
(``--style-neutral``), and, as a proposal, the two walks' posture difference per phase of the gait
cycle added at the base's phase (``phase offset``; ``phase ICA`` the same through the style
components of a 5-component ICA of the two walks). The baseline adds the exact constant posture
difference of walk_S and walk_normal to the base. Shares: 1 at the truth, 0 at the base
(rtedit.analysis.style_truth); "phase" is the share on the ten phase bins' descriptors.

Usage: python benchmarks/style_ground_truth.py [--data DIR] [--styles S,S,...] [--no-bins]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

from rtedit import pipeline
from rtedit.analysis import style_truth as st
from rtedit.edit.postprocess import PostOptions, finish
from rtedit.edit.settings import Preparation, Settings
from rtedit.edit.transfer import TransferSpec
from rtedit.io import load
from rtedit.motion.loops import tile

STYLES = ("old", "tired", "sad", "happy", "angry", "giant", "active", "childish", "chimpira", "feminine",
          "masculinity", "musical", "not-confident", "proud")
NAMED = STYLES[:6]   # the styles issue 13's acceptance is over
LOOPS = 4
WAYS = ("joined", "neutral", "phase offset", "phase ICA")


def clip_path(data: Path, content: str, style: str) -> Path:
    path = data / "mocap" / "bandai" / f"dataset-1_{content}_{style}_001.bvh"
    if not path.is_file():
        sys.exit(f"benchmark needs {path} (set RTEDIT_SHARED_DATA or --data to the shared data folder)")
    return path


def joined(base_path: Path, style_path: Path):
    """The paper's way: base and style joined, decomposed, the style components replaced."""
    out = pipeline.run([str(base_path), str(style_path)],
                       Settings(prepare=Preparation(loops=(LOOPS, 1)), transfer=TransferSpec()))
    return out.result


def neutral(base_path: Path, style_path: Path, neutral_path: Path):
    """``rtedit transfer BASE STYLE --style-neutral NEUTRAL``: the style learned from the neutral and the style."""
    out = pipeline.run([str(base_path), str(style_path), str(neutral_path)],
                       Settings(prepare=Preparation(loops=(LOOPS, 1, 1)), transfer=TransferSpec(neutral=True)))
    return out.result


def phase_offset(base, walk_style, walk_neutral, n_components=None):
    """The proposal: the walks' per-phase posture difference at the base's phase, post-processed."""
    offsets = st.phase_offsets(walk_style, walk_neutral, n_components=n_components)
    points = st.offset_positions(base, st.offsets_at(offsets, st.gait_phase(base)))
    return finish(points, base, PostOptions()).motion


def ground_root_baseline(base, truth, walk_style, walk_neutral) -> float:
    """The baseline's share with every joint counted, the static ground root too (see the note)."""
    every = np.arange(base.skeleton.n_joints)
    d = [st.descriptor(m, every) for m in (base, truth, walk_style, walk_neutral)]
    return st.share(st.baseline(d[0], d[2], d[3]), d[0], d[1])


def _f(v, width=6) -> str:
    return f"{'pending':>{width}s}" if v is None else f"{v:{width}.2f}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=Path(os.environ.get("RTEDIT_SHARED_DATA", "../shared/data")))
    ap.add_argument("--styles", default=",".join(STYLES))
    ap.add_argument("--no-bins", action="store_true", help="leave out the per-bin table")
    args = ap.parse_args()
    styles = [s for s in args.styles.split(",") if s]
    base_path = clip_path(args.data, "run", "normal")
    walk_neutral = load(clip_path(args.data, "walk", "normal"))
    base = tile(load(base_path), LOOPS)
    rows = {}
    t0 = time.perf_counter()
    for s in styles:
        style_path = clip_path(args.data, "walk", s)
        walk_style, truth = load(style_path), load(clip_path(args.data, "run", s))
        results = {"joined": joined(base_path, style_path),
                   "neutral": neutral(base_path, style_path, clip_path(args.data, "walk", "normal")),
                   "phase offset": phase_offset(base, walk_style, walk_neutral),
                   "phase ICA": phase_offset(base, walk_style, walk_neutral, n_components=5)}
        rows[s] = st.evaluate(base, truth, walk_style, walk_neutral, results)
        rows[s]["ground_root_baseline"] = ground_root_baseline(base, truth, walk_style, walk_neutral)
    elapsed = time.perf_counter() - t0

    print(f"base run_normal_001 x{LOOPS} ({base.n_frames} frames); share of the way from base to truth "
          f"(whole clip / per phase); lean and knee in degrees\n")
    head = (f"{'style':14s} {'baseline':>13s} " + " ".join(f"{w:>13s}" for w in WAYS)
            + f" {'lean base truth joined neutral':>31s} {'knee base truth joined neutral':>31s}")
    print(head)
    for s, e in rows.items():
        ways = e["ways"]
        cells = [f"{_f(e['baseline']['share'])} {_f(e['baseline']['phase_share'])}"]
        for w in WAYS:
            r = ways.get(w)
            cells.append(f"{_f(None if r is None else r['share'])} {_f(None if r is None else r['phase_share'])}")
        lk = []
        for key in ("lean", "knee"):
            vals = [e["base"][key], e["truth"][key]] + [None if ways[w] is None else ways[w][key]
                                                        for w in ("joined", "neutral")]
            lk.append(" ".join(_f(v, 7) for v in vals))
        print(f"{s:14s} " + " ".join(cells) + "   " + "   ".join(lk))
    named = [s for s in NAMED if s in rows]
    if named:
        def mean(way: str | None, key: str):
            vals = [rows[s]["baseline"] if way is None else rows[s]["ways"][way] for s in named]
            return None if any(v is None for v in vals) else float(np.mean([v[key] for v in vals]))
        cells = [f"{_f(mean(w, 'share'))} {_f(mean(w, 'phase_share'))}" for w in (None, *WAYS)]
        print(f"{'mean of ' + str(len(named)):14s} " + " ".join(cells))
        ready = [w for w in ("joined", "neutral") if all(rows[s]["ways"][w] is not None for s in named)]
        means = {w: float(np.mean([rows[s]["ways"][w]["share"] for s in named])) for w in ready}
        best = max(means, key=means.get)
        shares = [rows[s]["ways"][best]["share"] for s in named]
        base_mean = float(np.mean([rows[s]["baseline"]["share"] for s in named]))
        print(f"\nacceptance over {', '.join(named)}: the better of joined and neutral ({best}), mean "
              f"{means[best]:.3f} against 0.8 x baseline {0.8 * base_mean:.3f}; lowest {min(shares):.2f} "
              f"(at least 0.10)" + ("" if "neutral" in ready else "; neutral pending"))

    print("\nchange of lean and knee from the base, degrees: the truth's, the walks' (walk_S - walk_normal) and "
          "each way's; kept (frames, path, contacts) Y/n; contact lift and pelvis drop in % of body height")
    for s, e in rows.items():
        cells = []
        for w in WAYS:
            r = e["ways"][w]
            if r is None:
                cells.append(f"{w}: pending")
                continue
            k = r["kept"]
            flags = "".join("Y" if v else "n" for v in (k["frames"], k["path"], k["contacts"]))
            cells.append(f"{w}: {r['lean'] - e['base']['lean']:+5.1f} {r['knee'] - e['base']['knee']:+5.1f} "
                         f"{flags} lift {100 * k['contact_lift']:3.1f} drop {100 * k['pelvis_drop']:4.1f}")
        truth = {key: e["truth"][key] - e["base"][key] for key in ("lean", "knee")}
        walks = {key: e["walk_style"][key] - e["walk_neutral"][key] for key in ("lean", "knee")}
        print(f"{s:14s} truth {truth['lean']:+5.1f} {truth['knee']:+5.1f} walks {walks['lean']:+5.1f} "
              f"{walks['knee']:+5.1f} | " + " | ".join(cells))

    if not args.no_bins:
        print("\nshare per phase bin (phase 0 = left-foot contact start; bins of 0.1)")
        print(f"{'style':14s} {'way':13s} " + " ".join(f"{b / 10:5.1f}" for b in range(st.N_BINS)))
        for s, e in rows.items():
            for w, r in [("baseline", e["baseline"])] + [(w, e["ways"][w]) for w in WAYS]:
                if r is None:
                    print(f"{s:14s} {w:13s} pending")
                else:
                    print(f"{s:14s} {w:13s} " + " ".join(f"{v:5.2f}" for v in r["bin_shares"]))

    print("\nthe baseline with the static ground root joint_Root counted as a joint (run_normal_001 carries "
          "its path on joint_Root, the other clips on Hips, so its place relative to the pelvis is the "
          "clip's travel): " + ", ".join(f"{s} {rows[s]['ground_root_baseline']:.2f}" for s in rows))
    if True:  # the 15th style, normal: a check that no style gives no change
        walk_normal_path = clip_path(args.data, "walk", "normal")
        results = {"joined": joined(base_path, walk_normal_path),
                   "neutral": neutral(base_path, walk_normal_path, walk_normal_path),
                   "phase offset": phase_offset(base, walk_neutral, walk_neutral)}
        d_base = st.descriptor(base)
        gaps = [np.linalg.norm(d_base - st.descriptor(load(clip_path(args.data, "run", s)))) for s in rows]
        print("\nnormal (the normal walk's style onto the normal run; the truth is the base itself): "
              "|d(result) - d(base)| = " + ", ".join(
                  f"{w} {'pending' if m is None else format(np.linalg.norm(st.descriptor(m) - d_base), '.4f')}"
                  for w, m in results.items()) + f" body heights (|d(base) - d(truth)| of the styles: "
              f"{min(gaps):.3f} to {max(gaps):.3f})")
    print(f"\n{len(rows)} styles in {elapsed:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
