"""The whole ``rtedit transfer`` command on the Xia neutral and strutting walks,
Python start-up included: median of 5 cold runs (new processes).

Baseline in the same run: a bare ``python -c pass`` start-up, and a process
that only imports numpy and scipy. Target: under 2 s (the paper: about 7 s).

Run: python benchmarks/bench_transfer_cli.py
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _common import clip

RUNS = 5


def timed(cmd: list[str]) -> float:
    t = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    return time.perf_counter() - t


def main() -> None:
    base, style = clip("xia/neutral_01_000.bvh"), clip("xia/strutting_01_000.bvh")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out.bvh"
        rows = [("python -c pass", [sys.executable, "-c", "pass"]),
                ("python: import numpy, scipy.signal", [sys.executable, "-c", "import numpy, scipy.signal"]),
                ("rtedit transfer (whole command)",
                 [sys.executable, "-m", "rtedit", "transfer", str(base), str(style), "-o", str(out), "--force"])]
        print(f"{'command':40} {'median s':>9} {'min s':>7}   ({RUNS} cold runs each)")
        for name, cmd in rows:
            times = [timed(cmd) for _ in range(RUNS)]
            print(f"{name:40} {statistics.median(times):9.3f} {min(times):7.3f}")


if __name__ == "__main__":
    main()
