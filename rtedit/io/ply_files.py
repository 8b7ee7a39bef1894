"""Particle caches as PLY sequences: one binary little-endian PLY file per frame.

rtedit's own reader and writer (the ``plyfile`` package is GPL). A sequence
is named with a run of ``#`` for the frame number (``smoke.####.ply`` ->
``smoke.0001.ply``, ``smoke.0002.ply``, ...), or by any one of its numbered
files; a ``.ply`` name without a number is written as ``name.0001.ply``...
and read as a single frame.

Each file holds the particles that exist in its frame as the ``vertex``
element: ``float x, y, z``, ``int id`` and one ``float`` per attribute
(``temperature``, ``age``, ...). Particles are matched across frames by
``id`` (and come out in ascending id order); one missing from some frames
was not born yet, has died, or is away for a while: rtedit keeps which
particles exist in which frame as the PointMotion's ``alive`` mask and
writes exactly those back, and gives the frames where a particle does not
exist positions by :func:`rtedit.motion.point_motion.fill_absent` (before
its birth at its birth position, after its death at its last, across a gap
in a straight line). The frame rate and units travel in ``comment`` lines
(``comment fps 33``, ``comment units m``), which other tools keep or
ignore.

Reading accepts any scalar property types (``char`` ... ``double``) and
other elements after the vertices; every problem raises
:class:`~rtedit.errors.PointFileError` as ``file: what is wrong (byte N)``.
"""

from __future__ import annotations

import math
import os
import re
import warnings
from pathlib import Path

import numpy as np

from rtedit.errors import OutputPathError, PointFileError
from rtedit.motion.point_motion import PointMotion, fill_absent_in_place
from rtedit.io.file_bytes import read_bytes

TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "<i2", "int16": "<i2",
         "ushort": "<u2", "uint16": "<u2", "int": "<i4", "int32": "<i4", "uint": "<u4", "uint32": "<u4",
         "float": "<f4", "float32": "<f4", "double": "<f8", "float64": "<f8"}
"""PLY scalar types and their little-endian numpy types."""

MAX_HEADER = 65536          # bytes: a PLY header longer than this is not one
DEFAULT_FPS = 24.0          # frames per second of a sequence that does not state its rate
FRAME_DIGITS = 4            # name.0001.ply
_NUMBERED = re.compile(r"^(.*?)(\d+)(\.ply)$", re.IGNORECASE)
_HASHES = re.compile(r"#+")


# ------------------------------------------------------------------------------------- names

def is_sequence_path(path) -> bool:
    """Whether ``path`` names a PLY file or sequence (``.ply``, with or without ``####``)."""
    return Path(os.fspath(path)).suffix.lower() == ".ply"


def _split(path: str, error) -> tuple:
    """``(folder, prefix, width, suffix, number)`` of a sequence name (``number`` None for a ``#`` pattern),
    or None for a name without a frame number."""
    folder, name = os.path.split(path)
    runs = _HASHES.findall(name)
    if len(runs) > 1:
        raise error(f"a sequence's name has one run of '#' for the frame number, not {len(runs)}")
    if runs:
        prefix, suffix = name.split(runs[0])
        return folder, prefix, len(runs[0]), suffix, None
    m = _NUMBERED.match(name)
    if m is None:
        return None
    prefix, digits, suffix = m.groups()
    return folder, prefix, len(digits), suffix, int(digits)


def _members(folder: str, prefix: str, width: int, suffix: str) -> dict:
    """Frame number -> path of the files in ``folder`` named ``prefix`` + number + ``suffix`` (the number
    ``width`` digits with leading zeros, or more digits without)."""
    pattern = re.compile(re.escape(prefix) + r"(\d{%d,})" % width + re.escape(suffix) + "$")
    found = {}
    for n in os.listdir(folder or "."):
        m = pattern.match(n)
        if m and (len(m.group(1)) == width or not m.group(1).startswith("0")):
            found[int(m.group(1))] = os.path.join(folder, n)
    return found


def first_of_each_sequence(paths) -> list:
    """``paths`` with each PLY sequence's numbered files given once, by the first of them in ``paths``
    (a sorted listing: its lowest frame); other paths as they are. A folder's listing names one clip per
    sequence so."""
    seen, out = set(), []
    for p in paths:
        key = sequence_key(p)
        if key is None or key not in seen:
            out.append(p)
            seen.add(key)
    return out


