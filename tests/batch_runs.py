"""Helpers of the batch tests: rtedit run as a user runs it, with the BLAS thread count the workers use,
and the comparison of two skeletal results."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
BLAS_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
"""What Dask's nanny gives every worker process (``distributed.nanny.pre-spawn-environ``): the one-process
reference runs start with the same."""


def rtedit(*args, timeout: float = 50, check: bool = True, **kwargs) -> subprocess.CompletedProcess:
    """``python -m rtedit ARGS`` in a fresh process with :data:`BLAS_ENV`."""
    proc = subprocess.run([sys.executable, "-m", "rtedit", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, env=os.environ | BLAS_ENV, cwd=kwargs.pop("cwd", None), **kwargs)
    if check:
        assert proc.returncode == 0, f"rtedit {' '.join(map(str, args))} exited {proc.returncode}: {proc.stderr}"
    return proc


def single_runs(argvs: list, folder: Path) -> None:
    """Each argument list through the command line's ``main`` in one fresh process with :data:`BLAS_ENV`
    (one interpreter start for all, so twenty single-clip commands stay fast)."""
    listing = folder / "single_runs.json"
    listing.write_text(json.dumps([list(map(str, a)) for a in argvs]))
    proc = subprocess.run([sys.executable, str(Path(__file__).with_name("batch_single_runs.py")), str(listing)],
                          capture_output=True, text=True, timeout=55, env=os.environ | BLAS_ENV)
    assert proc.returncode == 0, proc.stderr


def difference_in_heights(a_path, b_path) -> float:
    """Largest joint-position difference of two skeletal files over every frame, in body heights of the
    first."""
    from rtedit.io import load
    from rtedit.motion.kinematics import height, positions
    a, b = load(a_path), load(b_path)
    assert a.n_frames == b.n_frames and a.skeleton.names == b.skeleton.names
    return float(np.abs(positions(a) - positions(b)).max() / height(a))


def manifest_entries(outdir: Path) -> dict:
    """The last manifest line of each clip."""
    out = {}
    for line in (Path(outdir) / "manifest.jsonl").read_text().splitlines():
        e = json.loads(line)
        if "clip" in e:
            out[e["clip"]] = e
    return out
