"""Writing outputs safely: never over an input, never over a file without ``force``,
and always through a temporary name renamed into place."""

from __future__ import annotations

import functools
import os
import tempfile
from pathlib import Path
from typing import Callable

from rtedit.errors import OutputPathError, RteditError
from rtedit.io.ply_files import frame_paths, is_sequence_path, sequence_key, sequence_files
from rtedit.io.usd_stage import SUFFIXES as USD_SUFFIXES
from rtedit.io.usd_stage import pxr


def check_output(path: str | os.PathLike, *, force: bool = False, inputs: tuple = ()) -> Path:
    """Resolve ``path`` and refuse it if it is an input or exists (without ``force``), or if it is a USD
    file and usd-core is not installed."""
    out = Path(path).expanduser().resolve()
    if out.suffix.lower() in USD_SUFFIXES:
        pxr(path)
    sequence = _sequence_written(path)
    for inp in inputs:
        read = _files_read(inp)
        if out in read or (sequence is not None and any(sequence_key(f) == sequence for f in read)):
            raise OutputPathError(f"{path}: output would replace the input file; choose another name")
    if out.is_dir():
        raise OutputPathError(f"{path}: is a folder, expected a file name")
    if out.exists() and not force:
        raise OutputPathError(f"{path}: file exists; use --force to overwrite it")
    if not out.parent.is_dir():
        raise OutputPathError(f"{path}: folder {out.parent} does not exist")
    if not _can_make_a_file_in(out.parent):
        raise OutputPathError(f"{path}: folder {out.parent} is not writable")
    return out


def _sequence_written(path):
    """The sequence a PLY output writes (:func:`~rtedit.io.ply_files.sequence_key` of its first file), or None."""
    return sequence_key(frame_paths(path, 1)[0]) if os.fspath(path).lower().endswith(".ply") else None


def _files_read(path) -> tuple:
    """The files an input path is read from, resolved: a PLY sequence's every frame (``smoke.####.ply``
    or one of its numbered files), else the path itself."""
    if is_sequence_path(path):
        folder = Path(path).expanduser().resolve().parent
        try:
            listed = folder.stat().st_mtime_ns  # a file added or removed changes it: the cache stays true
        except OSError:
            listed = None
        found = _sequence_members(os.fspath(path), listed)
        if found:
            return found
    return (Path(path).expanduser().resolve(),)


@functools.lru_cache(maxsize=64)
def _sequence_members(path: str, listed) -> tuple:
    try:
        return tuple(Path(f).expanduser().resolve() for _, f in sequence_files(path))
    except RteditError:
        return ()


def _can_make_a_file_in(folder: Path) -> bool:
    """Whether a file can be made in ``folder``, tried rather than asked: ``os.access`` says
    yes to root everywhere, also where nobody can make one (``/proc``, ``/sys``)."""
    try:
        with tempfile.TemporaryFile(dir=folder):
            return True
    except OSError:
        return False


class PendingFile:
    """A temporary file in an output's folder, renamed onto the output once complete.

    Parameters
    ----------
    path : str or os.PathLike
        The output, checked by :func:`check_output` first.
    force : bool
        Allow replacing an existing file.
    inputs : tuple of paths
        Files the output must not replace.
    suffix : str
        The temporary file's ending (default the output's), for writers that go by it.

    Attributes
    ----------
    path : Path
        The output, resolved.
    tmp : str
        The temporary file, private until :meth:`commit`.
    """

    def __init__(self, path: str | os.PathLike, *, force: bool = False, inputs: tuple = (), suffix: str = ""):
        self.path = check_output(path, force=force, inputs=inputs)
        fd, self.tmp = tempfile.mkstemp(prefix=f".{self.path.name}.", suffix=suffix or self.path.suffix,
                                        dir=self.path.parent)
        os.close(fd)

    def commit(self) -> Path:
        """Give the file the usual permissions of new files and rename it onto the output."""
        umask = os.umask(0)  # mkstemp makes the file private
        os.umask(umask)
        os.chmod(self.tmp, 0o666 & ~umask)
        os.replace(self.tmp, self.path)
        return self.path

    def discard(self) -> None:
        """Remove the temporary file; an existing output stays as it was."""
        if os.path.exists(self.tmp):
            os.unlink(self.tmp)


def write_atomic(path: str | os.PathLike, write: Callable[[str], None], *,
                 force: bool = False, inputs: tuple = (), suffix: str = "") -> Path:
    """Call ``write(tmp_path)``, then rename the temporary file onto ``path`` (see :class:`PendingFile`)."""
    pending = PendingFile(path, force=force, inputs=inputs, suffix=suffix)
    try:
        write(pending.tmp)
        return pending.commit()
    except BaseException:
        pending.discard()
        raise


def write_text(path: str | os.PathLike, text: str, *, force: bool = False, inputs: tuple = ()) -> Path:
    """Write text with LF line endings, atomically."""
    def write(tmp: str):
        with open(tmp, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
    return write_atomic(path, write, force=force, inputs=inputs)


def write_npz(path: str | os.PathLike, arrays: dict, *, force: bool = False, inputs: tuple = ()) -> Path:
    """Write named arrays as an (uncompressed) NPZ archive, atomically."""
    import numpy as np

    def write(tmp: str):
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)
    return write_atomic(path, write, force=force, inputs=inputs, suffix=".npz")
