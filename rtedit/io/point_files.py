"""Marker and particle files: NPZ, C3D (through ezc3d) and TRC, read and written."""

from __future__ import annotations

import math
import os

import numpy as np

from rtedit.errors import PointFileError
from rtedit.motion.point_motion import PointMotion
from rtedit.io.safe_write import write_atomic
from rtedit.io.file_bytes import read_bytes

POINTS_FORMAT = "rtedit-points/1"


OTHER_NPZ = {
    "rtedit-model/1": ": it is a decomposition (rtedit edit --model, rtedit render --components)",
    "rtedit-style/1": ": it is a learned style (rtedit transfer BASE --style-model)",
}
"""rtedit's other NPZ files, and where they are used instead."""


def read_npz_points(path: str) -> PointMotion:
    """Read an NPZ with ``positions`` (frames, points, 3) and ``fps``.

    Optional keys: ``names``, ``regions`` (a JSON object as a string),
    ``units``, ``kind``, ``ids``, ``alive``, ``attribute_names`` with
    ``attribute_values`` (particles). Read without pickle; every error names the key (or
    the byte of the zip archive) at fault.
    """
    from rtedit.io.npz_motion import points_from, read_npz
    z = read_npz(path, PointFileError)
    fmt = z.text("format") if "format" in z else POINTS_FORMAT
    if fmt != POINTS_FORMAT:
        z.fail("format", f"is {fmt[:40]!r}, not motion or point data ({POINTS_FORMAT!r})"
               + OTHER_NPZ.get(fmt, ""))
    z.read_as(POINTS_FORMAT)
    return points_from(z)


def write_npz_points(points: PointMotion, path: str, *, force: bool = False, inputs: tuple = ()) -> None:
    """Write point data as NPZ with ``format = rtedit-points/1`` (with ``ids``, and ``alive`` and the
    attributes where there are some: :func:`rtedit.io.npz_motion.point_extras`)."""
    import json

    from rtedit.io.npz_motion import point_extras

    def write(tmp: str):
        with open(tmp, "wb") as f:
            np.savez(f, format=np.array(POINTS_FORMAT), positions=points.positions,
                     fps=np.array(points.fps), names=np.array(points.names),
                     regions=np.array(json.dumps({k: list(v) for k, v in points.regions.items()})),
                     units=np.array(points.units), kind=np.array(points.kind), **point_extras("", points))
    write_atomic(path, write, force=force, inputs=inputs, suffix=".npz")


def read_c3d(path: str) -> PointMotion:
    """Read marker trajectories from a C3D file (ezc3d). Gaps become NaN.

    The header and parameter section are checked first
    (:func:`rtedit.io.c3d_check.check_c3d`), so that a damaged file is refused
    with the byte or header word at fault instead of crashing ezc3d or making
    it allocate far more than the file holds.
    """
    import ezc3d
    from rtedit.io.c3d_check import check_c3d
    path = os.fspath(path)
    layout = check_c3d(path)
    try:
        c = ezc3d.c3d(path)
    # What ezc3d can still raise once check_c3d has passed a file is its own
    # refusal of it, which SWIG maps from C++: std::ios_base::failure (a stream
    # error, a record not where the previous one said) -> OSError;
    # std::invalid_argument, std::out_of_range (a parameter of another type than
    # it expects) -> ValueError, which its Python wrapper also raises when a
    # parameter's values do not fill its dimensions; std::runtime_error and any
    # other std::exception (bad_alloc, length_error) -> RuntimeError.
    # MemoryError: numpy's arrays for a valid file larger than free memory.
    except (OSError, ValueError, RuntimeError) as e:
        raise PointFileError(f"not a readable C3D file ({str(e).strip() or type(e).__name__})", path) from None
    except MemoryError:
        raise PointFileError(f"not enough memory for {layout.n_frames} frames of {layout.n_points} points",
                             path) from None
    pts = np.asarray(c["data"]["points"], dtype=np.float64)  # (4, points, frames)
    if pts.shape[1:] != (layout.n_points, layout.n_frames):
        raise PointFileError(f"ezc3d read {pts.shape[2]} frames of {pts.shape[1]} points, but the header "
                             f"and parameters describe {layout.n_frames} frames of {layout.n_points}", path)
    params = c["parameters"]["POINT"]
    fps = float(np.ravel(params["RATE"]["value"])[0])
    labels, i = [], 1
    while ("LABELS" if i == 1 else f"LABELS{i}") in params:  # LABELS2... past 255 points
        labels += list(params["LABELS" if i == 1 else f"LABELS{i}"]["value"])
        i += 1
    names = tuple(str(n).strip() for n in labels)[: pts.shape[1]]
    unit_values = np.ravel(params["UNITS"]["value"]) if "UNITS" in params else []
    units = str(unit_values[0]).strip() if len(unit_values) else "unknown"
    pos = np.transpose(pts[:3], (2, 1, 0))
    meta = c["data"].get("meta_points", {})
    residuals = meta.get("residuals") if isinstance(meta, dict) else None
    if residuals is not None:
        gaps = np.transpose(np.asarray(residuals), (2, 1, 0))[..., 0] < 0
        pos[gaps] = np.nan
    bad = np.argwhere(np.isinf(pos))
    if len(bad):
        f, p, axis = (int(v) for v in bad[0])
        byte = layout.point_offset(f, p) + axis * (4 if layout.is_float else 2)
        raise PointFileError(f"byte {byte}: frame {f + 1}, point {names[p] if p < len(names) else p + 1}: "
                             f"coordinate {'xyz'[axis]} is {pos[f, p, axis]}; coordinates must be finite "
                             f"({len(bad)} are not)", path)
    try:
        return PointMotion(pos, fps, names, {}, units or "unknown", "markers")
    except ValueError as e:
        raise PointFileError(str(e), path) from None


