"""Motions inside NPZ files: skeletons as JSON strings, frames as float arrays.

A skeletal motion on its own is an NPZ with ``format = rtedit-motion/1``
and the arrays of :func:`pack` without a prefix; model files embed motions
the same way under prefixes.

Every NPZ rtedit reads goes through :func:`read_npz`, which reads the zip
archive and each ``.npy`` member itself (no pickle, no allocation before the
member's size is known to match its header) so that every problem names its
place: ``byte N`` for the archive's structure, ``key 'name'`` for a member
(:class:`NpzContents` checks shapes, types and values the same way).
"""

from __future__ import annotations

import ast
import json
import math
import os
import re
import struct
import zipfile
import zlib

import numpy as np

from rtedit.errors import FileFormatError, MotionError, PointFileError
from rtedit.io.bvh_reader import FPS_RANGE, MAX_JOINTS, MAX_POSITION, with_guessed_units
from rtedit.io.safe_write import write_npz
from rtedit.motion.motion import Motion
from rtedit.motion.point_motion import PointMotion
from rtedit.motion.skeleton import Skeleton
from rtedit.motion.units import UNKNOWN, check_units


def skeleton_to_json(sk: Skeleton) -> str:
    return json.dumps({"names": list(sk.names), "parents": sk.parents.tolist(), "offsets": sk.offsets.tolist(),
                       "channels": [list(c) for c in sk.channels], "end_sites": list(sk.end_sites)})


def skeleton_from_json(text: str, where: str = "skeleton") -> Skeleton:
    """The skeleton of :func:`skeleton_to_json` (raises :class:`FileFormatError` naming ``where``)."""
    return _skeleton(loads_json(text, where), where)


def _skeleton(d, where: str) -> Skeleton:
    from rtedit.errors import MotionError
    from rtedit.motion.skeleton import POSITION_CHANNELS, ROTATION_CHANNELS

    def fail(message):
        raise FileFormatError(f"{where}: {message}")

    if not isinstance(d, dict):
        fail(f"must be a JSON object, not {_json_type(d)}")
    for k in ("names", "parents", "offsets", "channels"):
        if k not in d:
            fail(f"has no {k!r}")
    names, parents, offsets, channels = d["names"], d["parents"], d["offsets"], d["channels"]
    end_sites = d.get("end_sites", [False] * len(names) if isinstance(names, list) else None)
    if not isinstance(names, list) or not names:
        fail(f"'names' must be a non-empty list, not {_json_type(names)}")
    n = len(names)
    if n > MAX_JOINTS:
        fail(f"{n} joints: more than {MAX_JOINTS}")
    for k, v in (("parents", parents), ("offsets", offsets), ("channels", channels), ("end_sites", end_sites)):
        if not isinstance(v, list) or len(v) != n:
            fail(f"{k!r} must be a list of {n} (one per name), not {_json_type(v)}"
                 + (f" of {len(v)}" if isinstance(v, list) else ""))
    for i, name in enumerate(names):
        if not isinstance(name, str) or not _is_text(name):
            fail(f"names[{i}] must be text, not {name!r}")
    for i, p in enumerate(parents):
        if not _is_int(p):
            fail(f"parents[{i}] must be a whole number, not {p!r}")
    for i, o in enumerate(offsets):
        if not (isinstance(o, list) and len(o) == 3 and all(_is_number(v) and abs(v) <= MAX_POSITION for v in o)):
            fail(f"offsets[{i}] must be three numbers within {MAX_POSITION:g}, not {o!r}")
    known = POSITION_CHANNELS + ROTATION_CHANNELS
    for i, c in enumerate(channels):
        if not (isinstance(c, list) and len(c) <= 6 and all(isinstance(x, str) and x in known for x in c)
                and len(set(c)) == len(c)):
            fail(f"channels[{i}] must be a list of distinct channel names ({', '.join(known)}), not {c!r}")
    for i, e in enumerate(end_sites):
        if not isinstance(e, bool):
            fail(f"end_sites[{i}] must be true or false, not {e!r}")
    try:
        return Skeleton(tuple(names), np.array(parents, dtype=np.int64), np.array(offsets, dtype=np.float64),
                        tuple(tuple(c) for c in channels), tuple(end_sites))
    except MotionError as e:
        fail(str(e))


