"""Marker and particle files: NPZ, C3D (through ezc3d) and TRC."""

from __future__ import annotations

import math
import os
import zipfile

import numpy as np

from rtedit.errors import PointFileError
from rtedit.motion.point_motion import PointMotion
from rtedit.io.safe_write import write_atomic

POINTS_FORMAT = "rtedit-points/1"


def read_npz_points(path: str) -> PointMotion:
    """Read an NPZ with ``positions`` (frames, points, 3) and ``fps``.

    Optional keys: ``names``, ``regions`` (a JSON object as a string),
    ``units``, ``kind``. Loaded with ``allow_pickle=False``.
    """
    import json
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as e:
        raise PointFileError(f"not a readable NPZ file ({e})", path) from None
    fmt = str(data["format"]) if "format" in data else POINTS_FORMAT
    if fmt != POINTS_FORMAT:
        raise PointFileError(f"NPZ holds {fmt!r}, not point data ({POINTS_FORMAT!r})", path)
    if "positions" not in data:
        raise PointFileError("NPZ has no 'positions' array (frames, points, 3)", path)
    pos = data["positions"]
    if pos.ndim != 3 or pos.shape[2] != 3 or not np.issubdtype(pos.dtype, np.number):
        raise PointFileError(f"'positions' must be numbers of shape (frames, points, 3), got {pos.shape}", path)
    if "fps" not in data:
        raise PointFileError("NPZ has no 'fps' (frames per second)", path)
    fps = float(data["fps"])
    if not (math.isfinite(fps) and fps > 0):
        raise PointFileError(f"'fps' must be positive, got {fps}", path)
    regions = {}
    if "regions" in data:
        try:
            regions = json.loads(str(data["regions"]))
        except ValueError as e:
            raise PointFileError(f"'regions' is not a JSON object: {e}", path) from None
    names = tuple(str(n) for n in data["names"]) if "names" in data else None
    try:
        return PointMotion(pos, fps, names, regions, str(data.get("units", "unknown")),
                           str(data.get("kind", "markers")))
    except ValueError as e:
        raise PointFileError(str(e), path) from None


def write_npz_points(points: PointMotion, path: str, *, force: bool = False, inputs: tuple = ()) -> None:
    """Write point data as NPZ with ``format = rtedit-points/1``."""
    import json

    def write(tmp: str):
        with open(tmp, "wb") as f:
            np.savez(f, format=np.array(POINTS_FORMAT), positions=points.positions,
                     fps=np.array(points.fps), names=np.array(points.names),
                     regions=np.array(json.dumps({k: list(v) for k, v in points.regions.items()})),
                     units=np.array(points.units), kind=np.array(points.kind))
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
    """Read a TRC marker file (tab-separated text, OpenSim / Motion Analysis style)."""
    try:
        with open(path, "r", encoding="utf-8", errors="strict") as f:
            lines = f.read().replace("\r\n", "\n").split("\n")
    except UnicodeDecodeError:
        raise PointFileError("bytes that are not text: this is not a TRC file", path, 1, 1) from None
    except OSError as e:
        raise PointFileError(f"cannot read file: {e.strerror}", path) from None
    if len(lines) < 5 or not lines[0].startswith("PathFileType"):
        raise PointFileError("expected 'PathFileType' on the first line of a TRC file", path, 1, 1)
    keys = lines[1].split("\t")
    vals = lines[2].split("\t")
    if len(keys) != len(vals):
        raise PointFileError(f"header names {len(keys)} fields but line 3 has {len(vals)} values", path, 3, 1)
    header = {k.strip(): v.strip() for k, v in zip(keys, vals)}
    try:
        fps = float(header.get("DataRate") or header["CameraRate"])
        n_markers = int(header["NumMarkers"])
        n_frames = int(header["NumFrames"])
    except (KeyError, ValueError) as e:
        raise PointFileError(f"TRC header lacks or garbles {e}", path, 3, 1) from None
    units = header.get("Units", "unknown")
    names = [n.strip() for n in lines[3].split("\t")[2:] if n.strip()]
    if len(names) != n_markers:
        raise PointFileError(f"NumMarkers says {n_markers} but line 4 names {len(names)} markers", path, 4, 1)
    rows = []
    first = 5 if lines[4].strip() == "" or lines[4].lstrip().startswith("X1") or "\tX1" in lines[4] else 4
    for i in range(first, len(lines)):
        if not lines[i].strip():
            continue
        fields = lines[i].split("\t")
        values = []
        col = 1
        for k, fstr in enumerate(fields[2: 2 + 3 * n_markers]):
            col = len("\t".join(fields[: 2 + k])) + 2
            if fstr.strip() == "":
                values.append(math.nan)
                continue
            try:
                v = float(fstr)
            except ValueError:
                raise PointFileError(f"expected a number, found {fstr!r}", path, i + 1, col) from None
            if math.isinf(v):
                raise PointFileError(f"coordinates must be finite, found {fstr!r}", path, i + 1, col)
            values.append(v)
        values += [math.nan] * (3 * n_markers - len(values))
        rows.append(values)
    if len(rows) != n_frames:
        raise PointFileError(f"NumFrames says {n_frames} but the file has {len(rows)} frame lines", path, 3, 1)
    pos = np.array(rows, dtype=np.float64).reshape(n_frames, n_markers, 3)
    return PointMotion(pos, fps, tuple(names), {}, units, "markers")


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
