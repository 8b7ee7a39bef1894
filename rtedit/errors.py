"""Typed errors of rtedit, each able to say where a problem is."""

from __future__ import annotations


class RteditError(Exception):
    """Base of every error rtedit raises on purpose (bad input, bad arguments)."""


class FileFormatError(RteditError, ValueError):
    """A file could not be read.

    Formats as ``path:line:col: what`` when a position is known, so that
    editors and terminals can jump to it.
    """

    def __init__(self, message: str, path: str | None = None,
                 line: int | None = None, col: int | None = None):
        self.message = message
        self.path = path
        self.line = line
        self.col = col
        super().__init__(self.__str__())

    def __str__(self) -> str:
        where = ""
        if self.path is not None:
            where = str(self.path)
            if self.line is not None:
                where += f":{self.line}"
                if self.col is not None:
                    where += f":{self.col}"
            where += ": "
        return f"{where}{self.message}"


class BVHParseError(FileFormatError):
    """A BVH file is malformed."""


class PointFileError(FileFormatError):
    """A marker or particle file (NPZ, C3D, TRC, OpenFace CSV) is malformed."""


class MeshFileError(FileFormatError):
    """A mesh file (OBJ) is malformed."""


class MotionError(RteditError, ValueError):
    """Motions do not fit together (topology, shapes, frame rates)."""


class OutputPathError(RteditError):
    """An output would overwrite an input or an existing file."""


class RetargetError(MotionError):
    """A clip cannot be put on another skeleton: the two share too few joint roles."""