def pack(prefix: str, data) -> dict:
    """Arrays for an NPZ holding a Motion or PointMotion under ``prefix``."""
    if isinstance(data, Motion):
        return {f"{prefix}kind": np.array("skeleton"), f"{prefix}skeleton": np.array(skeleton_to_json(data.skeleton)),
                f"{prefix}rotations": data.rotations, f"{prefix}translations": data.translations,
                f"{prefix}fps": np.array(data.fps), f"{prefix}frame_time": np.array(data.frame_time or ""),
                f"{prefix}units": np.array(data.units)}
    return {f"{prefix}kind": np.array("points"), f"{prefix}positions": data.positions,
            f"{prefix}fps": np.array(data.fps), f"{prefix}names": np.array(data.names),
            f"{prefix}regions": np.array(json.dumps({k: list(v) for k, v in data.regions.items()})),
            f"{prefix}units": np.array(data.units), f"{prefix}point_kind": np.array(data.kind),
            **point_extras(prefix, data)}


def point_extras(prefix: str, data: PointMotion) -> dict:
    """The NPZ arrays of a PointMotion beyond its positions: ``ids`` (int64, per point), ``alive``
    (bool, frames x points, only when some point is absent from some frame), ``attribute_names`` and
    ``attribute_values`` (float32, attributes x frames x points, only when there are attributes)."""
    out = {f"{prefix}ids": data.ids}
    if data.alive is not None:
        out[f"{prefix}alive"] = data.alive
    if data.attributes:
        out[f"{prefix}attribute_names"] = np.array(list(data.attributes))
        out[f"{prefix}attribute_values"] = np.stack(list(data.attributes.values()))
    return out


def _point_extras_from(z: "NpzContents", prefix: str, n_frames: int, n_points: int) -> dict:
    """The keys of :func:`point_extras` from ``z``, checked (files written before them have none)."""
    out = {}
    key = f"{prefix}ids"
    if key in z:
        ids = z.get(key)
        if ids.shape != (n_points,) or (n_points and ids.dtype.kind not in "iu"):
            z.fail(key, f"must be {n_points} integers (one per point), not {_described(ids)}")
        ids = ids.astype(np.int64)
        unique, counts = np.unique(ids, return_counts=True)
        if len(unique) != n_points:
            z.fail(key, f"must be distinct; id {int(unique[counts > 1][0])} is given to {int(counts.max())} points")
        out["ids"] = ids
    key = f"{prefix}alive"
    if key in z:
        alive = z.get(key)
        if alive.shape != (n_frames, n_points) or alive.dtype.kind != "b":
            z.fail(key, f"must be booleans of shape (frames, points) = {(n_frames, n_points)}, not {_described(alive)}")
        out["alive"] = alive
    key = f"{prefix}attribute_names"
    if key in z or f"{prefix}attribute_values" in z:
        raw = z.get(key)
        names = z.strings(key, raw.shape[0] if raw.ndim == 1 else 0, "per attribute")
        if len(set(names)) != len(names):
            z.fail(key, "names an attribute twice")
        values = z.floats(f"{prefix}attribute_values", (len(names), n_frames, n_points),
                          f"(attributes, frames, points) = {(len(names), n_frames, n_points)}")
        out["attributes"] = dict(zip(names, values))
    return out


def unpack(prefix: str, z: "NpzContents", path: str | None = None):
    """The Motion or PointMotion stored under ``prefix`` of ``z`` (from :func:`read_npz`).

    Raises
    ------
    FileFormatError
        Naming the key at fault (``z``'s error class).
    """
    kind = z.text(f"{prefix}kind")
    if kind == "skeleton":
        return _motion(prefix, z)
    if kind == "points":
        return points_from(z, prefix, kind_key=f"{prefix}point_kind", optional=False)
    z.fail(f"{prefix}kind", f"must be 'skeleton' or 'points', not {kind[:40]!r}{z.context}")


