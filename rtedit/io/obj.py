"""Wavefront OBJ meshes, read and written: vertices and polygon faces (triangles, quads, or both).

Only what a face rig needs is kept: ``v`` positions and ``f`` faces. Face
corners may be written ``i``, ``i/t``, ``i//n`` or ``i/t/n``, with negative
indices counting back from the last vertex read; texture coordinates,
normals, groups, materials and smoothing lines are skipped. Every problem
raises :class:`rtedit.errors.MeshFileError` with ``path:line:col``.
:func:`write_obj` writes ``v`` and ``f`` lines, atomically.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from rtedit.errors import MeshFileError, MotionError
from rtedit.io.safe_write import write_atomic
from rtedit.io.file_bytes import read_bytes

MAX_COORDINATE = 1e7
SKIPPED = frozenset({"vt", "vn", "vp", "g", "o", "s", "usemtl", "mtllib", "l", "p", "cstype", "deg", "curv",
                     "curv2", "surf", "parm", "end", "bevel", "c_interp", "d_interp", "lod", "shadow_obj",
                     "trace_obj", "maplib", "usemap"})


@dataclass(frozen=True, eq=False)
class ObjMesh:
    """A mesh read from OBJ.

    Attributes
    ----------
    vertices : ndarray of shape (n_vertices, 3)
    faces : ndarray of shape (n_faces, k) when every face has k corners, else a tuple of index tuples
        0-based vertex indices.
    path : str
    """

    vertices: np.ndarray
    faces: object
    path: str = ""

    @property
    def n_vertices(self) -> int:
        return len(self.vertices)

    @property
    def n_faces(self) -> int:
        return len(self.faces)


def _split(line: str):
    """Tokens of a line with the 1-based column where each starts."""
    out, i, n = [], 0, len(line)
    while i < n:
        while i < n and line[i] in " \t":
            i += 1
        if i >= n:
            break
        j = i
        while j < n and line[j] not in " \t":
            j += 1
        out.append((line[i:j], i + 1))
        i = j
    return out


def read_obj(path: str | os.PathLike) -> ObjMesh:
    """Read an OBJ file's vertices and faces (see the module text)."""
    path = os.fspath(path)
    data = read_bytes(path, MeshFileError)
    if b"\x00" in data:
        at = data.index(b"\x00")
        line = data.count(b"\n", 0, at) + 1
        raise MeshFileError("a NUL byte: this is not an OBJ text file", path, line,
                            at - (data.rfind(b"\n", 0, at) + 1) + 1)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        raise MeshFileError("bytes that are not UTF-8 text: this is not an OBJ file", path, line,
                            e.start - (data.rfind(b"\n", 0, e.start) + 1) + 1) from None

    vertices, faces = [], []
    pending = ""
    pending_start = 0
    for number, raw in enumerate(text.replace("\r\n", "\n").replace("\r", "\n").split("\n"), start=1):
        if raw.endswith("\\"):  # a line continued on the next
            if not pending:
                pending_start = number
            pending += raw[:-1] + " "
            continue
        line = pending + raw
        where = pending_start if pending else number
        pending = ""
        hash_at = line.find("#")
        if hash_at >= 0:
            line = line[:hash_at]
        tokens = _split(line)
        if not tokens:
            continue
        key, col = tokens[0]
        if key == "v":
            if len(tokens) < 4:
                raise MeshFileError(f"a vertex needs x, y and z, found {len(tokens) - 1} number(s)", path, where,
                                    len(line) + 1)
            xyz = []
            for tok, c in tokens[1:4]:
                try:
                    value = float(tok)
                except ValueError:
                    raise MeshFileError(f"expected a number, found {tok[:40]!r}", path, where, c) from None
                if not (math.isfinite(value) and abs(value) <= MAX_COORDINATE):
                    raise MeshFileError(f"a coordinate must be finite and within {MAX_COORDINATE:g}, found "
                                        f"{tok[:40]!r}", path, where, c)
                xyz.append(value)
            vertices.append(xyz)
        elif key == "f":
            if len(tokens) < 4:
                raise MeshFileError(f"a face needs at least 3 corners, found {len(tokens) - 1}", path, where,
                                    len(line) + 1)
            corners = []
            for tok, c in tokens[1:]:
                head = tok.split("/")[0]
                try:
                    index = int(head)
                except ValueError:
                    raise MeshFileError(f"expected a vertex index, found {tok[:40]!r}", path, where, c) from None
                if index == 0:
                    raise MeshFileError("vertex indices count from 1 (or back from -1); 0 is none", path, where, c)
                resolved = index - 1 if index > 0 else len(vertices) + index
                if not 0 <= resolved < len(vertices):
                    raise MeshFileError(f"vertex {index} does not exist: {len(vertices)} vertices are defined "
                                        "before this line", path, where, c)
                corners.append(resolved)
            if len(set(corners)) < 3:
                raise MeshFileError(f"a face needs 3 different vertices, found {len(set(corners))}", path, where, col)
            faces.append(tuple(corners))
        elif key not in SKIPPED:
            raise MeshFileError(f"unknown OBJ statement {key[:40]!r}", path, where, col)
    if not vertices:
        raise MeshFileError("no vertices ('v' lines)", path)
    if not faces:
        raise MeshFileError("no faces ('f' lines): rtedit needs a surface, not a point cloud", path)
    sizes = {len(f) for f in faces}
    out = np.array(faces, dtype=np.int64) if len(sizes) == 1 else tuple(faces)
    return ObjMesh(np.array(vertices, dtype=np.float64), out, path)


def write_obj(path: str | os.PathLike, vertices, faces, *, comment: str = "", force: bool = False,
              inputs: tuple = ()) -> None:
    """Write a mesh as OBJ: ``v x y z`` lines, then ``f`` lines with 1-based indices.

    Parameters
    ----------
    vertices : ndarray of shape (n_vertices, 3)
    faces : ndarray of shape (n_faces, 3 or 4)
        0-based vertex indices (triangles or quads).
    comment : str
        Written as ``#`` lines at the top (units, source, licence).
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    if v.ndim != 2 or v.shape[1] != 3:
        raise MotionError(f"vertices must have shape (n, 3), got {v.shape}")
    if f.ndim != 2 or f.shape[1] not in (3, 4) or (f.size and (f.min() < 0 or f.max() >= len(v))):
        raise MotionError(f"faces must have shape (n, 3) or (n, 4) with indices below {len(v)}")
    head = "".join(f"# {line}\n" for line in comment.splitlines())

    def write(tmp: str):
        with open(tmp, "w", encoding="utf-8", newline="\n") as out:
            out.write(head)
            np.savetxt(out, v, fmt="v %.6f %.6f %.6f")
            np.savetxt(out, f + 1, fmt="f" + " %d" * f.shape[1])
    write_atomic(path, write, force=force, inputs=inputs, suffix=".obj")
