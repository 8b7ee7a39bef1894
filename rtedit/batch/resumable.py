"""A batch into an output folder: plan what is left to do, run it on Dask, record each clip as it finishes.

Shared by ``batch transfer`` and ``batch render``. Outputs are written by
the workers through a temporary name renamed into place; the manifest
(:mod:`rtedit.batch.manifest`) says which are done, so a rerun skips them, a
changed input or changed settings redo them, and Ctrl+C leaves a folder the
next run resumes. A worker killed mid-task has its task rerun by Dask; the
temporary file it leaves is removed when the run ends.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from rtedit.batch import engine
from rtedit.batch.clips import Clip
from rtedit.io.input_hash import input_sha256
from rtedit.batch.manifest import FILE, Manifest
from rtedit.batch.progress import ProgressBar
from rtedit.errors import OutputPathError, RteditError


@dataclass(frozen=True)
class Job:
    """A clip to do: its input's hash and its output."""

    clip: Clip
    sha256: str
    output: Path


@dataclass(frozen=True)
class Counts:
    done: int
    failed: int
    skipped: int


def check_outdir(outdir: Path, outputs: list, force: bool) -> None:
    """Refuse, before any work, to write into a folder no batch wrote that already holds an output."""
    if force or (outdir / FILE).is_file():
        return
    for out in outputs:
        if out.exists():
            raise OutputPathError(f"{out}: file exists and {outdir} is no batch's output folder (it has no "
                                  f"{FILE}); use --force to overwrite it")


def plan(clips: list, outputs: list, manifest: Manifest, force: bool) -> tuple:
    """(jobs to run, how many clips are done and unchanged)."""
    jobs, skipped = [], 0
    for clip, out in zip(clips, outputs):
        try:
            sha = input_sha256(clip.path)
        except (OSError, RteditError):
            sha = ""  # the worker's load says what is wrong, as the clip's error

        if not force and manifest.is_done(clip.rel, sha, out):
            skipped += 1
        else:
            jobs.append(Job(clip, sha, out))
    return jobs, skipped


def remove_leftovers(outputs: list) -> None:
    """Temporary files of these outputs left by workers that were killed while writing."""
    for out in outputs:
        for tmp in out.parent.glob(f".{out.name}.*"):
            tmp.unlink(missing_ok=True)


def run(client, task: Callable, args: Callable, clips: list, outputs: list, outdir: Path, settings: dict, *,
        force: bool = False) -> tuple:
    """Run ``task(*args(job))`` for every clip not done yet; returns (manifest, :class:`Counts`).

    ``outputs`` have passed :func:`check_outdir`.

    ``task`` returns a dict: its ``output_sha256`` when it wrote the output, or ``error``.

    Raises
    ------
    RteditError
        On Ctrl+C, after recording every finished clip (the next run resumes).
    """
    for out in outputs:
        out.parent.mkdir(parents=True, exist_ok=True)
    manifest = Manifest(outdir, settings)
    jobs, skipped = plan(clips, outputs, manifest, force)
    bar = ProgressBar(len(jobs), skipped)
    try:
        for job, result in engine.stream(client, task, jobs, args):
            if isinstance(result, engine.Failure):
                result = {"error": f"{job.clip.path}: {result.error}"}
            manifest.record(job.clip.rel, job.sha256, result)
            bar.step(bool(result.get("error")))
    except KeyboardInterrupt:
        raise RteditError(f"interrupted: {bar.done + skipped} of {len(clips)} clips done, {bar.failed} failed; "
                          "run the same command again to resume") from None
    finally:
        bar.close()
        manifest.close()
        remove_leftovers([j.output for j in jobs])
    return manifest, Counts(bar.done, bar.failed, skipped)
