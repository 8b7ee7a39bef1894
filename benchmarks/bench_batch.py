"""``batch info`` and ``batch transfer`` on a 200-clip synthetic library (``rtedit demo library``), with 1 and 2
Dask worker processes, beside the same work in a plain loop in this one process, in the same run.

Figures: clips/s and frames/s of each; the speed-up of 2 workers over the loop (target >= 1.7 on 2 cores);
the overhead per clip of going through Dask, (1 worker - loop) / clips (target < 20 ms); the client's
peak resident memory (the ``rtedit batch info`` command, sampled) on a library of 200 and of 2,000 clips
(target: no growth with the library's size); and, as this machine is shared, how many times one process's
speed two plain NumPy processes reach, at the start and at the end (the ceiling of any 2-worker figure).
The local cluster's start is timed apart and not counted in the rates; the workers and the loop run each
task's code once before they are timed. Every task and the loop compute with one BLAS thread (as the
batch's workers do).

Run: python benchmarks/bench_batch.py [--clips 200] [--memory-clips 2000]
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from rtedit.batch.clip_info import clip_info  # noqa: E402
from rtedit.batch.clip_transfer import StyleSource, clip_settings, transfer_clip  # noqa: E402
from rtedit.batch.clips import clip_seed, find_clips, output_paths  # noqa: E402
from rtedit.batch.engine import dask_client, one_blas_thread  # noqa: E402
from rtedit.batch.library_info import index_library  # noqa: E402
from rtedit.batch.library_transfer import style_library  # noqa: E402
from rtedit.edit.settings import Decomposition, Settings  # noqa: E402
from rtedit.edit.transfer import TransferSpec  # noqa: E402
from rtedit.io.bvh_writer import write_bvh  # noqa: E402
from rtedit.synth import generate  # noqa: E402
from rtedit.synth.library import write_library  # noqa: E402

SETTINGS = Settings(decomposition=Decomposition(5), transfer=TransferSpec())


def warm_up(paths: tuple, source: StyleSource) -> None:
    """Import and run the tasks' code once (on a worker, or here before the loop), so no rate counts imports."""
    with one_blas_thread():
        clip_info(paths[0])
        transfer_clip(paths[0], paths[1], source, SETTINGS)


def loop_info(clips) -> float:
    t = time.perf_counter()
    with one_blas_thread():
        for c in clips:
            clip_info(c.path)
    return time.perf_counter() - t


def loop_transfer(clips, outdir: Path, source: StyleSource) -> float:
    t = time.perf_counter()
    with one_blas_thread():
        for c, out in zip(clips, output_paths(clips, outdir)):
            out.parent.mkdir(parents=True, exist_ok=True)
            row = transfer_clip(c.path, str(out), source, clip_settings(SETTINGS, clip_seed(0, c.rel)))
            assert not row.get("error"), row
    return time.perf_counter() - t


def timed(fn) -> float:
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


def row(name: str, seconds: float, clips: int, frames: int, loop: float | None = None) -> None:
    speedup = f"{loop / seconds:6.2f}x" if loop else "   1.00x"
    print(f"  {name:26} {seconds:8.2f} s {clips / seconds:8.1f} clips/s {frames / seconds:10.0f} frames/s {speedup}")


def client_peak_rss(scheduler: str, inputs: Path, table: Path) -> float:
    """Peak resident memory (MB) of the ``rtedit batch info`` process, the client, sampled every 20 ms while
    it runs through the cluster at ``scheduler``."""
    import psutil
    proc = subprocess.Popen([sys.executable, "-m", "rtedit", "batch", "info", str(inputs), "-o", str(table),
                             "--force", "--scheduler", scheduler], stdout=subprocess.DEVNULL)
    watched, peak = psutil.Process(proc.pid), 0
    while proc.poll() is None:
        try:
            peak = max(peak, watched.memory_info().rss)
        except psutil.NoSuchProcess:
            break
        time.sleep(0.02)
    assert proc.returncode == 0
    return peak / 1e6