def _motion(prefix: str, z: "NpzContents") -> Motion:
    key = f"{prefix}skeleton"
    try:
        skeleton = _skeleton(z.json(key), f"key {key!r}")
    except FileFormatError as e:
        raise z.error(e.message, z.path) from None
    j = skeleton.n_joints
    rot = z.floats(f"{prefix}rotations", (None, j, 4), f"(frames, {j}, 4)")
    n = rot.shape[0]
    if n == 0:
        z.fail(f"{prefix}rotations", "has no frames: a motion needs at least one")
    with np.errstate(over="ignore"):
        norms = np.linalg.norm(rot, axis=-1)
    bad = np.abs(norms - 1.0) > UNIT_TOLERANCE
    if bad.any():
        f, k = (int(i[0]) for i in np.nonzero(bad))
        z.fail(f"{prefix}rotations", f"frame {f}, joint {skeleton.names[k]!r} is not a unit quaternion "
                                     f"(length {norms[f, k]:.6g})")
    trans = z.floats(f"{prefix}translations", (n, j, 3), f"({n}, {j}, 3) like rotations", limit=MAX_POSITION)
    fps = z.rate(f"{prefix}fps")
    frame_time = z.text(f"{prefix}frame_time") if f"{prefix}frame_time" in z else ""
    if frame_time and not _frame_time_text(frame_time):
        z.fail(f"{prefix}frame_time", f"must be a positive number as a BVH file writes it, not {frame_time[:40]!r}")
    units = z.text(f"{prefix}units") if f"{prefix}units" in z else UNKNOWN
    try:
        units = check_units(units)
    except MotionError as e:
        z.fail(f"{prefix}units", str(e))
    return with_guessed_units(Motion(skeleton, rot, trans, fps, frame_time or None, units))


UNIT_TOLERANCE = 1e-3   # quaternion length; rtedit writes them to 1e-15


def _frame_time_text(text: str) -> bool:
    if not re.fullmatch(r"[+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?", text):
        return False
    value = float(text)
    return math.isfinite(value) and value > 0


def points_from(z: "NpzContents", prefix: str = "", *, kind_key: str = "kind", optional: bool = True) -> PointMotion:
    """Point data stored under ``prefix`` (``names``, ``regions``, ``units`` and the kind optional when
    ``optional``, as plain point NPZ files may leave them out)."""
    pos = z.floats(f"{prefix}positions", (None, None, 3), "(frames, points, 3)", nan=True, limit=MAX_POSITION)
    n_frames, n_points = pos.shape[:2]
    if n_frames == 0:
        z.fail(f"{prefix}positions", "has no frames: point data needs at least one")
    fps = z.rate(f"{prefix}fps")
    names = None
    if not optional or f"{prefix}names" in z:
        names = z.strings(f"{prefix}names", n_points, f"per point of key '{prefix}positions'")
    regions = {}
    if not optional or f"{prefix}regions" in z:
        key = f"{prefix}regions"
        d = z.json(key)
        if not isinstance(d, dict):
            z.fail(key, f"must be a JSON object of point index lists, not {_json_type(d)}")
        for name, idx in d.items():
            if not (isinstance(idx, list) and all(_is_int(i) and 0 <= i < n_points for i in idx)):
                z.fail(key, f"region {name[:40]!r} must be a list of point indices 0..{n_points - 1}, "
                            f"not {str(idx)[:60]}")
            if not _is_text(name):
                z.fail(key, f"region name {name[:40]!r} is not text")
            regions[name] = tuple(idx)
    units = z.text(f"{prefix}units") if not optional or f"{prefix}units" in z else "unknown"
    kind = z.text(kind_key) if not optional or kind_key in z else "markers"
    if kind not in ("markers", "particles"):
        z.fail(kind_key, f"must be 'markers' or 'particles', not {kind[:40]!r}")
    return PointMotion(pos, fps, names, regions, units, kind, **_point_extras_from(z, prefix, n_frames, n_points))


MOTION_FORMAT = "rtedit-motion/1"


def npz_format(path: str) -> str:
    """The ``format`` an rtedit NPZ declares (files without one are point data)."""
    from rtedit.io.point_files import POINTS_FORMAT
    z = read_npz(path, PointFileError, only=("format",))
    return z.text("format") if "format" in z else POINTS_FORMAT


def read_npz_motion(path: str) -> Motion:
    """Read a skeletal motion written by :func:`write_npz_motion`."""
    z = read_npz(path, FileFormatError)
    fmt = z.text("format") if "format" in z else "missing"
    if fmt != MOTION_FORMAT:
        z.fail("format", f"is {fmt[:40]!r}, not {MOTION_FORMAT!r}")
    z.read_as(MOTION_FORMAT)
    return unpack("", z)