def sequence_key(path):
    """(folder, prefix, width, suffix) of a numbered PLY file's sequence, or None (the folder resolved)."""
    if not os.fspath(path).lower().endswith(".ply"):
        return None
    parts = _split(os.fspath(path), lambda message: PointFileError(message, path))
    if parts is None or parts[4] is None:
        return None
    return (str(Path(parts[0] or ".").expanduser().resolve()),) + tuple(parts[1:4])


def sequence_files(path) -> list:
    """The files of the sequence ``path`` names, as ``[(frame number, path), ...]`` in order.

    ``path`` is a pattern with a run of ``#`` (``smoke.####.ply``), one of the
    numbered files (``smoke.0001.ply``: its whole sequence), or a single file.
    Raises :class:`PointFileError` when no file matches or a frame in the
    middle is missing.
    """
    path = os.fspath(path)
    parts = _split(path, lambda message: PointFileError(message, path))
    if parts is None or parts[4] is not None:
        if not os.path.isfile(path):
            raise PointFileError("no such file", path)
        if parts is None:
            return [(1, path)]
    folder, prefix, width, suffix, _ = parts
    try:
        found = _members(folder, prefix, width, suffix)
    except OSError as e:
        raise PointFileError(f"cannot list the folder of the sequence: {e.strerror}", path) from None
    if not found:
        raise PointFileError(f"no file matches the sequence (looked for {prefix}{'#' * width}{suffix} "
                             f"in {folder or '.'})", path)
    numbers = sorted(found)
    missing = sorted(set(range(numbers[0], numbers[-1] + 1)) - set(numbers))
    if missing:
        shown = ", ".join(str(f) for f in missing[:5]) + (" ..." if len(missing) > 5 else "")
        raise PointFileError(f"the sequence runs from frame {numbers[0]} to {numbers[-1]} but frame(s) "
                             f"{shown} are missing ({len(missing)} files)", path)
    return [(f, found[f]) for f in numbers]


def frame_paths(path, n_frames: int) -> list:
    """The files a sequence of ``n_frames`` is written to: ``####`` filled in from 1, or ``name.ply``
    as ``name.0001.ply`` ...; ``name.0001.ply`` itself numbers on from its number."""
    path = os.fspath(path)
    parts = _split(path, lambda message: OutputPathError(f"{path}: {message}"))
    if parts is None:
        folder, name = os.path.split(path)
        stem = name[:-4] if name.lower().endswith(".ply") else name
        parts = folder, stem + ".", FRAME_DIGITS, name[len(stem):], 1
    folder, prefix, width, suffix, first = parts
    first = 1 if first is None else first
    return [os.path.join(folder, f"{prefix}{first + i:0{width}d}{suffix}") for i in range(n_frames)]


# ------------------------------------------------------------------------------------- reading

