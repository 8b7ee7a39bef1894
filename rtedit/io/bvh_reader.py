"""Reading BVH files.

Accepts LF and CRLF line endings, tabs or spaces, any rotation order per
joint, joints with any subset of position and rotation channels anywhere in
the hierarchy, End Sites, and numbers such as ``.0083333`` or ``-0``.
Every problem raises :class:`BVHParseError` with ``path:line:col``.

Position channels replace the joint's rest offset (an axis without a
channel is 0), as Blender's importer reads them.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass

import numpy as np

from rtedit.errors import BVHParseError
from rtedit.motion.channels import motion_from_channels
from rtedit.motion.kinematics import height, positions
from rtedit.motion.motion import Motion
from rtedit.motion.skeleton import POSITION_CHANNELS, ROTATION_CHANNELS, Skeleton
from rtedit.motion.units import UNKNOWN, guess_units
from rtedit.io.file_bytes import read_bytes

_CHANNEL_NAMES = {c.lower(): c for c in POSITION_CHANNELS + ROTATION_CHANNELS}
_TOKEN = re.compile(r"\S+")
# A number as numpy's text parser reads it; Python's float() also takes "1_000" and non-ASCII digits.
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?(?:nan|inf|infinity)", re.ASCII | re.I)
MAX_JOINTS = 10_000                 # joints and End Sites; a real skeleton has well under 1,000
FPS_RANGE = (1e-3, 1e5)             # frame rates rtedit reads (a frame every 1000 s to 100,000 a second)
CHARS_PER_CHANNEL = 64              # a motion line longer than this per channel cannot hold its numbers
MAX_POSITION = 1e12                 # file units; beyond this, variances and distances overflow downstream


@dataclass(frozen=True)
class BVHFile:
    """What a BVH file says, before sampling into a :class:`Motion`.

    Parameters
    ----------
    skeleton : Skeleton
    channel_values : ndarray of shape (n_frames, n_channels)
        The motion lines as written (degrees and file units).
    frame_time : float
        Seconds per frame as written.
    frame_time_text : str
        The frame time exactly as written, so a rewrite keeps it.
    first_motion_line : int
        1-based line number of frame 0 (for messages about a frame).
    """

    skeleton: Skeleton
    channel_values: np.ndarray
    frame_time: float
    frame_time_text: str
    first_motion_line: int = 1


class _Tokens:
    """Whitespace-separated tokens with their 1-based line and column."""

    def __init__(self, lines: list[str], path: str, start_line: int = 0):
        self.path = path
        self.items: list[tuple[str, int, int]] = []
        for i in range(start_line, len(lines)):
            for m in _TOKEN.finditer(lines[i]):
                self.items.append((m.group(), i + 1, m.start() + 1))
        self.pos = 0
        last_line = len(lines)
        self.eof = ("<end of file>", max(last_line, 1), len(lines[-1]) + 1 if lines else 1)

    def peek(self) -> tuple[str, int, int]:
        return self.items[self.pos] if self.pos < len(self.items) else self.eof

    def next(self) -> tuple[str, int, int]:
        tok = self.peek()
        self.pos += 1
        return tok

    def fail(self, message: str, tok: tuple[str, int, int]):
        raise BVHParseError(message, self.path, tok[1], tok[2])

    def expect(self, *words: str) -> tuple[str, int, int]:
        tok = self.next()
        if tok[0] not in words:
            wanted = " or ".join(repr(w) for w in words)
            self.fail(f"expected {wanted}, found {_shown(tok[0])}", tok)
        return tok

    def number(self, what: str) -> float:
        tok = self.next()
        if not _NUMBER.fullmatch(tok[0]):
            self.fail(f"expected a number ({what}), found {_shown(tok[0])}", tok)
        value = float(tok[0])
        if not math.isfinite(value):
            self.fail(f"{what} must be a finite number, found {tok[0]!r}", tok)
        return value

    def integer(self, what: str) -> int:
        tok = self.next()
        if not re.fullmatch(r"[+]?\d+", tok[0]):
            self.fail(f"expected a whole number ({what}), found {_shown(tok[0])}", tok)
        return int(tok[0])


def _shown(token: str) -> str:
    return token if token == "<end of file>" else repr(token)


def _decode(data: bytes, path: str) -> str:
    nul = data.find(b"\x00")
    if nul >= 0:
        line = data.count(b"\n", 0, nul) + 1
        col = nul - (data.rfind(b"\n", 0, nul) + 1) + 1
        raise BVHParseError("binary data (a NUL byte): this is not a BVH text file", path, line, col)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        col = e.start - (data.rfind(b"\n", 0, e.start) + 1) + 1
        raise BVHParseError("bytes that are not text (not UTF-8): this is not a BVH text file",
                            path, line, col) from None


def _parse_hierarchy(tokens: _Tokens):
    names: list[str] = []
    parents: list[int] = []
    offsets: list[tuple[float, float, float]] = []
    channels: list[tuple[str, ...]] = []
    end_sites: list[bool] = []

    tokens.expect("HIERARCHY")
    tokens.expect("ROOT")
    stack: list[tuple[int, bool]] = []  # (joint index, is end site)
    taken: set[str] = set()

    def joint_body(name_tok, parent: int, end_site: bool):
        name = name_tok[0]
        if len(names) >= MAX_JOINTS:
            tokens.fail(f"more than {MAX_JOINTS} joints: not a skeleton rtedit can edit", name_tok)
        if not end_site and name in taken:
            tokens.fail(f"joint name {name!r} appears twice", name_tok)
        if end_site:
            base = f"{names[parent]}_End"
            name, k = base, 2
            while name in taken:
                name, k = f"{base}{k}", k + 1
        index = len(names)
        taken.add(name)
        names.append(name)
        parents.append(parent)
        end_sites.append(end_site)
        tokens.expect("{")
        tokens.expect("OFFSET")
        offsets.append(tuple(tokens.number(f"OFFSET {axis}") for axis in "xyz"))
        chans: tuple[str, ...] = ()
        if not end_site:
            tokens.expect("CHANNELS")
            count_tok = tokens.peek()
            count = tokens.integer("channel count")
            if count > 6:
                tokens.fail(f"a joint has at most 6 channels, found {count}", count_tok)
            got = []
            for _ in range(count):
                tok = tokens.next()
                canon = _CHANNEL_NAMES.get(tok[0].lower())
                if canon is None:
                    tokens.fail(f"expected a channel name (Xposition ... Zrotation; "
                                f"CHANNELS says {count}), found {_shown(tok[0])}", tok)
                if canon in got:
                    tokens.fail(f"channel {canon} listed twice", tok)
                got.append(canon)
            chans = tuple(got)
        channels.append(chans)
        return index

    name_tok = tokens.next()
    if name_tok[0] in ("{", "<end of file>"):
        tokens.fail(f"expected the root joint's name, found {_shown(name_tok[0])}", name_tok)
    stack.append((joint_body(name_tok, -1, False), False))
    while stack:
        current, is_end = stack[-1]
        tok = tokens.peek()
        if tok[0] == "}":
            tokens.next()
            stack.pop()
            continue
        if is_end:
            tokens.fail(f"expected '}}' to close the End Site, found {_shown(tok[0])}", tok)
        if tok[0] == "JOINT":
            tokens.next()
            name_tok = tokens.next()
            if name_tok[0] in ("{", "}", "<end of file>"):
                tokens.fail(f"expected a joint name after JOINT, found {_shown(name_tok[0])}", name_tok)
            stack.append((joint_body(name_tok, current, False), False))
        elif tok[0] == "End":
            tokens.next()
            site = tokens.next()
            if site[0] != "Site":
                tokens.fail(f"expected 'Site' after 'End', found {_shown(site[0])}", site)
            stack.append((joint_body(site, current, True), True))
        elif tok[0] == "ROOT":
            tokens.fail("a second ROOT: rtedit reads files with one character only", tok)
        else:
            tokens.fail(f"expected 'JOINT', 'End Site' or '}}', found {_shown(tok[0])}", tok)

    return Skeleton(tuple(names), np.array(parents), np.array(offsets), tuple(channels), tuple(end_sites))


def _numbers(lines: list[str], n_channels: int) -> np.ndarray | None:
    """The motion lines as an array, or ``None`` when any line is not ``n_channels`` numbers.

    numpy's C text parser also checks that every line has as many numbers as
    the first; the slow path then says which line is wrong.
    """
    try:
        values = np.loadtxt(lines, dtype=np.float64, comments=None, ndmin=2)
    except ValueError:
        return None
    if values.shape != (len(lines), n_channels) or not np.all(np.isfinite(values)):
        return None
    return values


def _motion_error(lines: list[str], first: int, n_frames: int, n_channels: int, path: str):
    """Locate the first bad motion line (slow path, only on failure)."""
    for i in range(first, first + n_frames):
        line = lines[i] if i < len(lines) else ""
        found = list(_TOKEN.finditer(line))
        for k, m in enumerate(found[:n_channels]):
            if not _NUMBER.fullmatch(m.group()):
                raise BVHParseError(f"expected a number (channel {k + 1} of {n_channels}), "
                                    f"found {m.group()[:40]!r}", path, i + 1, m.start() + 1)
            v = float(m.group())
            if not math.isfinite(v):
                raise BVHParseError(f"channel {k + 1} of {n_channels} must be a finite number, "
                                    f"found {m.group()!r}", path, i + 1, m.start() + 1)
        if len(found) < n_channels:
            raise BVHParseError(f"frame {i - first} has {len(found)} numbers, expected {n_channels} "
                                "(one per channel)", path, i + 1, len(line.rstrip()) + 1)
        if len(found) > n_channels:
            m = found[n_channels]
            raise BVHParseError(f"frame {i - first} has {len(found)} numbers, expected {n_channels} "
                                "(one per channel)", path, i + 1, m.start() + 1)
    for i in range(first, first + n_frames):   # every token looked like a number; find the line numpy refused
        try:
            np.loadtxt([lines[i]], dtype=np.float64, comments=None, ndmin=2)
        except ValueError as e:
            raise BVHParseError(f"motion data could not be read ({e})", path, i + 1, 1) from None
    raise BVHParseError("motion data could not be read", path, first + 1, 1)


def parse_bvh(text: str, path: str = "<string>") -> BVHFile:
    """Parse BVH text.

    Raises
    ------
    BVHParseError
        With the line and column of the first problem.
    """
    if not text.strip():
        raise BVHParseError("empty file, expected 'HIERARCHY'", path, 1, 1)
    if "\r" in text:
        text = text.replace("\r\n", "\n").replace("\r", "\n")
    lines = text.split("\n")
    motion_line = next((i for i, ln in enumerate(lines) if ln.strip() == "MOTION"), None)
    head = lines if motion_line is None else lines[:motion_line]
    tokens = _Tokens(head, path)
    skeleton = _parse_hierarchy(tokens)
    rest = tokens.peek()
    if rest[0] != "<end of file>":
        tokens.fail(f"expected 'MOTION' after the hierarchy, found {_shown(rest[0])}", rest)
    if motion_line is None:
        end = tokens.eof
        raise BVHParseError("missing 'MOTION' section after the hierarchy", path, end[1], end[2])

    header = _Tokens(lines[: motion_line + 3], path, start_line=motion_line + 1)
    header.expect("Frames:")
    count_tok = header.peek()
    n_frames = header.integer("frame count")
    if n_frames == 0:
        header.fail("'Frames: 0': a motion needs at least one frame", count_tok)
    ft = header.peek()
    if ft[0] != "Frame":
        header.fail(f"expected 'Frame Time:', found {_shown(ft[0])}", ft)
    header.next()
    header.expect("Time:")
    ft_tok = header.peek()
    frame_time = header.number("frame time")
    if frame_time <= 0:
        header.fail(f"frame time must be positive, found {ft_tok[0]!r}", ft_tok)
    if not FPS_RANGE[0] <= 1.0 / frame_time <= FPS_RANGE[1]:
        header.fail(f"frame time {ft_tok[0]} s is {1.0 / frame_time:.3g} frames per second; rtedit reads "
                    f"{FPS_RANGE[0]:g} to {FPS_RANGE[1]:g}", ft_tok)
    extra = header.peek()
    if extra[0] != "<end of file>":
        header.fail(f"unexpected {extra[0]!r} after the frame time", extra)

    first = motion_line + 3
    body = lines[first:]
    while body and not body[-1].strip():
        body.pop()
    n_channels = skeleton.n_channels
    if len(body) != n_frames:
        where = first + min(len(body), n_frames)
        raise BVHParseError(f"'Frames: {n_frames}' but the file has {len(body)} motion lines",
                            path, motion_line + 2 if len(body) < n_frames else where + 1, 1)
    longest = CHARS_PER_CHANNEL * n_channels + CHARS_PER_CHANNEL
    for i, line in enumerate(body):
        if len(line) > longest:
            raise BVHParseError(f"motion line of {len(line)} characters: {n_channels} channel values cannot be "
                                f"that long", path, first + i + 1, longest + 1)
    values = _numbers(body, n_channels) if n_channels else np.zeros((n_frames, 0))
    if values is None or (n_channels == 0 and any(b.strip() for b in body)):
        _motion_error(lines, first, n_frames, n_channels, path)
    return BVHFile(skeleton, values, frame_time, ft_tok[0], first + 1)


def _fps_from_frame_time(frame_time: float) -> float:
    """Frames per second, snapped to a whole rate when the file rounded it (.0083333 -> 120)."""
    fps = 1.0 / frame_time
    whole = round(fps)
    return float(whole) if whole > 0 and abs(fps - whole) < 1e-3 * whole else fps


def read_bvh_file(path: str | os.PathLike) -> BVHFile:
    """Read a BVH file into a :class:`BVHFile` (channels as written)."""
    path = os.fspath(path)
    data = read_bytes(path, BVHParseError)
    text = _decode(data, path)
    del data
    return parse_bvh(text, path)


def read_bvh(path: str | os.PathLike) -> Motion:
    """Read a BVH file into a :class:`Motion` whose forward kinematics are finite."""
    bvh = read_bvh_file(path)
    motion = motion_from_channels(bvh.skeleton, bvh.channel_values, _fps_from_frame_time(bvh.frame_time),
                                  bvh.frame_time_text)
    _check_finite(motion, bvh, path)
    return with_guessed_units(motion)


def with_guessed_units(motion: Motion) -> Motion:
    """``motion`` with the unit its body's height suggests (:func:`~rtedit.motion.units.guess_units`)
    when it states none."""
    if motion.units != UNKNOWN:
        return motion
    return motion.replace(units=guess_units(height(motion)))


def _check_finite(motion: Motion, bvh: BVHFile, path: str) -> None:
    """Offsets and position channels that put a joint absurdly far away (or at infinity) are an error.

    Rotations keep lengths, so a joint is never farther from the origin than
    the lengths of its chain's translations added up; forward kinematics
    runs only when that bound is too large (for the message).
    """
    with np.errstate(over="ignore", invalid="ignore"):
        reach = np.sqrt(np.max(np.sum(np.square(motion.translations), axis=-1), axis=0)).tolist()
    bound = [0.0] * len(reach)
    for j, parent in enumerate(motion.skeleton.parents.tolist()):
        bound[j] = reach[j] + (bound[parent] if parent >= 0 else 0.0)
    if np.all(np.array(bound) <= MAX_POSITION):
        return
    with np.errstate(over="ignore", invalid="ignore"):
        p = positions(motion)
        bad = ~(np.abs(p) <= MAX_POSITION).all(axis=-1)
    if not bad.any():
        return
    frame, joint = (int(i[0]) for i in np.nonzero(bad))
    raise BVHParseError(f"joint {motion.skeleton.names[joint]!r} is {np.max(np.abs(p[frame, joint])):.3g} units "
                        f"from the origin in frame {frame} (OFFSET or position values too large; rtedit reads "
                        f"positions up to {MAX_POSITION:g})", path, bvh.first_motion_line + frame, 1)
