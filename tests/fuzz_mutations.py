"""Seeded mutations of every file rtedit reads, and the rules a reader must keep on them.

Shared by ``tests/test_fuzz_readers.py`` (a fixed number of cases per format,
inside the suite) and ``benchmarks/stress_readers.py`` (10,000 per format).
A case is ``(format, seed, index)``: the same triple always gives the same
bytes, so any failure can be replayed alone::

    python tests/fuzz_mutations.py show bvh --seed 0 --index 17     # what case 17 is
    python tests/fuzz_mutations.py worker c3d --seed 0 --start 0 --count 200

The worker reads cases in its own process and prints one JSON line per case
(C3D goes through native code, whose crash must fail a test, not kill pytest).

The rules (:func:`run_case`):

* only :class:`rtedit.errors.RteditError` subclasses may come out;
* a typed error names the real place of the fault: ``path:line:col: `` for
  text formats (BVH, TRC, project JSON) with the line at or after the mutated
  line, or on a line the mutation's kind may be reported at (the ``Frames:``
  line, the TRC header's counts, an enclosing JSON object); for binary
  formats (NPZ, model NPZ, C3D) a byte offset or a key / field, which for NPZ
  must be the mutated key or the zip record holding the mutated byte;
* an accepted file gives finite forward kinematics (a Motion), finite-or-NaN
  positions (a PointMotion), a model whose embedded motions and
  reconstruction are finite, or a project that writes back as strict JSON;
* reading a case takes at most :data:`SLOW_SECONDS` (the checks above are
  not counted) and raises the process's peak memory by at most
  :data:`MEMORY_JUMP_MB`.
"""

from __future__ import annotations

import bisect
import io
import json
import math
import os
import re
import resource
import struct
import sys
import time
import traceback
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

FORMATS = ("bvh", "trc", "c3d", "npz_points", "npz_motion", "model", "project")
TEXT_FORMATS = ("bvh", "trc", "project")
SUFFIX = {"bvh": ".bvh", "trc": ".trc", "c3d": ".c3d", "npz_points": ".npz", "npz_motion": ".npz",
          "model": ".npz", "project": ".json"}
SLOW_SECONDS = 2.0
HANG_SECONDS = 30.0        # a worker gives up on a case after this long
MEMORY_JUMP_MB = 1000.0
BVH_CLIPS = ("cmu/35_01.bvh", "xia/neutral_01_000.bvh", "bandai/dataset-1_walk_normal_001.bvh",
             "cmu/139_33_first600.bvh")
BVH_FRAMES = 200

# Replacements for a number: the list and the odd spellings Python's float() takes.
SPECIAL_NUMBERS = (b"nan", b"NaN", b"-nan", b"inf", b"-inf", b"Infinity", b"1e308", b"-1e308", b"1e309",
                   b"5e-324", b"-5e-324", b"1e-400", b"-0", b"-0.0", b"0", b"99999999999999999999",
                   b"18446744073709551617", b"-9223372036854775809", b"1" + b"0" * 400, b"9" * 5000,
                   b"1_000", "\u0661\u0662".encode(), b"0x1p3", b"+.5", b"1e", b"--1", b".")
JSON_VALUES = (b"NaN", b"Infinity", b"-Infinity", b"1e308", b"1e309", b"-1e400", b"5e-324", b"-0", b"0",
               b"-1", b"99999999999999999999", b"1" + b"0" * 400, b"9" * 5000, b"1.5", b"true", b"false",
               b"null", b'""', b'"x"', b'"\\udcff"', b'"\\u0000"', b"[]", b"{}", b"[1, 2]", b"[0, -1]",
               b'{"a": 1}', b"[null]", b'"auto"')
BAD_NAMES = (b"\xff\xfe", b"Hu\xe9fte", b"Hips\xc3", b"\xed\xa0\x80", b"\xc0\xaf", b"\x80")
GOOD_NAMES = ("H\u00fcfte", "\u8170", "\U0001f9b4bone")
NESTING = (30, 300, 3000, 12000)