# ------------------------------------------------------------------------------------- reading an NPZ

MAX_HEADER = 10_000          # bytes of a .npy header (numpy's own limit)
MAX_JSON_DEPTH = 64          # nesting of the JSON held in text members
_DEFLATE_RATIO = 1032        # the most deflate can expand
_DTYPE_KINDS = "biufcUS"     # no objects (pickles), records, dates or raw bytes
_END = b"PK\x05\x06"


class NpzContents:
    """The arrays of an NPZ file, with checked accessors whose errors name the key.

    Attributes
    ----------
    path : str
    arrays : dict of str to ndarray
    error : type
        The :class:`FileFormatError` subclass raised.
    """

    def __init__(self, path: str, arrays: dict, error=FileFormatError):
        self.path, self.arrays, self.error = path, arrays, error
        self.context = ""   # said after a missing key: what the file claims to be

    def read_as(self, fmt: str) -> None:
        """Say, with every missing key, which format the file was read as and why."""
        said = f"key 'format' says {self.text('format')[:40]!r}" if "format" in self else "there is no key 'format'"
        self.context = f" (read as {fmt}: {said})"

    @property
    def files(self) -> list:
        return list(self.arrays)

    def __contains__(self, key) -> bool:
        return key in self.arrays

    def fail(self, key: str, message: str):
        raise self.error(f"key {key!r} {message}", self.path)

    def get(self, key: str) -> np.ndarray:
        if key not in self.arrays:
            raise self.error(f"key {key!r} is missing{self.context}", self.path)
        return self.arrays[key]

    def text(self, key: str) -> str:
        """A 0-d string member as ``str`` (UTF-8)."""
        a = self.get(key)
        if a.shape != () or a.dtype.kind not in "US":
            self.fail(key, f"must be one string, not {_described(a)}")
        return _as_text(a[()], self, key)

    def strings(self, key: str, n: int, per: str) -> tuple:
        """A 1-d array of ``n`` strings, one ``per`` (what ``n`` counts, for the message)."""
        a = self.get(key)
        if a.shape != (n,) or (n and a.dtype.kind not in "US"):
            self.fail(key, f"must be {n} strings (one {per}), not {_described(a)}")
        return tuple(_as_text(v, self, key, i) for i, v in enumerate(a))

    def number(self, key: str) -> float:
        """A 0-d real number."""
        a = self.get(key)
        if a.shape != () or a.dtype.kind not in "iuf":
            self.fail(key, f"must be one number, not {_described(a)}")
        value = float(a[()])
        if not math.isfinite(value):
            self.fail(key, f"must be a finite number, not {value}")
        return value

    def rate(self, key: str) -> float:
        """Frames per second within :data:`rtedit.io.bvh_reader.FPS_RANGE`."""
        fps = self.number(key)
        if not FPS_RANGE[0] <= fps <= FPS_RANGE[1]:
            self.fail(key, f"is {fps:.6g} frames per second; rtedit reads {FPS_RANGE[0]:g} to {FPS_RANGE[1]:g}")
        return fps

    def floats(self, key: str, shape: tuple, described: str, *, nan: bool = False,
               limit: float | None = None) -> np.ndarray:
        """A real array of ``shape`` (``None`` for any length) as float64: finite (or NaN when ``nan``)
        and within ``limit``."""
        a = self.get(key)
        if a.ndim != len(shape) or any(s is not None and s != d for s, d in zip(shape, a.shape)):
            self.fail(key, f"must have shape {described}, not {a.shape}")
        if a.dtype.kind not in "iuf":
            self.fail(key, f"must hold real numbers, not {_described(a)}")
        with np.errstate(over="ignore"):
            x = a.astype(np.float64)
        bad = np.isinf(x) if nan else ~np.isfinite(x)
        if limit is not None:
            with np.errstate(invalid="ignore"):
                bad |= np.abs(x) > limit
        if bad.any():
            where = tuple(int(i[0]) for i in np.nonzero(bad))
            what = "finite" + (" or NaN" if nan else "") + (f" and within {limit:g}" if limit is not None else "")
            self.fail(key, f"must be {what}; element {where} is {x[where]:.6g}")
        return x

    def json(self, key: str):
        """A string member holding JSON."""
        try:
            return loads_json(self.text(key), f"key {key!r}")
        except FileFormatError as e:
            raise self.error(e.message, self.path) from None


