"""OpenFace 2.x landmark tracks (the CSV of ``FeatureExtraction``) as 68 markers.

The file is comma-separated with one header line; OpenFace writes names and
values with a space after each comma (``frame, face_id, timestamp, ...``),
which is accepted, as is a file without. rtedit reads:

- ``frame``, ``timestamp`` (s) and ``success`` (1 where the face was
  tracked, 0 where not); ``face_id`` when present (one face only); the
  frame rate from the timestamps' span (OpenFace rounds them to the
  millisecond), taken as the video rate it is within 1 % of;
- the 3-D landmarks ``X_0..X_67``, ``Y_0..Y_67``, ``Z_0..Z_67``, in mm in
  camera coordinates (x right, y down, z away from the camera), the 68
  Multi-PIE landmarks (0-16 jaw line, 17-26 brows, 27-35 nose, 36-47 eyes,
  48-59 outer lip line, 60-67 inner).

They become a :class:`~rtedit.motion.point_motion.PointMotion` of 68 markers
in cm with Y up and the face looking along +Z (as the built-in face):
``(x, y, z) -> (x, -y, -z) / 10``, a half turn about X. The head pose
columns (``pose_Tx .. pose_Rz``) are not needed: the 3-D landmarks already
carry the head's motion.

Frames with ``success`` 0 are gaps. A gap of at most ``max_gap`` seconds
(default 0.25 s) is filled, linearly between the frames either side (held
from the nearest tracked frame at the start or end of the take), and a
:class:`GapFilledWarning` names the frames; a longer gap is refused with a
:class:`rtedit.errors.PointFileError` that names its frames and lines.
"""

from __future__ import annotations

import math
import os
import warnings

import numpy as np

from rtedit.errors import PointFileError
from rtedit.motion.point_motion import PointMotion
from rtedit.io.file_bytes import read_bytes

N_LANDMARKS = 68
LANDMARK_NAMES = tuple(f"LM{i:02d}" for i in range(N_LANDMARKS))
LANDMARK_REGIONS = {
    "jaw": tuple(range(0, 17)),
    "brows": tuple(range(17, 27)),
    "nose": tuple(range(27, 36)),
    "eyelids": tuple(range(36, 48)),
    "mouth": tuple(range(48, 68)),
    "upper_lip": (49, 50, 51, 52, 53, 61, 62, 63),
    "lower_lip": (55, 56, 57, 58, 59, 65, 66, 67),
    "stable": (27, 28, 29, 30, 39, 42),  # nose bridge and inner eye corners
}
MAX_GAP = 0.25  # s
VIDEO_RATES = (23.976, 24.0, 25.0, 29.97, 30.0, 50.0, 59.94, 60.0, 100.0, 120.0)
REQUIRED = ("frame", "timestamp", "success")


class GapFilledWarning(UserWarning):
    """Frames where OpenFace lost the face were filled by interpolation."""


def is_openface_csv(path: str | os.PathLike) -> bool:
    """Whether the file's first line is an OpenFace header with 3-D landmarks."""
    try:
        with open(path, "rb") as f:
            head = f.readline(1 << 16).decode("utf-8", "replace")
    except OSError:
        return False
    names = {n.strip() for n in head.split(",")}
    return {"frame", "success", "X_0", "Z_67"} <= names


def _frames_text(frames) -> str:
    frames = list(frames)
    runs, start = [], frames[0]
    for a, b in zip(frames, frames[1:] + [None]):
        if b != a + 1:
            runs.append(f"{start}" if start == a else f"{start}-{a}")
            if b is not None:
                start = b
    return ", ".join(runs)