_NUM = re.compile(rb"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


# ----------------------------------------------------------------------------------------------- cases


@dataclass
class Case:
    """One mutated file and where its fault may be reported.

    Attributes
    ----------
    windows : list of (lo, hi)
        Text formats: 1-based line ranges an error may point at (``hi`` None:
        any later line).
    also : set of int
        Other lines it may point at (count lines, enclosing JSON objects).
    keys : set of str
        Binary formats: keys (NPZ members) the message may name.
    offsets : set of int
        Binary formats: byte offsets the message may name.
    """

    fmt: str
    index: int
    description: str
    data: bytes
    windows: list = field(default_factory=list)
    also: set = field(default_factory=set)
    keys: set = field(default_factory=set)
    offsets: set = field(default_factory=set)

    @property
    def suffix(self) -> str:
        return SUFFIX[self.fmt]


class TextBase:
    """A text file to mutate, with its lines and tokens indexed once."""

    def __init__(self, fmt: str, name: str, data: bytes):
        self.fmt, self.name, self.data = fmt, name, data
        self.starts = [0] + [m.end() for m in re.finditer(b"\n", data)]
        self.tokens = [(m.start(), m.end()) for m in re.finditer(rb"[^ \t\r\n]+", data)]
        self.numbers = [t for t in self.tokens if _NUM.fullmatch(data[t[0]:t[1]])]
        self.n_lines = len(self.starts)

    def line_of(self, offset: int) -> int:
        """1-based line of a byte offset."""
        return bisect.bisect_right(self.starts, offset)

    def line_span(self, line: int) -> tuple[int, int]:
        """Byte span of a 1-based line without its newline."""
        a = self.starts[line - 1]
        b = self.starts[line] - 1 if line < len(self.starts) else len(self.data)
        return a, b


@dataclass
class BinaryBase:
    fmt: str
    name: str
    data: bytes
    members: dict          # key -> ndarray
    records: list          # (start, end, key or None, what)
    json_keys: tuple = ()  # members holding JSON text


def _lines_of(data: bytes) -> list[bytes]:
    return data.split(b"\n")


def _joined(lines: list[bytes]) -> bytes:
    return b"\n".join(lines)


# ------------------------------------------------------------------------------------------------ bases


def cut_bvh(data: bytes, frames: int) -> bytes:
    """A BVH clip cut to its first ``frames`` motion lines (line endings kept)."""
    lines = data.split(b"\n")
    m = next(i for i, ln in enumerate(lines) if ln.strip() == b"MOTION")
    n = int(lines[m + 1].split()[1])
    keep = min(frames, n)
    ending = b"\r" if lines[m + 1].endswith(b"\r") else b""
    lines[m + 1] = b"Frames: " + str(keep).encode() + ending
    body = lines[m + 3: m + 3 + keep]
    return b"\n".join(lines[: m + 3] + body) + b"\n"


def _synth_points():
    from rtedit.motion.kinematics import positions
    from rtedit.motion.point_motion import PointMotion
    from rtedit.synth import generate
    walk = generate("walk", cycles=1).frames(0, 60)
    pos = positions(walk).copy()
    return walk, PointMotion(pos, walk.fps, tuple(walk.skeleton.names), {"left": (1, 2, 3), "right": (6, 7)},
                             "cm", "markers")


def _write_c3d(points, path: str) -> None:
    import ezc3d
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [points.fps]
    c["parameters"]["POINT"]["LABELS"]["value"] = list(points.names)
    c["parameters"]["POINT"]["UNITS"]["value"] = [points.units]
    data = np.ones((4, points.n_points, points.n_frames))
    data[:3] = np.transpose(np.nan_to_num(points.positions), (2, 1, 0))
    c["data"]["points"] = data
    c.write(path)


def make_bases(folder: Path, formats=FORMATS, mocap: Path | None = None) -> dict:
    """The unmutated files of each format (written under ``folder`` where they need to be files).

    BVH needs ``mocap`` (the shared real clips); the others are made from
    rtedit's built-in motions.
    """
    from rtedit.io.npz_motion import write_npz_motion
    from rtedit.io.point_files import write_npz_points, write_trc
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    bases: dict = {}
    walk, points = _synth_points()
    gappy = points.positions.copy()
    gappy[5:9, 3] = np.nan
    from rtedit.motion.point_motion import PointMotion
    gappy = PointMotion(gappy, points.fps, points.names, points.regions, points.units, points.kind)
    if "bvh" in formats:
        if mocap is None:
            raise FileNotFoundError("BVH cases need the shared real clips")
        bases["bvh"] = [TextBase("bvh", name, cut_bvh((Path(mocap) / name).read_bytes(), BVH_FRAMES))
                        for name in BVH_CLIPS]
    if "trc" in formats:
        write_trc(gappy, folder / "base.trc", force=True)
        bases["trc"] = [TextBase("trc", "walk markers", (folder / "base.trc").read_bytes())]
    if "c3d" in formats:
        _write_c3d(points, str(folder / "base.c3d"))
        bases["c3d"] = [C3DBase("walk markers", (folder / "base.c3d").read_bytes())]
    if "npz_points" in formats:
        write_npz_points(gappy, folder / "base_points.npz", force=True)
        bases["npz_points"] = [_binary_base("npz_points", "walk markers", folder / "base_points.npz",
                                            ("regions",))]
    if "npz_motion" in formats:
        write_npz_motion(walk, folder / "base_motion.npz", force=True)
        bases["npz_motion"] = [_binary_base("npz_motion", "walk", folder / "base_motion.npz", ("skeleton",))]
    if "model" in formats:
        _make_model(folder / "base_model.npz")
        keys = ("meta",) + tuple(k for k in _npz_keys(folder / "base_model.npz") if k.endswith("skeleton"))
        bases["model"] = [_binary_base("model", "walk+sneak points model", folder / "base_model.npz", keys)]
    if "project" in formats:
        _make_project(folder)
        bases["project"] = [TextBase("project", "walk+sneak project", (folder / "base.json").read_bytes())]
    return bases


def _npz_keys(path) -> list:
    with np.load(path, allow_pickle=False) as z:
        return list(z.files)


def _make_model(path: Path) -> None:
    from rtedit import pipeline
    from rtedit.decompose.model_file import save_model
    from rtedit.edit.settings import Decomposition, Settings
    from rtedit.synth import generate
    clips = [generate("walk", cycles=1).frames(0, 50), generate("sneak", cycles=1).frames(0, 50)]
    fitted = pipeline.decompose(clips, Settings(decomposition=Decomposition(4, seed=0)), ("walk", "sneak"))
    save_model(fitted.model, path, force=True)


def _make_project(folder: Path) -> None:
    from rtedit.edit import EditStack, Merge, Scale, Translate
    from rtedit.edit.postprocess import PostOptions
    from rtedit.edit.project import Project, save_project
    from rtedit.edit.settings import Decomposition, Playback, Preparation, Settings
    from rtedit.edit.transfer import TransferSpec
    from rtedit.io.bvh_writer import write_bvh
    from rtedit.synth import generate
    (folder / "in").mkdir(exist_ok=True)
    inputs = []
    for style in ("walk", "sneak"):
        p = folder / "in" / f"{style}.bvh"
        if not p.exists():
            write_bvh(generate(style, cycles=1).frames(0, 40), p)
        inputs.append(str(p))
    settings = Settings(prepare=Preparation("clip", True, True, False, ((0, 30), None)),
                        decomposition=Decomposition(4, 0.9, "points", 3),
                        transfer=TransferSpec(components=(1, 2), frames=(2, 30), amount=0.6, band=4),
                        post=PostOptions(True, 5.0, True, False), output_clip=1,
                        playback=Playback(0.5, (3, 20)), component_names=((0, "sway"), (2, "bounce")))
    edits = EditStack([Scale(1, 2.0, (5, 30), fade=0.1), Translate(0, 0.5), Merge((1, 2), (0.5, 0.5))])
    base = folder / "base.json"
    if base.exists():
        base.unlink()
    save_project(Project(inputs, settings, edits), base)


# ------------------------------------------------------------------------------------------------ text


def _text_case(base: TextBase, index: int, what: str, data: bytes, line: int, *, local: bool,
               lines_moved: bool = False, hi: int | None = None) -> Case:
    """A text case whose mutation is at 1-based ``line`` of the new file.

    A forward-reading parser meets a fault at its line or later; ``hi``
    bounds it for mutations inside a single data line.
    """
    case = Case(base.fmt, index, f"{base.name}: {what}", data)
    case.windows = [(max(1, line - 1), hi)]
    case.also = _count_lines(base, data, line, lines_moved)
    return case


def _count_lines(base: TextBase, data: bytes, line: int, lines_moved: bool) -> set:
    """Lines a count mismatch or a missing key is reported at, for each format."""
    if base.fmt == "bvh":
        i = data.find(b"MOTION")
        return {data.count(b"\n", 0, i) + 2} if i >= 0 else set()
    if base.fmt == "trc":
        return {3, 4}
    if base.fmt == "project":
        offset = base.starts[min(line, base.n_lines) - 1]
        return _json_enclosing_lines(base.data, offset)
    return set()


def _json_enclosing_lines(data: bytes, offset: int) -> set:
    """Lines of the '{' and '[' that enclose byte ``offset`` of a JSON text."""
    stack = []
    for m in re.finditer(rb'"(?:[^"\\\n]|\\.)*"|[\[\]{}]', data[:offset]):
        tok = m.group()
        if tok in (b"{", b"["):
            stack.append(data.count(b"\n", 0, m.start()) + 1)
        elif tok in (b"}", b"]") and stack:
            stack.pop()
    return set(stack)


def _data_line(base: TextBase, line: int) -> bool:
    """Whether a 1-based line of the base is a data line (one frame), where faults are local."""
    if base.fmt == "bvh":
        m = base.data.find(b"\nMOTION")
        return m >= 0 and line >= base.data.count(b"\n", 0, m) + 5
    if base.fmt == "trc":
        return line >= 7
    return False


def mutate_text(base: TextBase, rng: np.random.Generator, index: int) -> Case:
    kinds = ["byte_flip", "delete_line", "duplicate_line", "swap_tokens", "replace_number", "truncate",
             "change_count", "deep_nesting", "bad_name", "good_name"]
    if base.fmt == "project":
        kinds += ["replace_value", "replace_value", "rename_key"]
    kind = kinds[rng.integers(len(kinds))]
    return globals()[f"_text_{kind}"](base, rng, index)


def _text_byte_flip(base, rng, index):
    data = base.data
    o = int(rng.integers(len(data)))
    new = int(rng.integers(256)) if rng.random() < 0.3 else data[o] ^ (1 << int(rng.integers(8)))
    out = data[:o] + bytes([new]) + data[o + 1:]
    line = base.line_of(o)
    moved = data[o] in b"\r\n" or new in b"\r\n"
    hi = line + 1 if _data_line(base, line) and not moved else None
    return _text_case(base, index, f"byte {o} (line {line}) {data[o]:#04x} -> {new:#04x}", out, line,
                      local=True, lines_moved=moved, hi=hi)


def _text_delete_line(base, rng, index):
    lines = _lines_of(base.data)
    i = int(rng.integers(len(lines)))
    del lines[i]
    return _text_case(base, index, f"line {i + 1} deleted", _joined(lines), i + 1, local=False, lines_moved=True)


def _text_duplicate_line(base, rng, index):
    lines = _lines_of(base.data)
    i = int(rng.integers(len(lines)))
    lines.insert(i + 1, lines[i])
    return _text_case(base, index, f"line {i + 1} duplicated", _joined(lines), i + 2, local=False,
                      lines_moved=True)


def _text_swap_tokens(base, rng, index):
    data = base.data
    a = int(rng.integers(len(base.tokens)))
    if rng.random() < 0.7:   # a neighbour on the same line, else any token within 40
        b = min(len(base.tokens) - 1, a + 1 + int(rng.integers(3)))
    else:
        b = min(len(base.tokens) - 1, a + 1 + int(rng.integers(40)))
    (a0, a1), (b0, b1) = base.tokens[a], base.tokens[b]
    if b == a:
        return _text_byte_flip(base, rng, index)
    out = data[:a0] + data[b0:b1] + data[a1:b0] + data[a0:a1] + data[b1:]
    la, lb = base.line_of(a0), base.line_of(b0)
    hi = lb + 1 if _data_line(base, la) else None
    return _text_case(base, index, f"tokens {data[a0:a1][:20]!r} (line {la}) and {data[b0:b1][:20]!r} "
                      f"(line {lb}) swapped", out, la, local=True, hi=hi)


def _text_replace_number(base, rng, index):
    data = base.data
    if not base.numbers:
        return _text_byte_flip(base, rng, index)
    a, b = base.numbers[int(rng.integers(len(base.numbers)))]
    new = SPECIAL_NUMBERS[int(rng.integers(len(SPECIAL_NUMBERS)))]
    line = base.line_of(a)
    hi = line + 1 if _data_line(base, line) else None
    return _text_case(base, index, f"number {data[a:b]!r} on line {line} -> {new[:24]!r}",
                      data[:a] + new + data[b:], line, local=True, hi=hi)


def _text_truncate(base, rng, index):
    o = int(rng.integers(len(base.data)))
    out = base.data[:o]
    line = out.count(b"\n") + 1
    return _text_case(base, index, f"cut at byte {o} (line {line})", out, line, local=False, lines_moved=True)


def _text_change_count(base, rng, index):
    data = base.data
    if base.fmt == "bvh":
        lines = _lines_of(data)
        if rng.random() < 0.5:
            i = next(k for k, ln in enumerate(lines) if ln.strip() == b"MOTION") + 1
            n = int(lines[i].split()[1])
            new = [n - 1, n + 1, 0, 1, 2 * n, 10 ** 12, 10 ** 30, -1][int(rng.integers(8))]
            text = str(new).encode() if rng.random() < 0.9 else b"1e3"
            lines[i] = re.sub(rb"\d+", text, lines[i], count=1)
            return _text_case(base, index, f"Frames: {n} -> {text[:20]!r}", _joined(lines), i + 1, local=False,
                              lines_moved=True)
        chans = [k for k, ln in enumerate(lines) if ln.strip().startswith(b"CHANNELS")]
        i = chans[int(rng.integers(len(chans)))]
        parts = lines[i].split()
        n = int(parts[1])
        if rng.random() < 0.5:           # the count alone
            new = [0, 1, 2, n - 1, n + 1, 6, 7, 99999, -1][int(rng.integers(9))]
            lines[i] = lines[i].replace(b"CHANNELS " + parts[1], b"CHANNELS " + str(new).encode(), 1)
            what = f"CHANNELS {n} -> {new} (names kept)"
        else:                            # count and names together: the motion lines no longer fit
            names = parts[2:]
            names = names[:-1] if (rng.random() < 0.5 and len(names) > 1) else names + (
                [b"Xposition"] if b"Xposition" not in names else [])
            indent = lines[i][: len(lines[i]) - len(lines[i].lstrip())]
            end = b"\r" if lines[i].endswith(b"\r") else b""
            lines[i] = indent + b"CHANNELS " + str(len(names)).encode() + b" " + b" ".join(names) + end
            what = f"CHANNELS {n} -> {len(names)} with names"
        return _text_case(base, index, f"line {i + 1}: {what}", _joined(lines), i + 1, local=False)
    if base.fmt == "trc":
        lines = _lines_of(data)
        fields = lines[2].split(b"\t")
        k = int(rng.integers(4))     # DataRate, CameraRate, NumFrames, NumMarkers
        old = int(float(fields[k])) if k >= 2 else 60
        new = [old - 1, old + 1, 0, -1, 10 ** 12, 10 ** 30][int(rng.integers(6))] if k >= 2 else None
        text = (str(new).encode() if new is not None else
                SPECIAL_NUMBERS[int(rng.integers(len(SPECIAL_NUMBERS)))])
        fields[k] = text
        lines[2] = b"\t".join(fields)
        if k == 3 and rng.random() < 0.5 and new is not None and 0 < new < 3000:
            # names and columns to match the new marker count: a wide or narrow file that is valid
            names = lines[3].split(b"\t")[2:]
            names = [n for n in names if n.strip()]
            extra = [b"X%d" % j for j in range(max(0, new - len(names)))]
            names = (names + extra)[:new]
            lines[3] = b"Frame#\tTime\t" + b"\t\t\t".join(names) + b"\t\t"
        return _text_case(base, index, f"TRC header field {k + 1} -> {text[:20]!r}", _joined(lines), 3,
                          local=False, lines_moved=True)
    return _text_replace_value(base, rng, index)


def _text_deep_nesting(base, rng, index):
    data = base.data
    depth = NESTING[int(rng.integers(len(NESTING)))]
    if base.fmt == "bvh":
        lines = _lines_of(data)
        chans = [k for k, ln in enumerate(lines) if ln.strip().startswith(b"CHANNELS")]
        i = chans[int(rng.integers(len(chans)))]
        zero = rng.random() < 0.5      # joints without channels leave the motion lines valid
        ch = b"CHANNELS 0" if zero else b"CHANNELS 3 Zrotation Yrotation Xrotation"
        inner = [b"JOINT n%d\n{\nOFFSET 0 0.1 0\n%s" % (d, ch) for d in range(depth)]
        block = b"\n".join(inner) + b"\nEnd Site\n{\nOFFSET 0 0 0\n}\n" + b"}\n" * depth
        lines[i] = lines[i] + b"\n" + block.rstrip(b"\n")
        return _text_case(base, index, f"{depth} nested joints ({'no' if zero else '3'} channels) after line "
                          f"{i + 1}", _joined(lines), i + 2, local=False, lines_moved=True)
    if base.fmt == "trc":
        return _text_change_count(base, rng, index)
    opener, closer = (b"[", b"]") if rng.random() < 0.5 else (b'{"a": ', b"}")
    nested = opener * depth + b"1" + closer * depth
    return _replace_json_value(base, rng, index, nested, f"nesting {depth} deep")


def _name_spans(base: TextBase) -> list:
    data = base.data
    if base.fmt == "bvh":
        return [(m.start(1), m.end(1)) for m in re.finditer(rb"(?:JOINT|ROOT)[ \t]+([^ \t\r\n]+)", data)]
    if base.fmt == "trc":
        a, b = base.line_span(4)
        return [(a + m.start(), a + m.end()) for m in re.finditer(rb"[^\t\r]+", data[a:b])][2:]
    return [(m.start() + 1, m.end() - 1) for m in re.finditer(rb'"[^"\\\n]+"', data)]


def _text_bad_name(base, rng, index):
    spans = _name_spans(base)
    a, b = spans[int(rng.integers(len(spans)))]
    bad = BAD_NAMES[int(rng.integers(len(BAD_NAMES)))]
    k = a + int(rng.integers(b - a + 1))
    out = base.data[:k] + bad + base.data[k:]
    line = base.line_of(a)
    case = _text_case(base, index, f"bytes {bad!r} put in the name on line {line}", out, line, local=True)
    case.windows = [(line, line)]       # the decoder meets the bad bytes on that very line
    case.also = set()
    return case


def _text_good_name(base, rng, index):
    spans = _name_spans(base)
    a, b = spans[int(rng.integers(len(spans)))]
    name = GOOD_NAMES[int(rng.integers(len(GOOD_NAMES)))].encode()
    line = base.line_of(a)
    return _text_case(base, index, f"name on line {line} -> {name.decode()!r}", base.data[:a] + name + base.data[b:],
                      line, local=True)


# JSON values and keys of the project file


def _json_spans(data: bytes):
    values, keys = [], []
    for m in re.finditer(rb'"(?:[^"\\\n]|\\.)*"(\s*:)?|-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?|true|false|null', data):
        (keys if m.group(1) else values).append((m.start(), m.end() - len(m.group(1) or b"")))
    return values, keys


def _replace_json_value(base, rng, index, new: bytes, what: str) -> Case:
    values, _ = _json_spans(base.data)
    a, b = values[int(rng.integers(len(values)))]
    line = base.line_of(a)
    out = base.data[:a] + new + base.data[b:]
    return _text_case(base, index, f"value {base.data[a:b][:30]!r} on line {line} -> {what}", out, line,
                      local=True, hi=line + 2)


def _text_replace_value(base, rng, index):
    new = JSON_VALUES[int(rng.integers(len(JSON_VALUES)))]
    return _replace_json_value(base, rng, index, new, repr(new[:24]))


def _text_rename_key(base, rng, index):
    _, keys = _json_spans(base.data)
    a, b = keys[int(rng.integers(len(keys)))]
    new = [b'"colour"', b'""', b'"schema"', b'"inputs"', b'"settings"', b'"edits"', b'"op"', b'"path"',
           b'"frames"', b'"\\u00e9"'][int(rng.integers(10))]
    line = base.line_of(a)
    case = _text_case(base, index, f"key {base.data[a:b]!r} on line {line} -> {new!r}",
                      base.data[:a] + new + base.data[b:], line, local=True, hi=line + 2)
    # a key made equal to another is reported at whichever of the two comes second
    case.also |= {base.line_of(m.start()) for m in re.finditer(re.escape(new) + rb"\s*:", base.data)}
    return case


# ---------------------------------------------------------------------------------------------- binary


def _binary_base(fmt, name, path, json_keys) -> BinaryBase:
    data = _fixed_zip_times(Path(path).read_bytes())
    with np.load(path, allow_pickle=False) as z:
        members = {k: z[k] for k in z.files}
    return BinaryBase(fmt, name, data, members, zip_records(data), tuple(json_keys))


def zip_records(data: bytes) -> list:
    """(start, end, key, what) of every local record, central directory entry and the end record."""
    out = []
    with zipfile.ZipFile(io.BytesIO(data)) as z:
        infos = z.infolist()
        start_dir = z.start_dir
    for info in infos:
        h = info.header_offset
        n, m = struct.unpack("<HH", data[h + 26:h + 30])
        key = info.filename[:-4] if info.filename.endswith(".npy") else info.filename
        out.append((h, h + 30 + n + m + info.compress_size, key, "entry"))
    p = start_dir
    for info in infos:
        n, m, k = struct.unpack("<HHH", data[p + 28:p + 34])
        key = info.filename[:-4] if info.filename.endswith(".npy") else info.filename
        out.append((p, p + 46 + n + m + k, key, "central directory"))
        p += 46 + n + m + k
    out.append((p, len(data), None, "end record"))
    return out


def _fixed_zip_times(data: bytes) -> bytes:
    """The archive with every entry's modification time set to 1980-01-01 00:00 (zipfile writes the clock's),
    so that the same case is the same bytes in every run."""
    out = bytearray(data)
    stamp = struct.pack("<HH", 0, (0 << 9) | (1 << 5) | 1)
    for start, _, _, what in zip_records(data):
        if what == "entry":
            out[start + 10:start + 14] = stamp
        elif what == "central directory":
            out[start + 12:start + 16] = stamp
    return bytes(out)


def npz_bytes(members: dict) -> bytes:
    """An NPZ archive of arrays (or raw .npy bytes), written the way numpy.savez writes one."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_STORED, allowZip64=True) as z:
        for key, value in members.items():
            if isinstance(value, bytes):
                raw = value
            else:
                b = io.BytesIO()
                np.lib.format.write_array(b, np.asanyarray(value), allow_pickle=True)
                raw = b.getvalue()
            z.writestr(zipfile.ZipInfo(key + ".npy", date_time=(1980, 1, 1, 0, 0, 0)), raw)
    return buf.getvalue()


def mutate_binary(base: BinaryBase, rng: np.random.Generator, index: int) -> Case:
    kinds = ["zip_flip", "zip_flip", "truncate", "replace_array", "replace_array", "bad_values", "delete_key",
             "format_value", "json_member", "json_member", "header_lie", "bad_names", "frame_count"]
    kind = kinds[int(rng.integers(len(kinds)))]
    return globals()[f"_bin_{kind}"](base, rng, index)


def _record_at(base: BinaryBase, o: int):
    return [r for r in base.records if r[0] <= o < r[1]] or [base.records[-1]]


def _bin_zip_flip(base, rng, index):
    data = base.data
    if rng.random() < 0.4:
        o = int(rng.integers(len(data)))
    else:   # structure: a local header with the start of its .npy header, the central directory, the end
        start, end, key, what = base.records[int(rng.integers(len(base.records)))]
        span = min(end - start, 30 + 40 + 128) if what == "entry" else end - start
        o = start + int(rng.integers(max(span, 1)))
    new = data[o] ^ (1 << int(rng.integers(8))) if rng.random() < 0.7 else int(rng.integers(256))
    case = Case(base.fmt, index, f"{base.name}: byte {o} {data[o]:#04x} -> {new:#04x}",
                data[:o] + bytes([new]) + data[o + 1:])
    recs = _record_at(base, o)
    case.keys = {r[2] for r in recs if r[2]}
    case.offsets = {o} | {r[0] for r in recs}
    if recs[0][3] == "end record":
        case.offsets |= {r[0] for r in base.records if r[3] == "central directory"}
        case.offsets |= set(range(recs[0][0], len(data) + 1))
    return case


def _bin_truncate(base, rng, index):
    o = int(rng.integers(len(base.data)))
    case = Case(base.fmt, index, f"{base.name}: cut at byte {o} of {len(base.data)}", base.data[:o])
    case.offsets = {o}
    return case


def _pick_key(base, rng, arrays_only=False):
    keys = [k for k in base.members if not arrays_only or base.members[k].ndim > 0]
    return keys[int(rng.integers(len(keys)))]


def _member_case(base, index, key, what, members) -> Case:
    case = Case(base.fmt, index, f"{base.name}: key {key!r} {what}", npz_bytes(members))
    case.keys = {key}
    return case


def _bin_replace_array(base, rng, index):
    key = _pick_key(base, rng)
    a = base.members[key]
    choice = int(rng.integers(12))
    shape = list(a.shape)
    if choice == 0:
        new, what = np.zeros(shape[:-1] if shape else (2,)), "one dimension fewer"
    elif choice == 1:
        new, what = np.zeros(shape + [2]), "one dimension more"
    elif choice == 2 and shape:
        d = int(rng.integers(len(shape)))
        shape[d] = max(0, shape[d] + (1 if rng.random() < 0.5 else -1))
        new, what = np.zeros(shape), f"dimension {d} changed to {shape[d]}"
    elif choice == 3:
        new, what = np.zeros([0] + shape[1:]), "no rows"
    elif choice == 4:
        with np.errstate(invalid="ignore"):
            new = a.astype(np.int32) if a.dtype.kind in "fiu" else np.zeros(shape, np.int32)
        what = "as int32"
    elif choice == 5:
        new, what = np.zeros(shape, bool), "as bool"
    elif choice == 6:
        new, what = np.zeros(shape, complex), "as complex"
    elif choice == 7:
        new, what = np.full(shape, "x"), "as strings"
    elif choice == 8:
        new, what = np.array([object()] * max(1, int(np.prod(shape, dtype=np.int64)) % 5), dtype=object), \
            "as pickled objects"
    elif choice == 9:
        new, what = np.zeros(shape, [("a", "<f8")]), "as a structured array"
    elif choice == 10:
        new, what = (a.astype(a.dtype.newbyteorder(">")) if a.dtype.kind in "fiu" else a), "big-endian"
    else:
        new, what = (a.astype(np.float32) if a.dtype.kind == "f" else np.float64(3.0)), "as float32 / a number"
    members = dict(base.members)
    members[key] = new
    return _member_case(base, index, key, what, members)


def _bin_bad_values(base, rng, index):
    keys = [k for k in base.members if base.members[k].dtype.kind == "f"]
    key = keys[int(rng.integers(len(keys)))]
    a = np.array(base.members[key], dtype=np.float64)
    value = [np.nan, np.inf, -np.inf, 1e308, -1e308, 5e-324, -0.0, 1e300, 0.0][int(rng.integers(9))]
    if rng.random() < 0.3:
        a[...] = value
        what = f"all {value}"
    else:
        flat = a.reshape(-1)
        i = int(rng.integers(max(flat.size, 1))) if flat.size else 0
        if flat.size:
            flat[i] = value
        what = f"element {i} = {value}"
    members = dict(base.members)
    members[key] = a
    return _member_case(base, index, key, what, members)


def _bin_delete_key(base, rng, index):
    key = _pick_key(base, rng)
    members = {k: v for k, v in base.members.items() if k != key}
    return _member_case(base, index, key, "deleted", members)


def _bin_format_value(base, rng, index):
    members = dict(base.members)
    value = ["rtedit-model/1", "rtedit-motion/1", "rtedit-points/1", "rtedit-model/2", "", "\udcff"][
        int(rng.integers(6))]
    members["format"] = np.array(value) if rng.random() < 0.8 else np.array([value, value])
    return _member_case(base, index, "format", f"= {value!r}", members)


def _bin_json_member(base, rng, index):
    if not base.json_keys:
        return _bin_bad_values(base, rng, index)
    key = base.json_keys[int(rng.integers(len(base.json_keys)))]
    text = str(base.members[key]).encode()
    tb = TextBase("json", key, text)
    sub = mutate_text(tb, rng, index) if rng.random() < 0.4 else (
        _text_replace_value(tb, rng, index) if rng.random() < 0.7 else _text_deep_nesting(tb, rng, index))
    members = dict(base.members)
    try:
        members[key] = np.array(sub.data.decode("utf-8"))
    except UnicodeDecodeError:
        members[key] = np.array(sub.data)          # bytes: an 'S' array
    return _member_case(base, index, key, "JSON " + sub.description.split(": ", 1)[1], members)


def _bin_header_lie(base, rng, index):
    key = _pick_key(base, rng, arrays_only=True)
    a = base.members[key]
    buf = io.BytesIO()
    np.lib.format.write_array(buf, a)
    raw = buf.getvalue()
    hlen = struct.unpack("<H", raw[8:10])[0]
    header = raw[10:10 + hlen].decode("latin1")
    shape = [(10 ** 9, 38, 4), (2 ** 62,), (0,), (-1, 3), (1 << 31, 1 << 31), tuple(a.shape) + (10 ** 6,)][
        int(rng.integers(6))]
    lie = re.sub(r"'shape': \([^)]*\)", f"'shape': {shape!r}", header)
    if rng.random() < 0.3:
        lie = lie.replace("'descr': '", "'descr': '|O").replace("'descr': '|O<f8'", "'descr': 'bogus'")
    lie = lie.rstrip(" \n")
    lie = lie + " " * ((16 - (10 + len(lie) + 1) % 16) % 16) + "\n"
    raw = raw[:8] + struct.pack("<H", len(lie)) + lie.encode("latin1") + raw[10 + hlen:]
    members = dict(base.members)
    members[key] = raw
    return _member_case(base, index, key, f"header claims shape {shape}", members)


def _bin_bad_names(base, rng, index):
    members = dict(base.members)
    if "names" in members:
        names = [n.encode() for n in members["names"]]
        i = int(rng.integers(len(names)))
        names[i] = names[i][:1] + BAD_NAMES[int(rng.integers(len(BAD_NAMES)))]
        members["names"] = np.array(names)
        return _member_case(base, index, "names", f"name {i} not UTF-8", members)
    key = next((k for k in base.json_keys if k.endswith("skeleton")), None)
    if key is None:
        return _bin_json_member(base, rng, index)
    d = json.loads(str(members[key]))
    i = int(rng.integers(len(d["names"])))
    d["names"][i] = d["names"][i] + "\udcff"
    members[key] = np.array(json.dumps(d))
    return _member_case(base, index, key, f"joint name {i} with a lone surrogate", members)


def _bin_frame_count(base, rng, index):
    """Every per-frame array of one motion cut or lengthened alike: consistent, so the counts elsewhere disagree."""
    keys = [k for k in base.members if base.members[k].ndim >= 1 and base.members[k].shape[0] > 3
            and base.members[k].dtype.kind == "f"]
    key = keys[int(rng.integers(len(keys)))]
    n = base.members[key].shape[0]
    prefix = key.rsplit("_", 1)[0] + "_" if "_" in key else ""
    group = [k for k in keys if k.startswith(prefix) and base.members[k].shape[0] == n] or [key]
    new_n = [1, n - 1, n + 1, 0][int(rng.integers(4))]
    members = dict(base.members)
    for k in group:
        a = base.members[k]
        members[k] = a[:new_n] if new_n <= n else np.concatenate([a, a[-1:]], axis=0)
    case = _member_case(base, index, key, f"and {len(group) - 1} more with {new_n} frames instead of {n}", members)
    case.keys = set(group) | _dependent_keys(base, group)
    return case


def _dependent_keys(base: BinaryBase, group) -> set:
    """Keys whose frame counts must agree with ``group``'s (a model's clip, reference and matrices)."""
    if base.fmt != "model":
        return set()
    out = {"meta", "x", "sources"}
    for k in group:
        m = re.match(r"(clip\d+)_", k)
        if m:
            out |= {k2 for k2 in base.members if k2.startswith(m.group(1) + "_")}
    out |= {k for k in base.members if k.startswith("reference_")}
    return out


# ------------------------------------------------------------------------------------------------- C3D


class C3DBase:
    """A C3D file with its header words and parameters located."""

    fmt = "c3d"

    def __init__(self, name: str, data: bytes):
        self.name, self.data = name, data
        self.params = {}   # "GROUP:NAME" -> (record offset, type offset, dims offset, data offset, type, dims)
        start = (data[0] - 1) * 512
        self.param_start = start
        groups = {}
        p = start + 4
        records = []
        while p + 2 < len(data):
            nchar = struct.unpack("b", data[p:p + 1])[0]
            if nchar == 0:
                break
            gid = struct.unpack("b", data[p + 1:p + 2])[0]
            name_ = data[p + 2:p + 2 + abs(nchar)].decode("ascii", "replace")
            q = p + 2 + abs(nchar)
            nxt = struct.unpack("<h", data[q:q + 2])[0]
            if gid < 0:
                groups[-gid] = name_
            else:
                records.append((gid, name_, p, q))
            if nxt == 0:
                break
            p = q + nxt
        for gid, name_, p, q in records:
            typ = struct.unpack("b", data[q + 2:q + 3])[0]
            nd = data[q + 3]
            dims = list(data[q + 4:q + 4 + nd])
            self.params[f"{groups.get(gid, '?')}:{name_}"] = (p, q + 2, q + 3, q + 4 + nd, typ, dims)
        self.data_start = (struct.unpack("<H", data[16:18])[0] - 1) * 512


C3D_HEADER_WORDS = {"parameter block": (0, "B"), "points": (2, "<H"), "analog": (4, "<H"), "first frame": (6, "<H"),
                    "last frame": (8, "<H"), "gap": (10, "<H"), "scale": (12, "<f"), "data start": (16, "<H"),
                    "analog per frame": (18, "<H"), "rate": (20, "<f")}
C3D_FLOATS = (float("nan"), float("inf"), -float("inf"), 3.4e38, -3.4e38, 1e-45, -0.0, 0.0, -1.0, 1e9)
C3D_INTS = (0, 1, 2, 255, 32767, 65535, 40000, 60, 59, 61)


def mutate_c3d(base: C3DBase, rng: np.random.Generator, index: int) -> Case:
    data = bytearray(base.data)
    kind = int(rng.integers(8))
    keys, offsets = set(), set()
    if kind == 0:        # byte flips anywhere
        o = int(rng.integers(len(data)))
        data[o] ^= 1 << int(rng.integers(8))
        what, offsets = f"byte {o} flipped", {o}
    elif kind == 1:      # truncation
        o = int(rng.integers(len(data)))
        del data[o:]
        what, offsets = f"cut at byte {o}", {o}
    elif kind == 2:      # a header word
        name = list(C3D_HEADER_WORDS)[int(rng.integers(len(C3D_HEADER_WORDS)))]
        o, fmt = C3D_HEADER_WORDS[name]
        value = C3D_FLOATS[int(rng.integers(len(C3D_FLOATS)))] if fmt == "<f" else \
            C3D_INTS[int(rng.integers(len(C3D_INTS)))] % (256 if fmt == "B" else 65536)
        data[o:o + struct.calcsize(fmt)] = struct.pack(fmt, value)
        what, offsets, keys = f"header {name} (byte {o}) = {value}", {o}, {name}
    elif kind in (3, 4):  # a parameter's value: numbers, counts, labels
        pname = list(base.params)[int(rng.integers(len(base.params)))]
        p, t_off, d_off, v_off, typ, dims = base.params[pname]
        if typ == 4:
            value = C3D_FLOATS[int(rng.integers(len(C3D_FLOATS)))]
            data[v_off:v_off + 4] = struct.pack("<f", value)
        elif typ == 2:
            value = C3D_INTS[int(rng.integers(len(C3D_INTS)))]
            data[v_off:v_off + 2] = struct.pack("<H", value % 65536)
        elif typ in (-1, 1) and dims and v_off + 1 < len(data):
            value = BAD_NAMES[int(rng.integers(len(BAD_NAMES)))]
            data[v_off:v_off + len(value)] = value
        else:
            value = "?"
        what, offsets, keys = f"parameter {pname} = {value!r}", {v_off, p}, {pname}
    elif kind == 5:      # a parameter's type or dimensions
        pname = list(base.params)[int(rng.integers(len(base.params)))]
        p, t_off, d_off, v_off, typ, dims = base.params[pname]
        if rng.random() < 0.5:
            data[t_off] = [0, 3, 8, 255, 1, 2, 4][int(rng.integers(7))]
            what = f"parameter {pname} type byte -> {data[t_off]}"
        else:
            data[d_off] = [0, 1, 2, 7, 255][int(rng.integers(5))]
            what = f"parameter {pname} dimension count -> {data[d_off]}"
        offsets, keys = {t_off, d_off, p}, {pname}
    elif kind == 6:      # the offset to the next parameter record
        pname = list(base.params)[int(rng.integers(len(base.params)))]
        p, t_off, *_ = base.params[pname]
        value = [0, 1, -1, 32767, -32768, 2][int(rng.integers(6))]
        data[t_off - 2:t_off] = struct.pack("<h", value)
        what, offsets, keys = f"parameter {pname} next-record offset -> {value}", {t_off - 2, p}, {pname}
    else:                # point data values
        o = base.data_start + 4 * int(rng.integers(max(1, (len(data) - base.data_start) // 4)))
        value = C3D_FLOATS[int(rng.integers(len(C3D_FLOATS)))]
        if o + 4 <= len(data):
            data[o:o + 4] = struct.pack("<f", value)
        what, offsets = f"point value at byte {o} = {value}", {o}
    case = Case("c3d", index, f"{base.name}: {what}", bytes(data))
    case.keys, case.offsets = keys, offsets
    return case


# ------------------------------------------------------------------------------------------------ cases


def make_case(fmt: str, bases: dict, seed: int, index: int) -> Case:
    """Case ``index`` of ``fmt`` for ``seed`` (the same triple always gives the same bytes)."""
    rng = np.random.default_rng([seed, FORMATS.index(fmt), index])
    options = bases[fmt]
    base = options[int(rng.integers(len(options)))]
    if fmt == "c3d":
        return mutate_c3d(base, rng, index)
    if isinstance(base, TextBase):
        return mutate_text(base, rng, index)
    return mutate_binary(base, rng, index)


# ------------------------------------------------------------------------------------------------ rules


def read(fmt: str, path: str):
    """The reader under test for ``fmt``."""
    if fmt == "model":
        from rtedit.decompose.model_file import load_model
        return load_model(path)
    if fmt == "project":
        from rtedit.edit.project import load_project
        return load_project(path)
    from rtedit.io import load
    return load(path)


_TEXT_PLACE = r":(\d+):(\d+): "
_BYTE = re.compile(r"\bbytes? (\d+)|\bfile is (\d+) bytes")
_KEY = re.compile(r"\b(?:key|member|field|parameter) '([^']*)'|\b([A-Z][A-Z0-9_]*:[A-Z][A-Z0-9_]*)\b"
                  r"|\b(header words? \d+)")


def place_problem(case: Case, message: str, path: str) -> str | None:
    """Why ``message`` does not name the place of ``case``'s fault, or None when it does."""
    if case.fmt in TEXT_FORMATS:
        m = re.search(re.escape(path) + _TEXT_PLACE, message)
        if not m:
            return "no path:line:col"
        line = int(m.group(1))
        if line in case.also or any(lo <= line and (hi is None or line <= hi) for lo, hi in case.windows):
            return None
        wanted = ", ".join(f"{lo}..{'' if hi is None else hi}" for lo, hi in case.windows)
        also = f" or {sorted(case.also)}" if case.also else ""
        return f"line {line} is not where the fault is (lines {wanted}{also})"
    named_bytes = {int(a or b) for a, b in _BYTE.findall(message)}
    named_keys = {a or b or c for a, b, c in _KEY.findall(message)}
    if not named_bytes and not named_keys:
        return "names neither a byte offset nor a key / field"
    if case.fmt == "c3d":
        return None            # read_c3d's places are checked for form only (its reader is not ours)
    if named_keys & case.keys or named_bytes & case.offsets:
        return None
    return (f"names {sorted(named_keys) or ''}{' ' if named_keys and named_bytes else ''}"
            f"{'bytes ' + str(sorted(named_bytes)) if named_bytes else ''}; the fault is in "
            f"{sorted(case.keys) or ''} {('bytes ' + str(sorted(case.offsets)[:6])) if case.offsets else ''}")


