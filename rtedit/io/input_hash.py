"""The SHA-256 of an input as rtedit reads it: a file, or every file of a PLY sequence."""

from __future__ import annotations

import hashlib
import os

from rtedit.io.ply_files import is_sequence_path, sequence_files


def input_sha256(path: str | os.PathLike) -> str:
    """Hex SHA-256 of what ``path`` reads.

    A single file's is its bytes' hash. A PLY sequence (``smoke.####.ply``,
    or one of its numbered files) hashes every frame's file in order, each
    behind its frame number and size, so a frame added, removed, renumbered
    or changed changes the hash.
    """
    if is_sequence_path(path):
        files = sequence_files(path)
        if len(files) > 1 or os.fspath(files[0][1]) != os.fspath(path):
            h = hashlib.sha256()
            for frame, name in files:
                h.update(f"{frame}:{os.path.getsize(name)}\0".encode())
                _update(h, name)
            return h.hexdigest()
    h = hashlib.sha256()
    _update(h, path)
    return h.hexdigest()


def _update(h, path) -> None:
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