def _numpy_work(n: int) -> None:
    import numpy as np
    with one_blas_thread():
        a = np.random.default_rng(0).normal(size=(200, 200))
        for _ in range(n):
            a = np.tanh(a @ a.T / 200)


def parallel_ceiling() -> float:
    """How many times one process's speed two processes reach right now on plain NumPy work (the machine is
    shared: the ceiling of any 2-worker speed-up in this run)."""
    from concurrent.futures import ProcessPoolExecutor
    n = 300
    one = timed(lambda: _numpy_work(2 * n))
    with ProcessPoolExecutor(2) as pool:
        list(pool.map(_numpy_work, [1, 1]))
        two = timed(lambda: list(pool.map(_numpy_work, [n, n])))
    return one / two


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--clips", type=int, default=200)
    ap.add_argument("--memory-clips", type=int, default=2000)
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="bench_batch_"))
    try:
        t = time.perf_counter()
        write_library(tmp / "lib", args.clips, cycles=2)
        print(f"library: {args.clips} clips written in {time.perf_counter() - t:.1f} s; load average "
              f"{os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
        write_bvh(generate("sneak", cycles=2, seed=1), tmp / "sneak.bvh")
        source = StyleSource(str(tmp / "sneak.bvh"))
        clips = find_clips([tmp / "lib"])
        frames = sum(clip_info(c.path)["frames"] for c in clips)
        print(f"{frames} frames in all; the machine's parallel ceiling now: 2 processes of plain NumPy work ran "
              f"{parallel_ceiling():.2f}x one\n")

        warm = (clips[0].path, str(tmp / "warm.bvh"))
        warm_up(warm, source)
        info_loop = loop_info(clips)
        print("batch info")
        row("plain loop, one process", info_loop, len(clips), frames)
        info_times, transfer_times = {}, {}
        tr_loop = loop_transfer(clips, tmp / "loop_out", source)
        for workers in (1, 2):
            start = time.perf_counter()
            with dask_client(workers) as client:
                started = time.perf_counter() - start
                client.run(warm_up, warm, source)
                info_times[workers] = timed(lambda: index_library(client, clips, tmp / f"info{workers}.csv"))
                transfer_times[workers] = timed(lambda: style_library(client, clips, output_paths(
                    clips, tmp / f"out{workers}"), tmp / f"out{workers}", source, SETTINGS))
            print(f"  (local cluster of {workers} worker(s) started in {started:.2f} s)")
        for workers in (1, 2):
            row(f"Dask, {workers} worker(s)", info_times[workers], len(clips), frames, info_loop)
        print(f"  overhead per clip (1 worker - loop): {1000 * (info_times[1] - info_loop) / len(clips):.1f} ms\n")
        print("batch transfer")
        row("plain loop, one process", tr_loop, len(clips), frames)
        for workers in (1, 2):
            row(f"Dask, {workers} worker(s)", transfer_times[workers], len(clips), frames, tr_loop)
        print(f"  overhead per clip (1 worker - loop): {1000 * (transfer_times[1] - tr_loop) / len(clips):.1f} ms\n")

        t = time.perf_counter()
        big = tmp / "big"
        for i in range(-(-args.memory_clips // args.clips)):
            shutil.copytree(tmp / "lib", big / f"copy{i:02d}")
        print(f"client memory during batch info ({args.memory_clips} clips: the library copied in "
              f"{time.perf_counter() - t:.1f} s), rtedit batch info run as a command on a 2-worker cluster")
        with dask_client(2) as client:
            for inputs, n in ((tmp / "lib", args.clips), (big, args.memory_clips)):
                peak = client_peak_rss(client.scheduler.address, inputs, tmp / "memory.csv")
                print(f"  {n:5d} clips: peak resident memory of the client {peak:6.1f} MB")
        print(f"\nthe machine's parallel ceiling at the end: 2 processes of plain NumPy work ran "
              f"{parallel_ceiling():.2f}x one; load average {os.getloadavg()[0]:.2f}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
