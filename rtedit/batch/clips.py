"""The clips of a library: found from files, folders and glob patterns, chosen by name, given outputs and seeds.

A clip is named by its path relative to the inputs' common folder (``rel``):
that name chooses it (``--include``/``--exclude``), seeds it and places its
output, so results do not depend on where the library lies, in which order
its clips run or on how many workers run them.
"""

from __future__ import annotations

import fnmatch
import glob
import hashlib
import os
from dataclasses import dataclass
from pathlib import Path

from rtedit.errors import RteditError
from rtedit.io import READERS

SEED_RANGE = 2 ** 32
"""Per-clip seeds are below this, as ``--seed`` is."""


@dataclass(frozen=True)
class Clip:
    """One input file of a batch.

    Attributes
    ----------
    path : str
        As found (what messages show).
    rel : str
        Relative to the inputs' common folder, with ``/`` separators.
    """

    path: str
    rel: str


def _motion_files(folder: Path) -> list[Path]:
    """Motion files under ``folder``, recursively (hidden files and folders left out)."""
    out = []
    for root, dirs, files in os.walk(folder):
        dirs[:] = sorted(d for d in dirs if not d.startswith("."))
        out.extend(Path(root) / f for f in sorted(files)
                   if not f.startswith(".") and Path(f).suffix.lower() in READERS)
    return out


def _expand(item: str) -> list[Path]:
    path = Path(item)
    if path.is_dir():
        return _motion_files(path)
    if path.is_file():
        return [path]
    if glob.has_magic(item):
        hits = sorted(Path(p) for p in glob.glob(item, recursive=True))
        return [p for h in hits for p in (_motion_files(h) if h.is_dir() else [h])]
    raise RteditError(f"{item}: no such file or folder")


def _matches(rel: str, pattern: str) -> bool:
    """``pattern`` against the clip's name or its path inside the library."""
    return fnmatch.fnmatch(Path(rel).name, pattern) or fnmatch.fnmatch(rel, pattern)


def find_clips(inputs, include=(), exclude=()) -> list[Clip]:
    """The clips named by ``inputs`` (files, folders searched recursively, glob patterns), each once,
    sorted by ``rel``; with ``include`` only those matching one of its patterns, less those matching
    one of ``exclude``.

    Raises
    ------
    RteditError
        For an input that names nothing, or when no clip is left.
    """
    found: dict[Path, Path] = {}
    for item in inputs:
        for p in _expand(str(item)):
            found.setdefault(p.resolve(), p)
    if not found:
        raise RteditError(f"no motion files in {', '.join(map(str, inputs))}")
    root = common_folder(list(found))
    clips = sorted((Clip(str(p), real.relative_to(root).as_posix()) for real, p in found.items()),
                   key=lambda c: c.rel)
    clips = [c for c in clips if (not include or any(_matches(c.rel, pat) for pat in include))
             and not any(_matches(c.rel, pat) for pat in exclude)]
    if not clips:
        raise RteditError("--include/--exclude leave no clip")
    return clips


def common_folder(paths: list[Path]) -> Path:
    """The deepest folder holding every one of ``paths`` (resolved)."""
    return Path(os.path.commonpath([p.parent for p in paths]))


def output_paths(clips: list[Clip], outdir: Path, suffix: str | None = None) -> list[Path]:
    """``outdir/<rel>`` for each clip (with ``suffix`` instead of the clip's own when given).

    Raises
    ------
    RteditError
        Before any work, when two clips would write the same output (``walk.bvh`` and
        ``walk.npz`` with one suffix, or names that differ only in case) or an output
        would replace an input.
    """
    seen: dict[str, Clip] = {}
    outs = []
    inputs = {Path(c.path).resolve() for c in clips}
    for c in clips:
        rel = Path(c.rel) if suffix is None else Path(c.rel).with_suffix(suffix)
        out = (outdir / rel).resolve()
        key = str(out).lower()
        if key in seen:
            raise RteditError(f"{seen[key].path} and {c.path} would both write {out}: exclude one or rename it")
        if out in inputs:
            raise RteditError(f"{c.path}: its output {out} would replace an input; choose another output folder")
        seen[key] = c
        outs.append(out)
    return outs


def clip_seed(batch_seed: int, rel: str) -> int:
    """The clip's own seed: from the batch's seed and the clip's name in the library, never from its
    place in the run."""
    digest = hashlib.sha256(f"{batch_seed}\0{rel}".encode()).digest()
    return int.from_bytes(digest[:8], "little") % SEED_RANGE


def file_sha256(path: str | os.PathLike) -> str:
    """SHA-256 of a file's bytes, read in blocks."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()