def accept_problem(fmt: str, obj) -> str | None:
    """Why an accepted result breaks the rules, or None."""
    from rtedit.motion.kinematics import positions
    from rtedit.motion.motion import Motion
    from rtedit.motion.point_motion import PointMotion
    with np.errstate(all="ignore"):
        if isinstance(obj, Motion):
            p = positions(obj)
            if not np.isfinite(p).all():
                return f"accepted a motion whose forward kinematics are not finite ({_first_bad(p)})"
            return None
        if isinstance(obj, PointMotion):
            if np.isinf(obj.positions).any():
                return "accepted point data with infinite positions"
            return None
        if fmt == "model":
            return _model_problem(obj)
        if fmt == "project":
            return _project_problem(obj)
    return f"accepted as {type(obj).__name__}"


def _first_bad(p: np.ndarray) -> str:
    f, j = (int(i[0]) for i in np.nonzero(~np.isfinite(p).all(axis=-1)))
    return f"frame {f}, joint {j}: {p[f, j]}"


def _model_problem(model) -> str | None:
    from rtedit.motion.kinematics import positions
    from rtedit.motion.motion import Motion
    fd = model.data_
    motions = [("reference", fd.reference)] + [(f"clip {i} {w}", getattr(c, w)) for i, c in enumerate(fd.clips)
                                               for w in ("original", "motion")]
    for what, m in motions:
        if isinstance(m, Motion) and not np.isfinite(positions(m)).all():
            return f"accepted a model whose {what} has non-finite forward kinematics"
    for what in ("mean_", "mixing_", "sources_", "explained_variance_"):
        if not np.isfinite(getattr(model, what)).all():
            return f"accepted a model whose {what} is not finite"
    if not np.isfinite(fd.positions(model.reconstruction())).all():
        return "accepted a model whose reconstruction has non-finite positions"
    c = model.component_motion(0)
    p = positions(c) if isinstance(c, Motion) else getattr(c, "positions", c)
    if not np.isfinite(np.asarray(p)).all():
        return "accepted a model whose first component motion is not finite"
    return None