def _described(a: np.ndarray) -> str:
    return f"an array of shape {a.shape} and type {a.dtype}" if a.shape else f"a {a.dtype} value"


def _as_text(v, z: NpzContents, key: str, i: int | None = None) -> str:
    at = "" if i is None else f" (entry {i})"
    if isinstance(v, bytes):
        try:
            v = v.decode("utf-8")
        except UnicodeDecodeError as e:
            z.fail(key, f"is not UTF-8 text{at}: byte {e.start} of the string")
    v = str(v)
    if not _is_text(v):
        z.fail(key, f"holds a character that is not text (a lone surrogate){at}")
    return v


def _is_text(s: str) -> bool:
    try:
        s.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and -2 ** 63 <= v < 2 ** 63


def _is_number(v) -> bool:
    return _is_int(v) or (isinstance(v, float) and math.isfinite(v))


def _json_type(v) -> str:
    return {dict: "an object", list: "a list", str: "text", bool: "true/false", type(None): "null"}.get(
        type(v), "a number")


def _no_constant(name: str):
    raise ValueError(f"{name} is not a JSON number")


def loads_json(text: str, where: str):
    """Strict JSON (no NaN or Infinity, nesting at most :data:`MAX_JSON_DEPTH`).

    Raises
    ------
    FileFormatError
        ``where: not valid JSON at line L, column C: ...``.
    """
    depth, at = _json_depth(text)
    if depth > MAX_JSON_DEPTH:
        line = text.count("\n", 0, at) + 1
        col = at - (text.rfind("\n", 0, at) + 1) + 1
        raise FileFormatError(f"{where}: JSON nested deeper than {MAX_JSON_DEPTH} levels at line {line}, "
                              f"column {col}")
    try:
        return json.loads(text, parse_constant=_no_constant)
    except json.JSONDecodeError as e:
        raise FileFormatError(f"{where}: not valid JSON at line {e.lineno}, column {e.colno}: {e.msg}") from None
    except ValueError as e:   # NaN, Infinity; integers longer than Python converts
        raise FileFormatError(f"{where}: not valid JSON: {e}") from None


def _json_depth(text: str) -> tuple[int, int]:
    """Deepest bracket nesting of a JSON text and the offset where it is first reached."""
    best, at, depth = 0, 0, 0
    for m in re.finditer(r'"(?:[^"\\]|\\.)*"|[\[\]{}]', text):
        c = m.group()
        if c in "[{":
            depth += 1
            if depth > best:
                best, at = depth, m.start()
                if best > MAX_JSON_DEPTH:
                    break
        elif c in "]}":
            depth -= 1
    return best, at


def read_npz(path, error=FileFormatError, only: tuple | None = None) -> NpzContents:
    """Every ``.npy`` member of an NPZ archive (or those in ``only``), read without pickle.

    Raises
    ------
    error
        ``path: byte N: ...`` for the archive, ``path: key 'name' ...`` for a member.
    """
    path = os.fspath(path)
    try:
        f = open(path, "rb")
    except OSError as e:
        raise error(f"cannot read file: {e.strerror}", path) from None
    with f:
        size = os.fstat(f.fileno()).st_size
        try:
            archive = zipfile.ZipFile(f)
        except (zipfile.BadZipFile, OSError, EOFError, ValueError, OverflowError, NotImplementedError,
                struct.error) as e:
            raise error(_archive_problem(f, size, e), path) from None
        with archive:
            problem = _structure_problem(f, size, len(archive.infolist()))
            if problem:
                raise error(problem, path)
            arrays = {}
            for info in archive.infolist():
                if not info.filename.endswith(".npy"):
                    continue
                key = info.filename[:-4]
                if only is not None and key not in only:
                    continue
                raw = _member_bytes(archive, info, key, size, path, error)
                arrays[key] = _npy(raw, key, info.header_offset, path, error)
    return NpzContents(path, arrays, error)


def _end_record(f, size: int):
    """(offset, entries, central directory size, central directory offset) of the zip end record, or None."""
    tail = min(size, 22 + 65535)
    f.seek(size - tail)
    data = f.read(tail)
    i = data.rfind(_END)
    if i < 0 or len(data) - i < 22:
        return None
    count, cd_size, cd_offset = struct.unpack("<HLL", data[i + 10:i + 20])
    return size - tail + i, count, cd_size, cd_offset


