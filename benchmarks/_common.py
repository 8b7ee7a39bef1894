"""Helpers shared by the benchmark scripts: locating the shared clips and timing."""

from __future__ import annotations

import os
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
MOCAP = Path(os.environ.get("RTEDIT_SHARED_DATA", REPO.parent / "shared" / "data")) / "mocap"


def clip(name: str) -> Path:
    path = MOCAP / name
    if not path.is_file():
        sys.exit(f"benchmark needs {path} (set RTEDIT_SHARED_DATA to the shared data folder)")
    return path


def best_and_median(fn, repeat: int = 15, warmup: int = 2) -> tuple[float, float]:
    """Best and median wall time of ``fn()`` in seconds."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times), statistics.median(times)