def _project_problem(project) -> str | None:
    from rtedit.edit.settings import Settings
    d = {"settings": project.settings.to_dict(), "edits": project.edits.to_list(), "inputs": project.inputs}
    try:
        json.dumps(d, allow_nan=False)
    except ValueError as e:
        return f"accepted a project that does not write back as JSON ({e})"
    if Settings.from_dict(json.loads(json.dumps(d["settings"]))) != project.settings:
        return "accepted settings that do not round-trip"
    return None


@dataclass
class Result:
    fmt: str
    index: int
    description: str
    status: str            # accepted, typed, other, place, accept, slow, memory, crash
    message: str = ""
    seconds: float = 0.0
    where: str = ""
    rss_mb: float = 0.0

    @property
    def failed(self) -> bool:
        return self.status not in ("accepted", "typed")

    def line(self) -> str:
        return (f"{self.fmt} case {self.index} [{self.description[:160]}]: {self.status}: {self.message[:300]}"
                + (f" ({self.where})" if self.where else ""))


def peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def run_case(case: Case, folder: Path, slow_seconds: float = SLOW_SECONDS) -> Result:
    """Write, read and judge one case."""
    path = str(Path(folder) / ("case" + case.suffix))
    with open(path, "wb") as f:
        f.write(case.data)
    before = peak_rss_mb()
    t0 = time.perf_counter()
    from rtedit.errors import RteditError
    status, message, where = "accepted", "", ""
    try:
        try:
            obj = read(case.fmt, path)
        finally:
            seconds = time.perf_counter() - t0
    except RteditError as e:
        status, message = "typed", str(e)
        problem = place_problem(case, message, path)
        if problem:
            status, message = "place", f"{problem}: {message}"
    except Exception as e:  # the harness sorts what escaped; a reader must not let it
        status, message, where = "other", f"{type(e).__name__}: {str(e)[:300]}", _where(e)
    else:
        try:
            problem = accept_problem(case.fmt, obj)
        except Exception as e:  # an accepted file that breaks what uses it
            problem, where = f"accepted, then {type(e).__name__}: {str(e)[:300]}", _where(e)
        if problem:
            status, message = "accept", problem
    jump = peak_rss_mb() - before
    if seconds > slow_seconds and status in ("accepted", "typed"):
        status, message = "slow", f"{seconds:.2f} s ({status}: {message[:200]})"
    elif jump > MEMORY_JUMP_MB and status in ("accepted", "typed"):
        status, message = "memory", f"peak memory rose by {jump:.0f} MB ({status}: {message[:200]})"
    return Result(case.fmt, case.index, case.description, status, message.replace(path, "<file>"), seconds,
                  where, jump)