def read_trc(path: str) -> PointMotion:
    """Read a TRC marker file (tab-separated text, OpenSim / Motion Analysis style).

    Every problem raises :class:`PointFileError` with ``path:line:col``.
    Empty coordinates are gaps (NaN); coordinates must be finite and within
    :data:`rtedit.io.bvh_reader.MAX_POSITION`.
    """
    from rtedit.io.bvh_reader import FPS_RANGE, MAX_POSITION
    data = read_bytes(path, PointFileError)
    lines = _text_lines(data, path, "TRC").split("\n")

    def fail(message, line, col=1):
        raise PointFileError(message, path, line, col)

    if not lines[0].startswith("PathFileType"):
        fail("expected 'PathFileType' on the first line of a TRC file", 1, 1)
    if len(lines) < 5:
        fail(f"the file ends on line {len(lines)}: a TRC file has five header lines", len(lines),
             len(lines[-1]) + 1)
    keys = [k.strip() for k in lines[1].split("\t")]
    vals = lines[2].split("\t")
    if len(keys) != len(vals):
        fail(f"line 2 names {len(keys)} header fields but line 3 has {len(vals)} values", 3,
             _col(vals, min(len(keys), len(vals))))
    header = {k: (v.strip(), _col(vals, i)) for i, (k, v) in enumerate(zip(keys, vals))}
    rate_key = "DataRate" if "DataRate" in header else "CameraRate"
    for key in (rate_key, "NumFrames", "NumMarkers"):
        if key not in header:
            fail(f"the TRC header has no {key!r} field", 2, 1)
    text, col = header[rate_key]
    try:
        fps = float(text)
    except ValueError:
        fail(f"{rate_key} must be a number, found {text[:40]!r}", 3, col)
    if not (math.isfinite(fps) and FPS_RANGE[0] <= fps <= FPS_RANGE[1]):
        fail(f"{rate_key} {text[:40]} is not a frame rate rtedit reads ({FPS_RANGE[0]:g} to {FPS_RANGE[1]:g} "
             "frames per second)", 3, col)
    counts = {}
    for key, least in (("NumFrames", 1), ("NumMarkers", 0)):
        text, col = header[key]
        if not text.isascii() or not text.isdigit() or len(text) > 12 or int(text) < least:
            fail(f"{key} must be a whole number >= {least}, found {text[:40]!r}", 3, col)
        counts[key] = int(text)
    n_frames, n_markers = counts["NumFrames"], counts["NumMarkers"]
    units = header.get("Units", ("unknown", 1))[0] or "unknown"
    name_fields = lines[3].split("\t")
    names = [n.strip() for n in name_fields[2:] if n.strip()]
    if len(names) != n_markers:
        extra = [i for i, n in enumerate(name_fields) if i >= 2 and n.strip()]
        col = _col(name_fields, extra[n_markers]) if len(names) > n_markers else len(lines[3]) + 1
        fail(f"NumMarkers says {n_markers} but line 4 names {len(names)} markers", 4, col)
    first = 5 if lines[4].strip() == "" or lines[4].lstrip().startswith("X1") or "\tX1" in lines[4] else 4
    rows = []
    width = 3 * n_markers
    for i in range(first, len(lines)):
        line = lines[i]
        if not line.strip():
            continue
        if len(rows) == n_frames:
            fail(f"NumFrames says {n_frames} but the file has more frame lines", i + 1, 1)
        fields = line.split("\t")
        values = []
        col = 1
        for k, field in enumerate(fields[: 2 + width]):
            if k >= 2 and not field.strip():
                values.append(math.nan)
            else:
                try:
                    v = float(field)
                except ValueError:
                    what = ("the frame number", "the time")[k] if k < 2 else "a coordinate"
                    fail(f"expected a number ({what}), found {field[:40]!r}", i + 1, col)
                gap = k >= 2 and math.isnan(v)
                if not (gap or abs(v) <= MAX_POSITION):
                    fail(f"{'a coordinate' if k >= 2 else ('the frame number', 'the time')[k]} must be finite "
                         f"and within {MAX_POSITION:g}, found {field[:40]!r}", i + 1, col)
                if k >= 2:
                    values.append(v)
            col += len(field) + 1
        values += [math.nan] * (width - len(values))
        rows.append(values)
    if len(rows) != n_frames:
        fail(f"NumFrames says {n_frames} but the file has {len(rows)} frame lines", 3, header["NumFrames"][1])
    pos = np.array(rows, dtype=np.float64).reshape(n_frames, n_markers, 3)
    return PointMotion(pos, fps, tuple(names), {}, units, "markers")


