"""The paper's example set (7.2) end to end, with its figures: a quality report, not a speed test.

walk + sneak both ways (sneaky walk; walk-like sneak) on CMU 35_01 with
the CMU sneak 139_33 (frames 120:330 as style; as base it turns round, so
it is faced frame by frame) and on the built-in gaits; run + sneak; run +
walk both ways (jogging; power walk); the interpolation continuum; and the
issue's seeds 0-4 on CMU 35_01/35_17 and Xia neutral/depressed.

Run: python benchmarks/paper_examples.py
"""

from __future__ import annotations

import time
import warnings


from _common import clip


def row(name, base, style, **kw):
    from rtedit.edit.transfer import transfer
    t = time.perf_counter()
    r = transfer(base, style, k=5, **kw)
    dt = time.perf_counter() - t
    f, rep = r.figures, r.finished.report
    print(f"{name:34} {','.join(str(c + 1) for c in r.components):>7} "
          f"{f['base']['trunk_lean']:5.1f} {f['style']['trunk_lean']:5.1f} {f['result']['trunk_lean']:5.1f} "
          f"{100 * f['moved_share']['trunk_lean']:5.0f}% | "
          f"{f['base']['knee_flexion']:5.1f} {f['style']['knee_flexion']:5.1f} {f['result']['knee_flexion']:5.1f} "
          f"{100 * f['moved_share']['knee_flexion']:5.0f}% | {rep['foot_slide_before']['cm_per_s']:5.1f} "
          f"{rep['foot_slide_after']['cm_per_s']:5.1f} | {dt:5.2f}s")
    return r


def main() -> None:
    from rtedit.edit.postprocess import PostOptions
    from rtedit.edit.transfer import TransferSpec
    from rtedit.io import load
    from rtedit.synth import generate
    warnings.simplefilter("ignore")
    walk, run, sneak = (load(clip(n)) for n in ("cmu/35_01.bvh", "cmu/35_17.bvh", "cmu/139_33_first600.bvh"))
    run9 = load(clip("cmu/09_01.bvh"))
    ik = PostOptions(foot_ik=True)
    print(f"{'example (k=5, seed 0, foot IK)':34} {'comps':>7} {'lean: base style result moved':>30} | "
          f"{'knee: base style result moved':>30} | slide cm/s before after | time")
    row("sneaky walk (35_01 + 139_33)", walk, sneak, style_frames=(120, 330), spec=ik)
    row("walk-like sneak (139_33 + 35_01)", sneak, walk, spec=ik)
    row("synthetic sneaky walk", generate("walk"), generate("sneak"), spec=ik)
    row("synthetic walk-like sneak", generate("sneak"), generate("walk"), spec=ik)
    row("sneaky run (35_17 + 139_33)", run, sneak, style_frames=(120, 330), spec=ik)
    row("jogging (35_17 + 35_01)", run, walk, spec=ik)
    row("jogging (09_01 + 35_01)", run9, walk, spec=ik)
    row("power walk (35_01 + 35_17)", walk, run, spec=ik)
    row("power walk (35_01 + 09_01)", walk, run9, spec=ik)
    print("\ninterpolation continuum, sneak -> walk-like sneak (lambda: trunk lean, knee flexion)")
    for lam in (0.0, 0.25, 0.5, 0.75, 1.0):
        row(f"  lambda {lam:.2f}", sneak, walk, spec=TransferSpec(amount=lam))
    print("\nissue 3 seeds 0-4 (default settings, no foot IK)")
    xn, xd = load(clip("xia/neutral_01_000.bvh")), load(clip("xia/depressed_13_000.bvh"))
    for seed in range(5):
        row(f"CMU walk + run, seed {seed}", walk, run, seed=seed)
    for seed in range(5):
        row(f"Xia neutral + depressed, seed {seed}", xn, xd, seed=seed)


if __name__ == "__main__":
    main()