def _where(e: BaseException) -> str:
    frames = traceback.extract_tb(e.__traceback__)
    ours = [f for f in frames if "rtedit" in f.filename and "fuzz_mutations" not in f.filename]
    last = frames[-1] if frames else None
    parts = []
    if ours:
        parts.append(f"{_short(ours[-1].filename)}:{ours[-1].lineno} in {ours[-1].name}")
    if last is not None and (not ours or last is not ours[-1]):
        parts.append(f"raised at {_short(last.filename)}:{last.lineno} in {last.name}")
    return "; ".join(parts)


def _short(filename: str) -> str:
    i = filename.rfind("rtedit/")
    return filename[i:] if i >= 0 else os.path.basename(filename)


def normalise(message: str) -> str:
    """A message with paths, numbers and quoted found-tokens replaced, for counting kinds of messages."""
    m = re.sub(r"(?<![\w\-.])(?:/[^\s:'\"]+)+", "<path>", message)
    m = re.sub(r"found (?:'[^']*'|\"[^\"]*\"|b'[^']*')", "found '…'", m)
    m = re.sub(r"(?<![\w\-.])[-+]?(?:\d+\.?\d*|\.\d+)(?:e[-+]?\d+)?", "N", m)
    return m[:200]


# ----------------------------------------------------------------------------------------------- worker


