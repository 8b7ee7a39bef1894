"""Reading a whole input file, with the house's one-line error when the system refuses it."""

from __future__ import annotations

import os


def read_bytes(path: str | os.PathLike, error: type) -> bytes:
    """The bytes of ``path``; ``error("cannot read file: ...", path)`` (an :class:`~rtedit.errors.RteditError`
    subclass taking a message and a path) when it cannot be read."""
    try:
        with open(path, "rb") as f:
            return f.read()
    except OSError as e:
        raise error(f"cannot read file: {e.strerror or e}", os.fspath(path)) from None