class _Header:
    """A parsed PLY header: the vertex element's dtype and count, where the data start, comments."""

    def __init__(self, path: str, data: bytes):
        def fail(message, at):
            raise PointFileError(f"{message} (byte {at})", path)

        if not data.startswith(b"ply"):
            fail(f"not a PLY file: it starts with {data[:8]!r}, not 'ply'", 0)
        end = data.find(b"end_header", 0, MAX_HEADER)
        if end < 0:
            what = "the file ends" if len(data) < MAX_HEADER else f"no 'end_header' in the first {MAX_HEADER} bytes"
            fail(f"{what} before the header's 'end_header'", min(len(data), MAX_HEADER))
        stop = data.find(b"\n", end)
        if stop < 0:
            fail("the file ends after 'end_header' without its line end", len(data))
        self.data_start = stop + 1
        try:
            text = data[:self.data_start].decode("ascii")
        except UnicodeDecodeError as e:
            fail("the header holds a byte that is not ASCII text", e.start)
        self.comments: list = []
        self.elements: list = []  # (name, count, [(property, numpy type)], byte of the element line)
        offset = 0
        fmt = None
        for number, line in enumerate(text.split("\n")):
            at = offset
            offset += len(line) + 1
            words = line.strip().split()
            if number == 0:
                if line.rstrip("\r") != "ply":
                    fail(f"the first line must be 'ply', not {line[:40]!r}", at)
                continue
            if not words:
                continue
            key = words[0]
            if key in ("comment", "obj_info"):
                self.comments.append((line.strip()[len(key):].strip(), at))
            elif key == "format":
                if len(words) != 3:
                    fail(f"expected 'format binary_little_endian 1.0', found {line.strip()[:60]!r}", at)
                fmt = words[1]
                if fmt != "binary_little_endian":
                    fail(f"the file is {fmt[:30]}; rtedit reads binary_little_endian PLY", at)
            elif key == "element":
                if len(words) != 3 or not words[2].isdigit():
                    fail(f"expected 'element NAME COUNT', found {line.strip()[:60]!r}", at)
                self.elements.append((words[1], int(words[2]), [], at))
            elif key == "property":
                if not self.elements:
                    fail("a property before any element", at)
                props = self.elements[-1][2]
                if len(words) >= 2 and words[1] == "list":
                    if len(words) != 5 or words[2] not in TYPES or words[3] not in TYPES:
                        fail(f"expected 'property list COUNT_TYPE TYPE NAME', found {line.strip()[:60]!r}", at)
                    props.append((words[4], None))
                elif len(words) != 3:
                    fail(f"expected 'property TYPE NAME', found {line.strip()[:60]!r}", at)
                elif words[1] not in TYPES:
                    fail(f"unknown property type {words[1][:20]!r} (PLY has {', '.join(sorted(TYPES))})",
                         at + line.find(words[1]))
                else:
                    if any(n == words[2] for n, _ in props):
                        fail(f"property {words[2][:40]!r} is given twice", at)
                    props.append((words[2], TYPES[words[1]]))
            elif key == "end_header":
                break
            else:
                fail(f"unknown header line {line.strip()[:60]!r}", at)
        if fmt is None:
            fail("the header has no 'format' line", 0)
        vertex = [e for e in self.elements if e[0] == "vertex"]
        if not vertex:
            fail("the header has no 'element vertex'", self.data_start)
        before = 0
        for name, count, props, at in self.elements:
            if name == "vertex":
                break
            if any(t is None for _, t in props):
                fail(f"element {name[:40]!r} before the vertices has list properties, which rtedit "
                     "cannot step over", at)
            before += count * sum(np.dtype(t).itemsize for _, t in props)
        name, self.count, props, at = vertex[0]
        lists = [n for n, t in props if t is None]
        if lists:
            fail(f"the vertex property {lists[0][:40]!r} is a list; particles have scalar properties", at)
        names = [n for n, _ in props]
        for axis in "xyz":
            if axis not in names:
                fail(f"the vertices have no property {axis!r} (they have {', '.join(names) or 'none'})", at)
        self.dtype = np.dtype([(n, t) for n, t in props])
        self.vertex_start = self.data_start + before
        self.element_line = at

    def byte(self, vertex: int, name: str) -> int:
        """Where property ``name`` of vertex ``vertex`` is in the file."""
        return self.vertex_start + vertex * self.dtype.itemsize + self.dtype.fields[name][1]

    def comment(self, key: str) -> tuple:
        """``(value, byte of its line)`` of the first ``comment KEY VALUE``, or ``(None, None)``."""
        for c, at in self.comments:
            words = c.split()
            if len(words) == 2 and words[0] == key:
                return words[1], at
        return None, None


def read_ply_frame(path: str) -> tuple:
    """One PLY file: ``(vertices (structured array), header)``."""
    data = read_bytes(path, PointFileError)
    header = _Header(path, data)
    need = header.vertex_start + header.count * header.dtype.itemsize
    if len(data) < need:
        whole = (len(data) - header.vertex_start) // max(header.dtype.itemsize, 1)
        raise PointFileError(f"the file is truncated: its header gives {header.count} vertices of "
                             f"{header.dtype.itemsize} bytes, which end at byte {need}, but the file ends "
                             f"after {max(whole, 0)} whole vertices (byte {len(data)})", path)
    v = np.frombuffer(data, header.dtype, header.count, header.vertex_start)
    return v, header