def _central_walk(f, cd_offset: int, cd_size: int, comments: list | None = None):
    """Offsets of the central directory's entries and its first problem as ``(byte, text)``, or None.

    ``comments`` collects ``(offset, length)`` of entries with a comment (numpy writes none).
    """
    f.seek(cd_offset)
    cd = f.read(cd_size)
    entries, p = [], 0
    while p < len(cd):
        at = cd_offset + p
        if len(cd) - p < 46 or cd[p:p + 4] != b"PK\x01\x02":
            if entries:
                return entries, (entries[-1], f"the central directory entry there ends at byte {at}, where no "
                                              "entry starts (its lengths are wrong)")
            return entries, (at, "no central directory entry starts there")
        if cd[p + 6] > 63:
            return entries, (at, f"central directory entry needs zip version {cd[p + 6] / 10:.1f}")
        n, m, k = struct.unpack("<HHH", cd[p + 28:p + 34])
        extra, q = cd[p + 46 + n:p + 46 + n + m], 0
        while q + 4 <= len(extra):
            q += 4 + struct.unpack("<H", extra[q + 2:q + 4])[0]
        if q != len(extra):
            return entries, (at, "central directory entry with a damaged extra field")
        if k and comments is not None:
            comments.append((at, k))
        entries.append(at)
        p += 46 + n + m + k
    return entries, None


def _archive_problem(f, size: int, e: Exception) -> str:
    """Where the zip structure fails: its end record missing, or the central directory entry at fault."""
    end = _end_record(f, size)
    if end is None:
        return (f"byte {size}: not an NPZ (zip) archive: no end-of-archive record in its last "
                f"{min(size, 22 + 65535)} bytes (the file is cut short or is another kind of file)")
    at, _, cd_size, cd_offset = end
    if cd_offset + cd_size > at:
        return f"byte {at}: the zip end record points past itself (central directory at byte {cd_offset})"
    _, problem = _central_walk(f, cd_offset, cd_size)
    if problem is not None:
        return f"byte {problem[0]}: {problem[1]} ({e})"
    return f"byte {cd_offset}: damaged zip central directory ({e})"


def _structure_problem(f, size: int, n_entries: int) -> str | None:
    """What zipfile read past: an end record whose directory offset disagrees with where the directory is
    (zipfile takes the difference for data put before the archive, which an NPZ never has), or an entry
    whose lengths swallow the entries after it."""
    end = _end_record(f, size)
    if end is None:
        return None
    at, count, cd_size, cd_offset = end
    f.seek(max(at - 20, 0))
    zip64 = f.read(4) == b"PK\x06\x07"
    if not zip64 and at - cd_size != cd_offset:
        return (f"byte {at}: the zip end record puts the central directory of {cd_size} bytes at byte {cd_offset}, "
                f"but the directory ends where the end record starts (byte {at})")
    if count == n_entries:
        return None
    comments = []
    entries, problem = _central_walk(f, end[3], end[2], comments)
    if problem is not None:
        return f"byte {problem[0]}: {problem[1]}"
    if comments:
        at, k = comments[0]
        return (f"byte {at}: this central directory entry has a comment of {k} bytes that swallows "
                f"{count - len(entries)} of the {count} entries the end record at byte {end[0]} counts")
    last = entries[-1] if entries else end[3]
    return (f"byte {last}: the central directory holds {len(entries)} entries up to this one but the end record "
            f"at byte {end[0]} counts {end[1]} (this entry's lengths swallow the rest)")