def read_openface_csv(path: str | os.PathLike, *, max_gap: float = MAX_GAP) -> PointMotion:
    """Read an OpenFace 2.x CSV as 68 markers (see the module text).

    Parameters
    ----------
    max_gap : float
        Longest run of untracked frames, in seconds, that is filled.
    """
    from rtedit.io.bvh_reader import FPS_RANGE
    from rtedit.io.point_files import _text_lines
    path = os.fspath(path)
    data = read_bytes(path, PointFileError)
    lines = _text_lines(data, path, "OpenFace CSV").split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    if not lines or not lines[0].strip():
        raise PointFileError("empty file: an OpenFace CSV starts with a header line", path, 1, 1)

    header = lines[0].split(",")
    cols, starts, at = {}, [], 1
    for i, raw in enumerate(header):
        starts.append(at + len(raw) - len(raw.lstrip()))
        at += len(raw) + 1
        name = raw.strip()
        if name in cols:
            raise PointFileError(f"column {name!r} appears twice in the header", path, 1, starts[-1])
        cols[name] = i
    landmark_cols = [f"{axis}_{k}" for axis in "XYZ" for k in range(N_LANDMARKS)]
    missing = [c for c in REQUIRED + tuple(landmark_cols) if c not in cols]
    if missing:
        what = ", ".join(missing[:6]) + (f" and {len(missing) - 6} more" if len(missing) > 6 else "")
        hint = " (2-D landmarks x_/y_ only: run FeatureExtraction with -3Dfp)" if "x_0" in cols else ""
        raise PointFileError(f"not an OpenFace CSV with 3-D landmarks: the header has no {what}{hint}", path, 1, 1)
    wanted = [cols["frame"], cols["timestamp"], cols["success"]] + [cols[c] for c in landmark_cols]
    face_col = cols.get("face_id")

    rows, line_numbers, faces = [], [], set()
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        fields = line.split(",")
        if len(fields) != len(header):
            col = len(line) + 1 if len(fields) < len(header) else sum(len(f) + 1 for f in fields[:len(header)]) + 1
            raise PointFileError(f"{len(fields)} values for the header's {len(header)} columns", path, number, col)
        values = []
        for i in wanted:
            text = fields[i].strip()
            try:
                value = float(text)
            except ValueError:
                col = sum(len(f) + 1 for f in fields[:i]) + 1 + len(fields[i]) - len(fields[i].lstrip())
                raise PointFileError(f"column {header[i].strip()!r}: expected a number, found {text[:40]!r}", path,
                                     number, col) from None
            values.append(value)
        if face_col is not None:
            faces.add(fields[face_col].strip())
        rows.append(values)
        line_numbers.append(number)
    if not rows:
        raise PointFileError("the header has no rows of data after it", path, 1, len(lines[0]) + 1)
    if len(faces) > 1:
        raise PointFileError(f"the track holds several faces (face_id {', '.join(sorted(faces)[:5])}); rtedit "
                             "reads one face: split the file by face_id", path, 1, starts[face_col])
    table = np.array(rows, dtype=np.float64)
    frames, times, success = table[:, 0], table[:, 1], table[:, 2]
    lm = table[:, 3:].reshape(len(table), 3, N_LANDMARKS).transpose(0, 2, 1)  # (frames, 68, xyz)

    for k in range(1, len(frames)):
        if frames[k] != frames[k - 1] + 1:
            raise PointFileError(f"frame {frames[k]:g} follows frame {frames[k - 1]:g}: frames must count up by "
                                 "one", path, line_numbers[k], starts[cols["frame"]])
        if not times[k] > times[k - 1]:
            raise PointFileError(f"timestamp {times[k]:g} s does not come after {times[k - 1]:g} s", path,
                                 line_numbers[k], starts[cols["timestamp"]])
    # OpenFace writes timestamps to the millisecond, so the rate comes from the whole span, and a rate
    # within 1 % of a video rate is taken to be that rate.
    fps = (len(times) - 1) / float(times[-1] - times[0]) if len(times) > 1 else 30.0
    near = min(VIDEO_RATES, key=lambda r: abs(r - fps))
    if abs(near - fps) <= 0.01 * near:
        fps = near
    if not (math.isfinite(fps) and FPS_RANGE[0] <= fps <= FPS_RANGE[1]):
        raise PointFileError(f"the timestamps give {fps:g} frames per second, outside {FPS_RANGE[0]:g} to "
                             f"{FPS_RANGE[1]:g}", path, line_numbers[0], starts[cols["timestamp"]])

    tracked = (success != 0) & np.isfinite(lm).all(axis=(1, 2))
    if not tracked.any():
        raise PointFileError("OpenFace tracked the face in no frame (success is 0 throughout)", path,
                             line_numbers[0], starts[cols["success"]])
    longest = max(1, int(math.floor(max_gap * fps + 1e-9)))
    gaps, k = [], 0
    while k < len(tracked):
        if tracked[k]:
            k += 1
            continue
        end = k
        while end + 1 < len(tracked) and not tracked[end + 1]:
            end += 1
        gaps.append((k, end))
        k = end + 1
    too_long = [(a, b) for a, b in gaps if b - a + 1 > longest]
    if too_long:
        a, b = too_long[0]
        more = f" (and {len(too_long) - 1} more such gaps)" if len(too_long) > 1 else ""
        raise PointFileError(f"frames {frames[a]:g}-{frames[b]:g} (lines {line_numbers[a]}-{line_numbers[b]}): the "
                             f"face was lost for {b - a + 1} frames ({(b - a + 1) / fps:.2f} s), longer than the "
                             f"{max_gap:g} s rtedit fills{more}; cut the take there or pass a larger max_gap", path,
                             line_numbers[a], starts[cols["success"]])
    pos = lm.copy()
    filled = []
    for a, b in gaps:
        before, after = a - 1, b + 1
        if before < 0:
            pos[a:b + 1] = pos[after]
        elif after >= len(pos):
            pos[a:b + 1] = pos[before]
        else:
            s = (np.arange(a, b + 1) - before) / (after - before)
            pos[a:b + 1] = (1 - s)[:, None, None] * pos[before] + s[:, None, None] * pos[after]
        filled += [int(f) for f in frames[a:b + 1]]
    if filled:
        warnings.warn(GapFilledWarning(f"{path}: frames {_frames_text(filled)} (success 0) filled by linear "
                                       "interpolation from the tracked frames either side"), stacklevel=2)
    pos = pos * np.array([1.0, -1.0, -1.0]) / 10.0
    return PointMotion(pos, fps, LANDMARK_NAMES, LANDMARK_REGIONS, "cm", "markers")
