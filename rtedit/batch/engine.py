"""The Dask side of a batch: a cluster to run on, and clip-by-clip submission with results streamed back.

Workers compute with one BLAS thread (:data:`BLAS_THREADS`): Dask's nanny
starts every worker process with ``OMP_NUM_THREADS``, ``OPENBLAS_NUM_THREADS``
and ``MKL_NUM_THREADS`` at 1 (its ``distributed.nanny.pre-spawn-environ``), and
each task also limits the BLAS pools with threadpoolctl, so a clip's result is
the same on one worker or many and equals a one-process run started with
those variables at 1.

The local cluster's workers start without the nanny's other variable,
``MALLOC_TRIM_THRESHOLD_``: setting it fixes glibc's mmap threshold at
128 kB, so every array of a clip is mapped and unmapped afresh, and a
clip's work took 1.9 times as long as in a plain process.
"""

from __future__ import annotations

import logging
import os
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Callable, Iterable, Iterator

from distributed import WorkerPlugin

from rtedit.errors import RteditError

BLAS_THREADS = 1
CONNECT_TIMEOUT = "5s"
"""How long ``--scheduler`` tries to reach a scheduler that is already up."""
WORKER_ENVIRON = {f"{name}_NUM_THREADS": BLAS_THREADS for name in ("OMP", "OPENBLAS", "MKL")}
"""The environment the local cluster's worker processes start with."""
CLIENT_CONFIG = {"distributed.admin.low-level-log-length": 100}
"""Dask keeps its last messages for debugging (1000 by default, each a task's whole message in the client):
fewer, so that the client's memory stops growing after a hundred clips rather than a thousand."""
WINDOW_PER_WORKER = 4
"""Tasks in flight per worker: enough to keep each busy, few enough that the client holds little."""


@contextmanager
def one_blas_thread():
    """Limit the BLAS and OpenMP pools of this process to :data:`BLAS_THREADS` while inside."""
    from threadpoolctl import threadpool_limits
    with threadpool_limits(BLAS_THREADS):
        yield


def limited(fn: Callable, *args, **kwargs):
    """``fn(*args, **kwargs)`` with :func:`one_blas_thread`: how every batch task runs on a worker."""
    with one_blas_thread():
        return fn(*args, **kwargs)


@contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None):
    """A ``dask.distributed.Client``: on the cluster at ``scheduler`` (``tcp://HOST:PORT``), else on a
    local cluster of ``workers`` worker processes (default one per core), one thread each, closed after.

    Raises
    ------
    RteditError
        When the scheduler cannot be reached.
    """
    import dask
    import dask.distributed  # noqa: F401  (its config's defaults, before they are changed)
    with dask.config.set(CLIENT_CONFIG):
        if scheduler is not None:
            with _connected(scheduler) as client:
                yield client
            return
        with dask.config.set({"distributed.nanny.pre-spawn-environ": WORKER_ENVIRON}):
            cluster = _local_cluster(workers or os.cpu_count() or 1)
        try:
            with _connected(cluster) as client:
                client.register_plugin(IgnoreInterrupt())
                yield client
        finally:
            cluster.close()


class IgnoreInterrupt(WorkerPlugin):
    """Local workers ignore SIGINT: Ctrl+C on a terminal reaches every process of the command, and the
    client alone stops the run (each worker would print its own traceback); the cluster's close ends them."""

    name = "rtedit-ignore-interrupt"

    def setup(self, worker) -> None:
        import signal
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def _local_cluster(workers: int):
    """The scheduler's HTTP server (health and metrics, no dashboard) takes another port when 8787 is taken,
    and says so; nobody asked for it here."""
    import warnings

    from dask.distributed import LocalCluster
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Port .* is already in use")
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                            silence_logs=logging.CRITICAL)


@contextmanager
def _connected(address):
    from dask.distributed import Client
    try:
        client = Client(address, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError) as e:
        raise RteditError(f"--scheduler {address}: cannot connect ({e})") from None
    try:
        yield client
    finally:
        client.close()


def n_workers(client) -> int:
    """Workers the client's scheduler has now (at least 1)."""
    return max(len(client.scheduler_info(n_workers=-1).get("workers", {})), 1)


@dataclass(frozen=True)
class Failure:
    """A task that did not return: the error that stopped it (a worker killed too often, say)."""

    error: str


def stream(client, fn: Callable, jobs: Iterable, args: Callable, *, window: int | None = None) -> Iterator:
    """Submit ``fn(*args(job))`` for each job, at most ``window`` in flight, and yield ``(job, result)``
    as each finishes (a :class:`Failure` as its result when the task raised); results are released as
    soon as they are yielded, so the client holds only the tasks in flight. Leaving early (Ctrl+C)
    cancels what is still in flight.
    """
    from dask.distributed import as_completed
    window = window or WINDOW_PER_WORKER * n_workers(client)
    todo = iter(jobs)
    pending: dict = {}
    finished = as_completed()

    def top_up() -> None:
        for job in todo:
            future = client.submit(limited, fn, *args(job), pure=False)
            pending[future] = job
            finished.add(future)
            if len(pending) >= window:
                return

    top_up()
    try:
        for future in finished:
            job = pending.pop(future)
            try:
                result = future.result()
            except Exception as e:  # the task's own errors are rows; this is Dask giving up on it
                result = Failure(f"{type(e).__name__}: {e}")
            future.release()
            yield job, result
            top_up()
    finally:
        if pending:
            client.cancel(list(pending))