def _member_bytes(archive, info, key: str, size: int, path: str, error) -> bytes:
    at = f"(zip entry at byte {info.header_offset})"
    if info.flag_bits & 0x1:
        raise error(f"key {key!r} {at} is encrypted", path)
    if info.compress_type not in (zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED):
        raise error(f"key {key!r} {at} uses zip compression method {info.compress_type} (numpy writes stored or "
                    "deflated entries)", path)
    if info.compress_size > size or not 0 <= info.header_offset <= size:
        raise error(f"key {key!r} {at} claims {info.compress_size} bytes in a file of {size}", path)
    stored = info.compress_type == zipfile.ZIP_STORED
    archive.fp.seek(info.header_offset)
    local = archive.fp.read(30)
    if len(local) < 30 or local[:4] != b"PK\x03\x04":
        raise error(f"key {key!r} {at}: no zip entry header there", path)
    name = archive.fp.read(struct.unpack("<H", local[26:28])[0])
    if name != info.orig_filename.encode("utf-8" if info.flag_bits & 0x800 else "cp437", "replace"):
        shown = name.decode("utf-8", "replace")
        local_key = shown[:-4] if shown.endswith(".npy") else shown
        raise error(f"key {local_key!r} {at}: the central directory names it {info.filename!r}", path)
    if (stored and info.file_size != info.compress_size) or info.file_size > _DEFLATE_RATIO * info.compress_size + 64:
        raise error(f"key {key!r} {at} claims {info.file_size} bytes from {info.compress_size} stored", path)
    try:
        with archive.open(info) as m:
            raw = m.read(info.file_size + 1)
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, OverflowError, NotImplementedError, struct.error,
            zlib.error) as e:
        raise error(f"key {key!r} {at} cannot be read: {e}", path) from None
    if len(raw) != info.file_size:
        raise error(f"key {key!r} {at} holds {len(raw)} bytes, not the {info.file_size} its entry says", path)
    return raw


def _npy(raw: bytes, key: str, offset: int, path: str, error) -> np.ndarray:
    """One ``.npy`` member, checked against its header before any allocation."""
    def fail(message):
        raise error(f"key {key!r} (zip entry at byte {offset}) {message}", path)

    if len(raw) < 10 or raw[:6] != b"\x93NUMPY":
        fail("is not a .npy array (no NUMPY magic)")
    major = raw[6]
    if major == 1:
        hlen, start = struct.unpack("<H", raw[8:10])[0], 10
    elif major in (2, 3) and len(raw) >= 12:
        hlen, start = struct.unpack("<I", raw[8:12])[0], 12
    else:
        fail(f"has .npy format version {major}.{raw[7]}, which numpy does not write")
    if hlen > MAX_HEADER or start + hlen > len(raw):
        fail(f"has a .npy header of {hlen} bytes in {len(raw)}")
    try:
        header = raw[start:start + hlen].decode("utf-8" if major == 3 else "latin1")
    except UnicodeDecodeError as e:
        fail(f"has a .npy header that is not text (byte {e.start})")
    if not re.fullmatch(r"[\w\s{}()\[\]':,.<>|=+-]*", header) or header.count("(") > 2 or header.count("[") > 0:
        fail(f"has a .npy header rtedit does not read: {header[:80]!r}")
    try:
        d = ast.literal_eval(header.strip())
    except (ValueError, SyntaxError, TypeError) as e:
        fail(f"has a .npy header that does not parse ({e})")
    if not isinstance(d, dict) or set(d) != {"descr", "fortran_order", "shape"}:
        fail(f"has a .npy header without exactly descr, fortran_order and shape: {header[:80]!r}")
    shape, fortran, descr = d["shape"], d["fortran_order"], d["descr"]
    if not (isinstance(shape, tuple) and all(_is_int(s) and s >= 0 for s in shape)) or not isinstance(fortran, bool):
        fail(f"has a .npy header with shape {shape!r} and fortran_order {fortran!r}")
    try:
        dtype = np.dtype(descr) if isinstance(descr, str) else None
    except (TypeError, ValueError):
        dtype = None
    if dtype is None or dtype.kind not in _DTYPE_KINDS or dtype.hasobject or dtype.itemsize == 0:
        fail(f"holds {descr!r} values: rtedit reads numbers and text (never pickled objects)")
    count = math.prod(shape)
    if count * dtype.itemsize != len(raw) - start - hlen:
        fail(f"says shape {shape} of {dtype} ({count * dtype.itemsize} bytes) but holds "
             f"{len(raw) - start - hlen} bytes")
    if count == 0:
        return np.zeros(shape, dtype)
    a = np.frombuffer(raw, dtype, count=count, offset=start + hlen)
    return a.reshape(shape, order="F" if fortran else "C").copy()


def write_npz_motion(motion: Motion, path, *, force: bool = False, inputs: tuple = ()) -> None:
    """Write a skeletal motion as NPZ with ``format = rtedit-motion/1`` (atomically)."""
    write_npz(path, {"format": np.array(MOTION_FORMAT), **pack("", motion)}, force=force, inputs=inputs)