class CaseHang(BaseException):
    """A case ran past :data:`HANG_SECONDS` (not an Exception, so no reader's handler takes it)."""


def run_cases(fmt: str, seed: int, start: int, count: int, folder: Path, mocap: Path | None, out) -> None:
    """Make bases, then run cases ``start .. start + count`` writing a JSON line for each (and 'begin' lines
    before each, so that a native crash names its case)."""
    bases = make_bases(folder, (fmt,), mocap)
    from rtedit.io import load  # noqa: F401  (import time is not a case's time)
    baseline = _baseline(fmt, bases, folder)
    out.write(json.dumps({"setup": True, "rss_mb": peak_rss_mb(), "baseline_s": baseline}) + "\n")
    out.flush()
    import signal

    def hang(signum, frame):
        raise CaseHang()

    signal.signal(signal.SIGALRM, hang)
    for i in range(start, start + count):
        case = make_case(fmt, bases, seed, i)
        out.write(json.dumps({"begin": i, "description": case.description[:200]}) + "\n")
        out.flush()
        signal.setitimer(signal.ITIMER_REAL, HANG_SECONDS)
        try:
            r = run_case(case, folder)
        except CaseHang:
            r = Result(fmt, i, case.description, "hang", f"still reading after {HANG_SECONDS:g} s")
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        out.write(json.dumps(r.__dict__) + "\n")
        out.flush()
    out.write(json.dumps({"done": True, "rss_mb": peak_rss_mb()}) + "\n")
    out.flush()