def _check_values(path: str, v: np.ndarray, header: _Header, limit: float) -> None:
    """Coordinates finite and within ``limit``, other float properties finite; ids whole numbers."""
    for name in header.dtype.names:
        col = v[name]
        if col.dtype.kind == "f":
            bad = ~np.isfinite(col)
            if name in ("x", "y", "z"):
                with np.errstate(invalid="ignore"):
                    bad |= np.abs(col) > limit
            if bad.any():
                i = int(np.argmax(bad))
                what = f"finite and within {limit:g}" if name in "xyz" else "finite"
                raise PointFileError(f"vertex {i}: {name} is {col[i]}; it must be {what} "
                                     f"({int(bad.sum())} are not) (byte {header.byte(i, name)})", path)


def read_ply_sequence(path) -> PointMotion:
    """Read a PLY sequence (or one PLY file) as particles, matched across frames by ``id``.

    Without an ``id`` property every frame must have the same particles in
    the same order (they are matched by their place). The frame rate is the
    files' ``comment fps``; without one it is :data:`DEFAULT_FPS` (with a warning).
    """
    from rtedit.io.bvh_reader import FPS_RANGE, MAX_POSITION
    files = sequence_files(path)
    frames, first_names, fps, units, have_ids = [], None, None, None, None
    for _, file in files:
        v, header = read_ply_frame(file)
        names = set(header.dtype.names)
        if first_names is None:
            first_names, first_file = names, file
            have_ids = "id" in names
            text, at = header.comment("fps")
            if text is not None:
                try:
                    fps = float(text)
                except ValueError:
                    fps = math.nan
                if not (math.isfinite(fps) and FPS_RANGE[0] <= fps <= FPS_RANGE[1]):
                    raise PointFileError(f"'comment fps {text[:20]}' is not a frame rate rtedit reads "
                                         f"({FPS_RANGE[0]:g} to {FPS_RANGE[1]:g}) (byte {at})", file)
            units = header.comment("units")[0] or "unknown"
        elif names != first_names:
            extra, lacking = sorted(names - first_names), sorted(first_names - names)
            raise PointFileError(f"its vertices have other properties than {os.path.basename(first_file)}'s"
                                 + (f"; extra: {', '.join(extra)}" if extra else "")
                                 + (f"; missing: {', '.join(lacking)}" if lacking else "")
                                 + f" (byte {header.element_line})", file)
        _check_values(file, v, header, MAX_POSITION)
        if have_ids:
            col = v["id"]
            if col.dtype.kind == "f":
                whole = np.isfinite(col) & (col == np.round(col)) & (np.abs(col) < 2.0 ** 53)
                if not whole.all():
                    i = int(np.argmin(whole))
                    raise PointFileError(f"vertex {i}: id {col[i]} is not a whole number "
                                         f"(byte {header.byte(i, 'id')})", file)
            ids = col.astype(np.int64)
            order = np.argsort(ids, kind="stable")
            dup = np.flatnonzero(np.diff(ids[order]) == 0)
            if len(dup):
                i = int(max(order[dup[0]], order[dup[0] + 1]))
                raise PointFileError(f"vertex {i}: id {ids[i]} is given to two vertices of this frame "
                                     f"(byte {header.byte(i, 'id')})", file)
        elif frames and len(v) != len(frames[0][1]):
            raise PointFileError(f"there is no 'id' property, so particles are matched by their place, but "
                                 f"this frame has {len(v)} vertices and {os.path.basename(first_file)} "
                                 f"{len(frames[0][1])} (byte {header.element_line})", file)
        frames.append((file, v, ids if have_ids else None))
    if fps is None:
        fps = DEFAULT_FPS
        warnings.warn(f"{path}: the files state no frame rate ('comment fps N'); read at {DEFAULT_FPS:g} fps",
                      stacklevel=2)
    attribute_names = [n for n in frames[0][1].dtype.names if n not in ("x", "y", "z", "id")]
    n_frames = len(frames)
    if have_ids:  # the union of the frames' ids (frames with the ids of the one before add none)
        distinct = [ids for i, (_, _, ids) in enumerate(frames)
                    if i == 0 or not np.array_equal(ids, frames[i - 1][2])]
        all_ids = np.unique(np.concatenate(distinct))
    else:
        all_ids = np.arange(len(frames[0][1]), dtype=np.int64)
    n = len(all_ids)
    # every sample is either read or filled from the same particle's read ones
    positions = np.empty((n_frames, n, 3))
    attributes = {name: np.empty((n_frames, n), np.float32) for name in attribute_names}
    alive = np.zeros((n_frames, n), dtype=bool)
    for f, (_, v, ids) in enumerate(frames):
        idx = slice(None) if not have_ids or np.array_equal(ids, all_ids) else np.searchsorted(all_ids, ids)
        alive[f, idx] = True
        for axis, name in enumerate("xyz"):
            positions[f, idx, axis] = v[name]
        for name, values in attributes.items():
            values[f, idx] = v[name]
    fill_absent_in_place([positions, *attributes.values()], alive)
    for a in (positions, *attributes.values()):
        a.setflags(write=False)  # kept by PointMotion without a copy
    try:
        return PointMotion(positions, fps, None, {}, units, "particles", attributes=attributes,
                           ids=all_ids, alive=alive)
    except ValueError as e:
        raise PointFileError(str(e), os.fspath(path)) from None


