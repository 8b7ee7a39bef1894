"""Stress every reader with seeded mutations (issue 10): 10,000 cases per format by default.

The mutations and rules are tests/fuzz_mutations.py's (the suite runs a few
hundred of the same cases). Each format runs in its own worker process, so
that a native crash costs one case and the peak memory is that format's;
after a crash or a hang a new worker goes on from the next case.

Printed per format: cases; accepted; typed errors with their distinct
messages (paths and numbers replaced) and counts, top 15; other exceptions
with the last lines of their tracebacks; typed errors in the wrong place and
accepted files that break the rules; slow cases (reading over 2 s); crashes
and hangs; read times; peak resident memory; and, measured in the same run as
the baseline, the time to read the unmutated file.

Run: python benchmarks/stress_readers.py [--cases 10000] [--format bvh|trc|c3d|npz_points|npz_motion|model|project]
     [--seed 0]
"""

from __future__ import annotations

import argparse
import collections
import statistics
import sys
import tempfile
import time
from pathlib import Path

from _common import MOCAP, REPO

sys.path.insert(0, str(REPO / "tests"))
import fuzz_mutations as fm  # noqa: E402

TOP = 15


def stress(fmt: str, cases: int, seed: int) -> dict:
    mocap = MOCAP if fmt == "bvh" else None
    if fmt == "bvh":
        missing = [c for c in fm.BVH_CLIPS if not (MOCAP / c).is_file()]
        if missing:
            print(f"== {fmt}: skipped, real clips {missing} not found in {MOCAP} (set RTEDIT_SHARED_DATA)")
            return {}
    with tempfile.TemporaryDirectory(prefix=f"stress-{fmt}-") as tmp:
        t = time.perf_counter()
        results, setup, peak = fm.run_worker(fmt, seed, 0, cases, Path(tmp), mocap, timeout=max(600.0, cases * 0.5))
        wall = time.perf_counter() - t
    report(fmt, seed, results, setup, peak, wall)
    return {"fmt": fmt, "results": results, "setup": setup, "peak": peak, "wall": wall}


def report(fmt: str, seed: int, results: list, setup: dict, peak: float, wall: float) -> None:
    by = collections.Counter(r.status for r in results)
    baseline = setup.get("baseline_s", float("nan"))
    print(f"\n== {fmt}: {len(results)} cases (seed {seed}) in {wall:.0f} s; reading the unmutated file takes "
          f"{baseline * 1e3:.2f} ms (best of 5, same run)")
    print(f"accepted {by['accepted']}   typed {by['typed']}   other {by['other']}   wrong place {by['place']}   "
          f"bad accept {by['accept']}   slow (>{fm.SLOW_SECONDS:g} s) {by['slow']}   memory {by['memory']}   "
          f"hang {by['hang']}   crash {by['crash']}")
    times = sorted(r.seconds for r in results if r.status not in ("crash", "hang"))
    if times:
        slowest = max((r for r in results if r.status not in ("crash", "hang")), key=lambda r: r.seconds)
        p99 = times[min(len(times) - 1, int(0.99 * len(times)))]
        print(f"read time: median {statistics.median(times) * 1e3:.2f} ms ({statistics.median(times) / baseline:.1f}x "
              f"the unmutated file), 99th percentile {p99 * 1e3:.1f} ms, max {slowest.seconds * 1e3:.0f} ms "
              f"(case {slowest.index}: {slowest.description[:90]})")
    print(f"peak resident memory {peak:.0f} MB (after setup {setup.get('rss_mb', float('nan')):.0f} MB); "
          f"largest rise in one case {max((r.rss_mb for r in results), default=0):.0f} MB")
    typed = collections.Counter(fm.normalise(r.message) for r in results if r.status == "typed")
    print(f"typed errors: {sum(typed.values())} in {len(typed)} distinct messages; top {TOP}:")
    for message, n in typed.most_common(TOP):
        print(f"  {n:6d}  {message}")
    other = collections.Counter(f"{fm.normalise(r.message)}  [{r.where}]" for r in results if r.status == "other")
    print(f"other exceptions: {sum(other.values())}" + (":" if other else ""))
    for message, n in other.most_common(TOP):
        print(f"  {n:6d}  {message}")
    failures = [r for r in results if r.status in ("place", "accept", "slow", "memory", "hang", "crash")]
    if failures:
        print(f"rule breaks other than exceptions: {len(failures)}; first {TOP}:")
        for r in failures[:TOP]:
            print("   ", r.line()[:400])
        print(f"  replay one: python tests/fuzz_mutations.py show {fmt} --seed {seed} --index {failures[0].index}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases", type=int, default=10_000)
    ap.add_argument("--format", choices=fm.FORMATS, action="append",
                    help="a format to stress (repeat for several; default all)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    runs = [stress(fmt, args.cases, args.seed) for fmt in (args.format or fm.FORMATS)]
    runs = [r for r in runs if r]
    print(f"\n{'format':11} {'cases':>6} {'accepted':>8} {'typed':>6} {'other':>5} {'place':>5} {'accept':>6} "
          f"{'slow':>4} {'crash':>5} {'base ms':>8} {'median ms':>9} {'max s':>6} {'peak MB':>7}")
    bad = 0
    for r in runs:
        by = collections.Counter(x.status for x in r["results"])
        times = [x.seconds for x in r["results"] if x.status not in ("crash", "hang")]
        bad += sum(n for s, n in by.items() if s not in ("accepted", "typed"))
        print(f"{r['fmt']:11} {len(r['results']):6d} {by['accepted']:8d} {by['typed']:6d} {by['other']:5d} "
              f"{by['place']:5d} {by['accept']:6d} {by['slow']:4d} {by['crash'] + by['hang']:5d} "
              f"{r['setup'].get('baseline_s', 0) * 1e3:8.2f} {statistics.median(times) * 1e3:9.2f} "
              f"{max(times):6.2f} {r['peak']:7.0f}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