def _baseline(fmt: str, bases: dict, folder: Path) -> float:
    """Median over the base files of the best of five reads of each unmutated file (after one warm-up read)."""
    times = []
    for base in bases[fmt]:
        path = str(Path(folder) / ("baseline" + SUFFIX[fmt]))
        Path(path).write_bytes(base.data)
        read(fmt, path)   # the first read imports the reader (ezc3d for C3D): not counted
        best = math.inf
        for _ in range(5):
            t = time.perf_counter()
            obj = read(fmt, path)
            best = min(best, time.perf_counter() - t)
        problem = accept_problem(fmt, obj)
        if problem:
            raise AssertionError(f"the unmutated {fmt} file {base.name} breaks the rules: {problem}")
        times.append(best)
    return float(np.median(times))


def run_worker(fmt: str, seed: int, start: int, count: int, folder: Path, mocap: Path | None, *,
               timeout: float = 600.0):
    """Run cases in worker processes, starting a new one after each crash or hang.

    Returns
    -------
    results : list of Result
        One per case, a crash or hang counted as a failed result of its case.
    setup : dict
        The first worker's figures: ``rss_mb`` after setup, ``baseline_s``.
    peak_mb : float
        The largest peak resident memory a worker reported.
    """
    import subprocess
    results, setup, peak, at = [], {}, 0.0, start
    end = start + count
    while at < end:
        cmd = worker_command(fmt, seed, at, end - at, folder, mocap)
        try:
            run = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, check=False)
            out, code = run.stdout, run.returncode
            err = run.stderr
        except subprocess.TimeoutExpired as e:
            out = e.stdout.decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
            code, err = "killed after a timeout", ""
        got, first_setup, done, crashed = parse_worker_output(out, code, fmt, at, end - at)
        setup = setup or first_setup
        results += got
        if done is not None:
            peak = max(peak, done["rss_mb"])
            break
        if crashed.description == "(before its first case)" and not got:
            raise RuntimeError(f"the {fmt} worker failed before its first case:\n{err[-3000:]}")
        crashed.where = err.strip().splitlines()[-1][:300] if err.strip() else ""
        results.append(crashed)
        at = crashed.index + 1
    return results, setup, peak