# ------------------------------------------------------------------------------------- writing

def write_ply_sequence(points: PointMotion, path, *, force: bool = False, inputs: tuple = ()) -> list:
    """Write one binary little-endian PLY file per frame (see :func:`frame_paths` for the names).

    Each frame's file holds the particles alive in it (and, for markers, the
    points that are not gaps), as ``float x y z``, ``int id`` and a ``float``
    per attribute. Every file is checked before any is written, all are
    written to temporary names and renamed into place together; existing
    files are replaced only with ``force``, and then files of the same
    sequence numbered past the new last frame (left from a longer one) are
    removed, so the sequence reads back as written.

    Returns
    -------
    list of Path
        The files written.
    """
    from rtedit.io.safe_write import PendingFile, check_output
    paths = frame_paths(path, points.n_frames)
    ids = points.ids
    if len(ids) and (ids.min() < -2 ** 31 or ids.max() >= 2 ** 31):
        raise OutputPathError(f"{path}: PLY's 'int id' holds -2^31 .. 2^31 - 1; these ids reach "
                              f"{int(ids.min())} .. {int(ids.max())}")
    for name in points.attributes:
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name) or name in ("x", "y", "z", "id"):
            raise OutputPathError(f"{path}: attribute {name!r} cannot be a PLY property name")
    for p in paths:
        check_output(p, force=force, inputs=inputs)
    folder, prefix, width, suffix, first = _split(paths[0], OutputPathError)
    try:
        others = _members(folder, prefix, width, suffix)
    except OSError:
        others = {}
    stale = [q for f, q in sorted(others.items()) if not first <= f < first + len(paths)]
    if stale and not force:
        raise OutputPathError(f"{paths[0]}: {len(stale)} other file(s) of this sequence exist "
                              f"({os.path.basename(stale[0])}{' ...' if len(stale) > 1 else ''}), which would "
                              "read back with it; use --force to replace the whole sequence")
    for q in stale:
        check_output(q, force=True, inputs=inputs)
    names = list(points.attributes)
    dtype = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("id", "<i4")] + [(n, "<f4") for n in names])
    alive = points.alive_mask & ~np.isnan(points.positions).any(axis=-1)
    pending = []
    try:
        for f, p in enumerate(paths):
            pend = PendingFile(p, force=force, inputs=inputs)
            pending.append(pend)
            keep = np.flatnonzero(alive[f])
            rows = np.empty(len(keep), dtype)
            for axis, key in enumerate("xyz"):
                rows[key] = points.positions[f, keep, axis]
            rows["id"] = ids[keep]
            for n in names:
                rows[n] = points.attributes[n][f, keep]
            head = ["ply", "format binary_little_endian 1.0",
                    f"comment rtedit {points.kind} frame {f + 1} of {points.n_frames}",
                    f"comment fps {points.fps:.17g}", f"comment units {points.units}",
                    f"element vertex {len(keep)}", "property float x", "property float y", "property float z",
                    "property int id"] + [f"property float {n}" for n in names] + ["end_header"]
            with open(pend.tmp, "wb") as out:
                out.write(("\n".join(head) + "\n").encode("ascii"))
                out.write(rows.tobytes())
        written = [pend.commit() for pend in pending]
    except BaseException:
        for pend in pending:
            pend.discard()
        raise
    for p in stale:
        os.unlink(p)
    return written