def _col(fields: list, index: int) -> int:
    """1-based column where tab-separated field ``index`` starts."""
    return sum(len(f) + 1 for f in fields[:index]) + 1


def _text_lines(data: bytes, path: str, what: str) -> str:
    """UTF-8 text with LF line ends, or :class:`PointFileError` at the line and column of the first bad byte."""
    bad = data.find(b"\x00")
    try:
        text = data.decode("utf-8") if bad < 0 else None
    except UnicodeDecodeError as e:
        bad = e.start
        text = None
    if text is None:
        line = data.count(b"\n", 0, bad) + 1
        col = bad - (data.rfind(b"\n", 0, bad) + 1) + 1
        kind = "a NUL byte" if data[bad] == 0 else "not UTF-8"
        raise PointFileError(f"bytes that are not text ({kind}): this is not a {what} file", path, line, col)
    return text.replace("\r\n", "\n")


def write_trc(points: PointMotion, path: str, *, force: bool = False, inputs: tuple = ()) -> None:
    """Write point data as a TRC file."""
    name = os.path.basename(str(path))
    head = [f"PathFileType\t4\t(X/Y/Z)\t{name}",
            "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames",
            f"{points.fps:g}\t{points.fps:g}\t{points.n_frames}\t{points.n_points}\t{points.units}\t"
            f"{points.fps:g}\t1\t{points.n_frames}",
            "Frame#\tTime\t" + "\t\t\t".join(points.names) + "\t\t",
            "\t\t" + "\t".join(f"X{i + 1}\tY{i + 1}\tZ{i + 1}" for i in range(points.n_points)),
            ""]
    body = []
    for f in range(points.n_frames):
        coords = "\t".join("" if not np.isfinite(v) else f"{v:.6f}" for v in points.positions[f].reshape(-1))
        body.append(f"{f + 1}\t{f / points.fps:.6f}\t{coords}")
    from rtedit.io.safe_write import write_text
    write_text(path, "\n".join(head + body) + "\n", force=force, inputs=inputs)


def write_c3d(points: PointMotion, path: str, *, force: bool = False, inputs: tuple = ()) -> None:
    """Write marker trajectories as a C3D file (through ezc3d), as :func:`read_c3d` reads them.

    Coordinates are stored as 32-bit floats (``POINT:SCALE`` -1) in the
    points' own unit (``POINT:UNITS``, left empty when it is ``"unknown"``),
    at ``POINT:RATE`` = the frame rate. Gaps (NaN) stay
    NaN, which ezc3d and :func:`read_c3d` read back as gaps.
    """
    import ezc3d
    if points.n_points > 65535:
        raise PointFileError(f"C3D holds at most 65535 points, not {points.n_points}", str(path))
    c = ezc3d.c3d()
    params = c["parameters"]["POINT"]
    params["RATE"]["value"] = [float(points.fps)]
    params["LABELS"]["value"] = list(points.names)
    if points.units != "unknown":
        params["UNITS"]["value"] = [points.units]
    data = np.ones((4, points.n_points, points.n_frames))
    data[:3] = np.transpose(points.positions, (2, 1, 0))
    c["data"]["points"] = data

    def write(tmp: str):
        c.write(tmp)
    write_atomic(path, write, force=force, inputs=inputs, suffix=".c3d")