def worker_command(fmt: str, seed: int, start: int, count: int, folder: Path, mocap: Path | None) -> list:
    cmd = [sys.executable, str(Path(__file__).resolve()), "worker", fmt, "--seed", str(seed), "--start",
           str(start), "--count", str(count), "--folder", str(folder)]
    if mocap is not None:
        cmd += ["--mocap", str(mocap)]
    return cmd


def parse_worker_output(text: str, returncode: int, fmt: str, start: int, count: int):
    """Results, setup figures and the case a crashed worker was on (None if it finished)."""
    results, setup, begun, done = [], {}, None, None
    for line in text.splitlines():
        try:
            d = json.loads(line)
        except ValueError:
            continue
        if "setup" in d:
            setup = d
        elif "begin" in d:
            begun = (d["begin"], d["description"])
        elif "done" in d:
            done = d
        else:
            results.append(Result(**d))
            begun = None
    crashed = None
    if done is None:
        i, desc = begun if begun is not None else (start + len(results), "(before its first case)")
        crashed = Result(fmt, i, desc, "crash", f"the reading process died (exit code {returncode})")
    return results, setup, done, crashed


def main(argv=None) -> int:
    import argparse
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    w = sub.add_parser("worker")
    w.add_argument("fmt", choices=FORMATS)
    w.add_argument("--seed", type=int, default=0)
    w.add_argument("--start", type=int, default=0)
    w.add_argument("--count", type=int, default=100)
    w.add_argument("--folder", required=True)
    w.add_argument("--mocap")
    s = sub.add_parser("show")
    s.add_argument("fmt", choices=FORMATS)
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--index", type=int, required=True)
    s.add_argument("--folder", default=None)
    s.add_argument("--mocap", default=str(Path(__file__).resolve().parent.parent.parent / "shared" / "data" / "mocap"))
    s.add_argument("--write", help="write the mutated file here")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    if args.command == "worker":
        run_cases(args.fmt, args.seed, args.start, args.count, Path(args.folder),
                  Path(args.mocap) if args.mocap else None, sys.stdout)
        return 0
    import tempfile
    folder = Path(args.folder or tempfile.mkdtemp(prefix="fuzz-show-"))
    bases = make_bases(folder, (args.fmt,), Path(args.mocap))
    case = make_case(args.fmt, bases, args.seed, args.index)
    print(case.description)
    if args.write:
        Path(args.write).write_bytes(case.data)
    r = run_case(case, folder)
    print(r.line())
    return 0


if __name__ == "__main__":
    sys.exit(main())
