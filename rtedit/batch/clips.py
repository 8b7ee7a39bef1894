"""The clips of a library: found from files, folders and glob patterns, chosen by name, given outputs and seeds.

A clip is named by its path below the folder of the input it was found by
(``rel``): a folder, a file's own folder, a glob pattern's fixed folder. With
inputs in several folders, none inside another, the name starts with that
folder's own name (``lib/walk/walk_0001.bvh``, ``cmu/35_01.bvh``). That name
chooses it (``--include``/``--exclude``), seeds it and places its output, so
results do not depend on where the library lies, in which order its clips
run or on how many workers run them.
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
from rtedit.io.ply_files import first_of_each_sequence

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
        Its name: the path below its input's folder, with ``/`` separators (see the module).
    folder : str or None
        The outermost input folder it lies in (a folder or a glob pattern's fixed folder, absolute);
        ``None`` for a file named as itself and in no input folder.
    """

    path: str
    rel: str
    folder: str | None = None


def _motion_files(folder: Path) -> list[Path]:
    """Motion files under ``folder``, recursively (hidden files and folders left out)."""
    out = []
    for root, dirs, files in os.walk(folder):
        dirs[:] = sorted(d for d in dirs if not d.startswith("."))
        out.extend(Path(root) / f for f in sorted(files)
                   if not f.startswith(".") and Path(f).suffix.lower() in READERS)
    return first_of_each_sequence(out)


def _fixed_folder(pattern: str) -> Path:
    """The folder of a glob pattern before its first component with a wildcard."""
    parts = Path(pattern).parts
    fixed = next(i for i, part in enumerate(parts) if glob.has_magic(part))
    return Path(*parts[:fixed]) if fixed else Path(".")


def _expand(item: str) -> tuple[Path | None, list[Path]]:
    """(the input folder, or ``None`` for a file, and the motion files ``item`` names)."""
    path = Path(item)
    if path.is_dir():
        return path, _motion_files(path)
    if path.is_file():
        return None, [path]
    if glob.has_magic(item):
        hits = sorted(Path(p) for p in glob.glob(item, recursive=True))
        return _fixed_folder(item), [p for h in hits for p in (_motion_files(h) if h.is_dir() else [h])]
    raise RteditError(f"{item}: no such file or folder")


def _matches(rel: str, pattern: str) -> bool:
    """``pattern`` against the clip's name or its path inside the library."""
    return fnmatch.fnmatch(Path(rel).name, pattern) or fnmatch.fnmatch(rel, pattern)


def _absolute(path: Path) -> Path:
    """``path`` made absolute, ``..`` removed, symbolic links kept (a clip is named as the library lies)."""
    return Path(os.path.abspath(path))


def _inside(path: Path, folder: Path) -> bool:
    """Whether ``path`` is ``folder`` or below it (both absolute)."""
    return path == folder or folder in path.parents


def _outermost(folders: set) -> list[Path]:
    """The folders that lie in none of the others."""
    return sorted(f for f in folders if not any(o != f and _inside(f, o) for o in folders))


def find_clips(inputs, include=(), exclude=()) -> list[Clip]:
    """The clips named by ``inputs`` (files, folders searched recursively, glob patterns), each once,
    sorted by ``rel``; with ``include`` only those matching one of its patterns, less those matching
    one of ``exclude``.

    Raises
    ------
    RteditError
        For an input that names nothing, or when no clip is left.
    """
    found: dict[Path, Path] = {}  # resolved (each file once) -> as found
    folders, files = set(), set()  # input folders; files named as themselves (absolute, links not followed)
    for item in inputs:
        folder, paths = _expand(str(item))
        if folder is None:
            files.update(_absolute(p) for p in paths)
        else:
            folders.add(_absolute(folder))
        for p in paths:
            found.setdefault(p.resolve(), p)
    if not found:
        raise RteditError(f"no motion files in {', '.join(map(str, inputs))}")
    folders = _outermost(folders)
    bases = _outermost(set(folders) | {f.parent for f in files})
    clips = []
    for p in found.values():
        where = _absolute(p)
        base = next(b for b in bases if _inside(where.parent, b))
        rel = where.relative_to(base).as_posix()
        folder = next((str(f) for f in folders if _inside(where.parent, f)), None)
        clips.append(Clip(str(p), rel if len(bases) == 1 else f"{base.name}/{rel}", folder))
    clips.sort(key=lambda c: c.rel)
    clips = [c for c in clips if (not include or any(_matches(c.rel, pat) for pat in include))
             and not any(_matches(c.rel, pat) for pat in exclude)]
    if not clips:
        raise RteditError("--include/--exclude leave no clip")
    return clips


def check_apart(clips: list[Clip], outdir: Path) -> None:
    """Refuse an output folder that is, or lies in, an input folder, or that holds an input: its outputs,
    summary and manifest would join the library the next batch reads.

    Raises
    ------
    RteditError
    """
    out = Path(outdir).resolve()
    for folder in sorted({c.folder for c in clips if c.folder}):
        if _inside(out, Path(folder).resolve()):
            raise RteditError(f"{outdir}: the output folder is inside the input folder {folder}; its outputs "
                              "would join the library (choose a folder outside it)")
    for c in clips:
        if _inside(Path(c.path).resolve(), out):
            raise RteditError(f"{outdir}: the output folder holds the input {c.path}; its outputs would join "
                              "the library (choose a folder outside it)")


def output_paths(clips: list[Clip], outdir: Path, suffix: str | None = None) -> list[Path]:
    """``outdir/<rel>`` for each clip (with ``suffix`` instead of the clip's own when given).

    Raises
    ------
    RteditError
        Before any work, when the output folder is not apart from the inputs (:func:`check_apart`) or two
        clips would write the same output (``walk.bvh`` and ``walk.npz`` with one suffix, or names that
        differ only in case).
    """
    check_apart(clips, outdir)
    seen: dict[str, Clip] = {}
    outs = []
    for c in clips:
        rel = Path(c.rel) if suffix is None else Path(c.rel).with_suffix(suffix)
        out = (outdir / rel).resolve()
        key = str(out).lower()
        if key in seen:
            raise RteditError(f"{seen[key].path} and {c.path} would both write {out}: exclude one or rename it")
        seen[key] = c
        outs.append(out)
    return outs


def clip_seed(batch_seed: int, rel: str) -> int:
    """The clip's own seed: from the batch's seed and the clip's name in the library, never from its
    place in the run."""
    digest = hashlib.sha256(f"{batch_seed}\0{rel}".encode()).digest()
    return int.from_bytes(digest[:8], "little") % SEED_RANGE
