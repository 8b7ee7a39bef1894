"""--scheduler: a batch run through a cluster started as a user starts one, ``dask scheduler`` and two
``dask worker`` processes on 127.0.0.1."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from batch_runs import BLAS_ENV, difference_in_heights, manifest_entries, rtedit, single_runs


def _dask(*args, log: Path) -> subprocess.Popen:
    """``dask ARGS`` (the ``dask`` command, through this interpreter)."""
    return subprocess.Popen([sys.executable, "-m", "dask", *args],
                            stdout=subprocess.DEVNULL, stderr=open(log, "w"), env=os.environ | BLAS_ENV,
                            start_new_session=True)


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory):
    """``dask scheduler`` and two ``dask worker`` processes, connected through a scheduler file."""
    from dask.distributed import Client
    root = tmp_path_factory.mktemp("scheduler")
    file = root / "scheduler.json"
    procs = [_dask("scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file",
                   str(file), log=root / "scheduler.log")]
    try:
        for i in range(2):
            procs.append(_dask("worker", "--scheduler-file", str(file), "--nthreads", "1", "--no-dashboard",
                               "--host", "127.0.0.1", log=root / f"worker{i}.log"))
        deadline = time.monotonic() + 20
        while not file.is_file() and time.monotonic() < deadline:
            time.sleep(0.05)
        address = json.loads(file.read_text())["address"]
        with Client(address, timeout="10s") as client:
            client.wait_for_workers(2, timeout=20)
            hosts = {w["host"] for w in client.scheduler_info(n_workers=-1)["workers"].values()}
        assert address.startswith("tcp://127.0.0.1:") and hosts == {"127.0.0.1"}
        yield address, root
    finally:
        for p in reversed(procs):
            os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()


def test_a_batch_runs_through_dask_scheduler_and_dask_workers(scheduler):
    from rtedit.batch.clips import clip_seed
    from rtedit.io.bvh_writer import write_bvh
    from rtedit.synth import generate
    from rtedit.synth.library import write_library
    address, root = scheduler
    write_library(root / "lib", 6, seed=4, cycles=1)
    write_bvh(generate("sneak", cycles=1), root / "sneak.bvh")
    proc = rtedit("batch", "info", root / "lib", "-o", root / "t.jsonl", "--scheduler", address)
    assert "6 clips" in proc.stdout and len((root / "t.jsonl").read_text().splitlines()) == 6
    proc = rtedit("batch", "transfer", root / "lib", "--style", root / "sneak.bvh", "-k", "4", "-o", root / "out",
                  "--scheduler", address, "--json")
    figures = json.loads(proc.stdout)
    assert (figures["done"], figures["failed"], figures["skipped"]) == (6, 0, 0)
    entries = manifest_entries(root / "out")
    argvs = [["transfer", root / "lib" / rel, root / "sneak.bvh", "-k", "4", "--seed", clip_seed(0, rel),
              "-o", root / "ref" / Path(rel).name] for rel in entries]
    (root / "ref").mkdir()
    single_runs(argvs, root)
    assert max(difference_in_heights(root / "ref" / Path(rel).name, root / "out" / rel) for rel in entries) < 1e-9


def test_an_unreachable_scheduler_is_one_line(tmp_path):
    from rtedit.synth.library import write_library
    write_library(tmp_path / "lib", 1, cycles=1)
    proc = rtedit("batch", "info", tmp_path / "lib", "-o", tmp_path / "t.csv", "--scheduler", "tcp://127.0.0.1:9",
                  check=False)
    assert proc.returncode == 1 and proc.stderr.startswith("rtedit: error: --scheduler tcp://127.0.0.1:9: cannot "
                                                           "connect") and proc.stderr.count("\n") == 1, proc.stderr
    proc = rtedit("batch", "info", tmp_path / "lib", "-o", tmp_path / "t.csv", "--scheduler", "tcp://127.0.0.1:9",
                  "--workers", "2", check=False)
    assert proc.returncode == 2 and "--workers is for a local cluster" in proc.stderr
