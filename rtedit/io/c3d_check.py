"""Check a C3D file's header and parameter section before ezc3d reads it.

ezc3d trusts every count and offset in a file: a flipped byte can make it
allocate gigabytes (a negative description length becomes a 4 GB string), loop
for minutes (a parameter with seven dimensions of 255), read past the end of a
vector and crash the process (``ANALOG:SCALE`` shorter than ``ANALOG:USED``,
an empty ``POINT:USED``). :func:`check_c3d` walks the same structure in pure
Python, reading only the header and the parameter section, and raises
:class:`~rtedit.errors.PointFileError` naming the byte or the header word at
fault unless every count is sane, every pointer stays inside the parameter
section and moves forward, the header and the ``POINT``/``ANALOG``/``ROTATION``
parameters agree, and the data block they describe fits in the file. A file
that passes makes ezc3d allocate about as much as the file holds.

Layout (C3D user guide, c3d.org; ezc3d's reader): the file is 512-byte blocks.
Header block, 16-bit words numbered from 1 as in the guide:

====  =======================================================
byte  0: block of the parameter section (1-based), 1: key 0x50
w2    number of 3D points per frame
w3    analog measurements per frame (channels x samples)
w4-5  first and last frame (1-based)
w7-8  scale factor, a float: negative means float data
w9    first block of the data section (1-based)
w10   analog samples per 3D frame
w11-12  3D frame rate (float)
====  =======================================================

Parameter section: byte 2 = number of blocks, byte 3 = processor type
84 (Intel, little-endian IEEE floats), 85 (DEC: little-endian integers, VAX
floats) or 86 (MIPS/SGI, big-endian). Then records: int8 name length
(negative = locked, 0 = end), int8 id (negative = group, positive = parameter
of that group), the name, uint16 offset from that field to the next record
(0 = last). Groups then have an int8 description length and the description;
parameters an int8 type (-1 char, 1 byte, 2 int16, 4 float), int8 number of
dimensions (0 = scalar), one byte per dimension, the values, then the
description length and description.
"""

from __future__ import annotations

import math
import os
import struct
from dataclasses import dataclass, field

from rtedit.errors import PointFileError

BLOCK = 512
KEY = 0x50
PROCESSORS = {84: "Intel", 85: "DEC", 86: "MIPS"}
TYPE_SIZES = {-1: 1, 1: 1, 2: 2, 4: 4}
MAX_DIMENSIONS = 7
# Upper bound on the product of a parameter's dimensions with zeros counted as
# one: ezc3d loops over every index, even when another dimension is 0 and the
# parameter holds no bytes. A full parameter section (255 blocks) holds 130560
# bytes, so no real parameter comes near.
MAX_INDEXES = 1 << 17
MAX_ROTATION_RATIO = 1000


@dataclass(frozen=True)
class Parameter:
    """One parameter record as the file states it."""

    group: str
    name: str
    offset: int  # byte of the record's first byte
    type: int  # -1 char, 1 byte, 2 int16, 4 float
    dims: tuple
    values: list  # numbers, or strings for type -1 (as ezc3d joins them)

    @property
    def where(self) -> str:
        return f"byte {self.offset}: parameter {self.group}:{self.name}"


@dataclass(frozen=True)
class C3DLayout:
    """What a checked file holds, as ezc3d will read it."""

    size: int
    processor: str
    n_points: int
    n_frames: int
    n_analogs: int
    analog_samples: int  # analog samples per 3D frame
    is_float: bool
    frame_rate: float
    data_start: int  # byte offset of the first frame
    frame_bytes: int
    parameters: dict = field(repr=False)  # (GROUP, NAME) -> Parameter

    def point_offset(self, frame: int, point: int) -> int:
        """Byte offset of a point's x coordinate."""
        per_point = 16 if self.is_float else 8
        return self.data_start + frame * self.frame_bytes + point * per_point


class _Reader:
    """Numbers of the file's processor type, read at byte offsets of a buffer."""

    def __init__(self, buf: bytes, processor: int):
        self.buf = buf
        self.processor = processor
        self.endian = ">" if processor == 86 else "<"

    def int8(self, pos: int) -> int:
        return struct.unpack_from("b", self.buf, pos)[0]

    def uint8(self, pos: int) -> int:
        return self.buf[pos]

    def int16(self, pos: int) -> int:
        return struct.unpack_from(self.endian + "h", self.buf, pos)[0]

    def uint16(self, pos: int) -> int:
        return struct.unpack_from(self.endian + "H", self.buf, pos)[0]

    def float32(self, pos: int) -> float:
        b = self.buf[pos:pos + 4]
        if self.processor == 85:
            # VAX F-float, converted as ezc3d does: swap the 16-bit halves and
            # take 1 from the exponent byte (VAX's bias is 2 more than IEEE's).
            b = bytes((b[2], b[3], b[0], b[1] - 1 if b[1] else 0))
            return struct.unpack("<f", b)[0]
        return struct.unpack(self.endian + "f", b)[0]


def _fail(path, message: str):
    raise PointFileError(message, path)


def _word(n: int) -> int:
    """Byte offset of header word ``n`` (1-based, as in the C3D guide)."""
    return 2 * (n - 1)


def check_c3d(path) -> C3DLayout:
    """Validate a C3D file's structure; return its layout or raise PointFileError.

    Reads the header block and the parameter section only, never the data.
    """
    try:
        with open(path, "rb") as f:
            size = os.fstat(f.fileno()).st_size
            head = f.read(BLOCK)
            if size < BLOCK:
                _fail(path, f"the file is {size} bytes, shorter than the {BLOCK}-byte C3D header")
            return _check(path, f, size, head)
    except OSError as e:
        raise PointFileError(f"cannot read file: {e.strerror or e}", path) from None


def _check(path, f, size: int, head: bytes) -> C3DLayout:
    param_block = head[0]
    if head[1] != KEY:
        _fail(path, f"byte 1: expected the C3D key 0x50, found 0x{head[1]:02x}")
    if param_block == 0:
        _fail(path, "byte 0: the parameter section's block number is 0 "
                    "(a C3D file starts with it; zero padding before the header is not supported)")
    if param_block == 1:
        _fail(path, "byte 0: the parameter section's block number is 1, which is the header block")
    pstart = (param_block - 1) * BLOCK
    if pstart + 4 > size:
        _fail(path, f"byte 0: the parameter section at block {param_block} (byte {pstart}) "
                    f"is past the end of the file ({size} bytes)")
    f.seek(pstart)
    phead = f.read(4)
    processor = phead[3]
    if processor not in PROCESSORS:
        _fail(path, f"byte {pstart + 3}: processor type {processor}, expected 84 (Intel), "
                    "85 (DEC) or 86 (MIPS)")
    n_blocks = phead[2]
    if n_blocks == 0:
        _fail(path, f"byte {pstart + 2}: the parameter section is 0 blocks long")
    pend = pstart + n_blocks * BLOCK
    if pend > size:
        _fail(path, f"byte {pstart + 2}: {n_blocks} parameter blocks from byte {pstart} end at byte "
                    f"{pend}, past the end of the file ({size} bytes)")
    f.seek(pstart)
    section = f.read(n_blocks * BLOCK)
    hdr = _Reader(head, processor)
    params = _walk_parameters(path, _Reader(section, processor), pstart)

    # --- header words ---
    n_points_h = hdr.uint16(_word(2))
    n_meas_h = hdr.uint16(_word(3))
    first_h = hdr.uint16(_word(4))
    last_h = hdr.uint16(_word(5))
    scale_h = hdr.float32(_word(7))
    data_block = hdr.uint16(_word(9))
    spf_h = hdr.uint16(_word(10))
    rate_h = hdr.float32(_word(11))
    if not math.isfinite(scale_h) or scale_h == 0:
        _fail(path, f"header words 7-8 (scale factor) hold {scale_h}, expected a non-zero number "
                    "(negative for float data)")
    if not math.isfinite(rate_h) or rate_h <= 0:
        _fail(path, f"header words 11-12 (frame rate) hold {rate_h}, expected a positive number")
    # ezc3d: both are 1-based, but a first frame of 0 means the writer forgot.
    first = first_h - 1 if first_h else 0
    last = last_h - 1 if (last_h and first_h) else last_h
    if last < first:
        _fail(path, f"header words 4-5 (first and last frame) are {first_h} and {last_h}: "
                    "the last frame comes before the first")
    n_frames_h = last - first + 1
    if data_block == 0:
        _fail(path, "header word 9 (data start block) is 0; blocks count from 1")
    param_end_block = param_block + n_blocks  # first block after the parameters
    if data_block < param_end_block:
        _fail(path, f"header word 9 (data start block) is {data_block}, inside the parameter section "
                    f"(blocks {param_block}-{param_end_block - 1})")
    data_start = (data_block - 1) * BLOCK
    if data_start > size:
        _fail(path, f"header word 9 (data start block) is {data_block}: byte {data_start} is past the "
                    f"end of the file ({size} bytes)")
    is_float = scale_h < 0

    # --- POINT group against the header ---
    if not any(g == "POINT" for g, _ in params):
        _fail(path, f"{params.end}, and there is no POINT group")
    used = _scalar(path, params, "POINT", "USED", (2,), required=True)
    if used < 0:
        _fail(path, f"{params['POINT', 'USED'].where} is {used}, expected a count of points")
    if used != n_points_h:
        _fail(path, f"{params['POINT', 'USED'].where} is {used} but header word 2 (number of points) "
                    f"is {n_points_h}")
    if used == 0:
        _fail(path, f"{params['POINT', 'USED'].where} is 0: the file holds no markers")
    rate_p = _scalar(path, params, "POINT", "RATE", (4,), required=True)
    if not math.isfinite(rate_p) or abs(rate_p - rate_h) > 1e-3 * max(1.0, abs(rate_h)):
        _fail(path, f"{params['POINT', 'RATE'].where} is {rate_p} but header words 11-12 (frame rate) "
                    f"hold {rate_h}")
    n_frames = n_frames_h
    if ("POINT", "FRAMES") in params:
        frames_p = _scalar(path, params, "POINT", "FRAMES", (1, 2, 4))
        if not math.isfinite(frames_p):
            _fail(path, f"{params['POINT', 'FRAMES'].where} is {frames_p}")
        frames_p = int(frames_p)
        if frames_p < 0 and params["POINT", "FRAMES"].type == 2:
            frames_p &= 0xFFFF  # ezc3d reads a negative int16 count as unsigned
        if frames_p < 0:
            _fail(path, f"{params['POINT', 'FRAMES'].where} is {frames_p}, expected a count of frames")
        # The header's last frame is a 16-bit word: it saturates on long takes.
        if frames_p and frames_p != n_frames_h and not (last_h == 0xFFFF and frames_p > n_frames_h):
            _fail(path, f"{params['POINT', 'FRAMES'].where} is {frames_p} but header words 4-5 "
                        f"(first and last frame, {first_h} and {last_h}) make {n_frames_h} frames")
        if frames_p:
            n_frames = frames_p  # ezc3d takes the parameter
    if ("POINT", "DATA_START") in params:
        ds_p = _scalar(path, params, "POINT", "DATA_START", (2,))
        if ds_p & 0xFFFF != data_block:
            _fail(path, f"{params['POINT', 'DATA_START'].where} is {ds_p} but header word 9 "
                        f"(data start block) is {data_block}")
    scale_p = _scalar(path, params, "POINT", "SCALE", (4,), required=True)
    if not math.isfinite(scale_p) or scale_p == 0 or (scale_p < 0) != is_float:
        _fail(path, f"{params['POINT', 'SCALE'].where} is {scale_p} but header words 7-8 (scale factor) "
                    f"hold {scale_h}; they must agree on float (negative) or integer data")

    # --- ANALOG group against the header ---
    n_analogs = 0
    if any(g == "ANALOG" for g, _ in params):
        if ("ANALOG", "USED") in params:
            n_analogs = _scalar(path, params, "ANALOG", "USED", (2,))
            if n_analogs < 0:
                _fail(path, f"{params['ANALOG', 'USED'].where} is {n_analogs}, expected a count of channels")
        # ezc3d reads these first values whether or not there are analogs
        _scalar(path, params, "ANALOG", "GEN_SCALE", (4,))
        arate = _scalar(path, params, "ANALOG", "RATE", (4,), required=n_analogs > 0)
        if not math.isfinite(arate) or arate < 0:
            _fail(path, f"{params['ANALOG', 'RATE'].where} is {arate}, expected a rate in Hz")
        # ezc3d replaces header word 10 by ANALOG:RATE / POINT:RATE, truncated, unless
        # POINT:RATE is below 1 Hz or a SHADOW file leaves ANALOG:RATE unset.
        spf = spf_h
        if int(rate_p) != 0 and not (spf_h == 1 and any(g == "SHADOW" for g, _ in params)):
            spf = int(arate / rate_p)
        if n_analogs and spf != spf_h:
            _fail(path, f"{params['ANALOG', 'RATE'].where} is {arate}, {spf} samples per frame at "
                        f"{rate_p:g} Hz, but header word 10 (analog samples per frame) is {spf_h}")
        if n_frames * spf > size:  # ezc3d makes every (empty) sample even without channels
            _fail(path, f"{params['ANALOG', 'RATE'].where} is {arate}: {spf} analog samples in each of "
                        f"{n_frames} frames, more than the file's {size} bytes could hold")
        if n_analogs:  # ezc3d reads a scale and an offset for each channel without a bound
            for name, types in (("SCALE", (4,)), ("OFFSET", (2,))):
                values = _concatenated(path, params, "ANALOG", name, types)
                if len(values) < n_analogs:
                    where = (params["ANALOG", name].where if ("ANALOG", name) in params
                             else f"parameter ANALOG:{name}")
                    _fail(path, f"{where} has {len(values)} values for {n_analogs} channels (ANALOG:USED)")
            if not all(math.isfinite(v) for v in _concatenated(path, params, "ANALOG", "SCALE", (4,))):
                _fail(path, f"{params['ANALOG', 'SCALE'].where} holds a value that is not finite")
    if n_analogs * spf_h != n_meas_h:
        _fail(path, f"header word 3 (analog measurements per frame) is {n_meas_h} but ANALOG:USED "
                    f"({n_analogs}) times header word 10 (analog samples per frame, {spf_h}) is "
                    f"{n_analogs * spf_h}")

    word = 4 if is_float else 2
    frame_bytes = used * 4 * word + n_meas_h * word
    need = n_frames * frame_bytes
    if data_start + need > size:
        _fail(path, f"{n_frames} frames of {used} points and {n_meas_h} analog values need {need} bytes "
                    f"from byte {data_start} (header word 9), but the file ends at byte {size}")

    labels = _concatenated(path, params, "POINT", "LABELS", (-1,))
    if len(labels) < used:
        where = params["POINT", "LABELS"].where if ("POINT", "LABELS") in params else "parameter POINT:LABELS"
        _fail(path, f"{where} names {len(labels)} points but POINT:USED is {used}")

    # --- ROTATION group (ezc3d's extension; ezc3d writes an empty one) ---
    if any(g == "ROTATION" for g, _ in params):
        _check_rotations(path, params, n_frames, rate_p, size)

    if processor == 86:
        _fail(path, f"byte {pstart + 3}: processor type 86 (MIPS, big-endian): the C3D reader "
                    "(ezc3d) does not read such files")
    return C3DLayout(size, PROCESSORS[processor], used, n_frames, n_analogs, spf_h, is_float,
                     float(rate_p), data_start, frame_bytes, params)


def _check_rotations(path, params, n_frames: int, rate: float, size: int) -> None:
    for name in ("USED", "DATA_START"):
        if ("ROTATION", name) not in params:
            _fail(path, f"{params.end}, and the ROTATION group has no {name} parameter")
    used = _scalar(path, params, "ROTATION", "USED", (2,))
    if used < 0:
        _fail(path, f"{params['ROTATION', 'USED'].where} is {used}, expected a count")
    block = _scalar(path, params, "ROTATION", "DATA_START", (2,)) & 0xFFFF
    if ("ROTATION", "RATIO") in params:
        ratio = _scalar(path, params, "ROTATION", "RATIO", (2,))
        where = params["ROTATION", "RATIO"].where
    elif ("ROTATION", "RATE") in params:
        ratio = _scalar(path, params, "ROTATION", "RATE", (4,)) / rate
        where = params["ROTATION", "RATE"].where
    else:
        _fail(path, f"{params.end}, and the ROTATION group has neither RATIO nor RATE")
    if not (math.isfinite(ratio) and 0 <= ratio <= MAX_ROTATION_RATIO):
        _fail(path, f"{where} makes {ratio:g} rotation samples per frame, expected 0 to {MAX_ROTATION_RATIO}")
    if n_frames * int(ratio) > size:  # ezc3d makes every sample, even of no rotations
        _fail(path, f"{where} makes {int(ratio)} rotation samples in each of {n_frames} frames, more than "
                    f"the file's {size} bytes could hold")
    if used:
        if block == 0:
            _fail(path, f"{params['ROTATION', 'DATA_START'].where} is 0; blocks count from 1")
        start = (block - 1) * BLOCK
        need = n_frames * int(ratio) * used * 16 * 4
        if start + need > size:
            _fail(path, f"{params['ROTATION', 'DATA_START'].where}: {used} rotations over {n_frames} frames "
                        f"need {need} bytes from byte {start}, but the file ends at byte {size}")


def _scalar(path, params, group: str, name: str, types, *, required: bool = False):
    """First value of a parameter that ezc3d reads as ``values()[0]``.

    ezc3d indexes element 0 without checking the parameter holds one: an empty
    one makes it read whatever lies in memory there.
    """
    p = params.get((group, name))
    if p is None:
        if required:
            _fail(path, f"{params.end}, and the {group} group has no {name} parameter")
        return 0
    if p.type not in types:
        _fail(path, f"{p.where} has data type {p.type}, expected {' or '.join(map(str, types))}")
    if not p.values:
        _fail(path, f"{p.where} holds no value (dimensions {list(p.dims)})")
    return p.values[0]


def _concatenated(path, params, group: str, name: str, types) -> list:
    """Values of NAME, NAME2, NAME3, ... joined, as ezc3d joins LABELS or SCALE."""
    values = []
    key, i = name, 1
    while (group, key) in params:
        p = params[group, key]
        if p.type not in types:
            _fail(path, f"{p.where} has data type {p.type}, expected {' or '.join(map(str, types))}")
        values += p.values
        i += 1
        key = f"{name}{i}"
    return values


class _Parameters(dict):
    """(GROUP, NAME) -> Parameter, and ``end``: where and why the records end.

    A missing parameter is named with that place: a damaged next-record offset
    of 0 or name length of 0 ends the records early.
    """

    end = ""


def _walk_parameters(path, r: _Reader, pstart: int) -> _Parameters:
    """Every group and parameter record; raise at the first one out of bounds."""
    end = len(r.buf)
    at = lambda i: pstart + i  # file offset of a section offset
    groups = {}  # id -> (name, offset)
    records = []  # (group id, Parameter-like tuple)
    pos = 4
    while True:
        if pos + 2 > end:
            _fail(path, f"byte {at(pos)}: the parameter section ends (byte {at(end)}) without "
                        "a closing record")
        nlen = r.int8(pos)
        if nlen == 0:
            end = f"byte {at(pos)}: the parameter records end here (a name length of 0)"
            break
        gid = r.int8(pos + 1)
        kind = "group" if gid < 0 else "parameter"
        if gid == 0:
            _fail(path, f"byte {at(pos + 1)}: record has group id 0 (groups are -1..-127, "
                        "their parameters 1..127)")
        name_end = pos + 2 + abs(nlen)
        if name_end + 3 > end:
            _fail(path, f"byte {at(pos)}: a {kind} name of {abs(nlen)} characters runs past the end "
                        f"of the parameter section (byte {at(end)})")
        raw = r.buf[pos + 2:name_end]
        bad = next((b for b in raw if not 0x20 < b < 0x7F), None)
        if bad is not None:
            i = raw.index(bad)
            _fail(path, f"byte {at(pos + 2 + i)}: {kind} name {raw[:i].decode('ascii')!r}... "
                        f"(of {abs(nlen)} characters) holds byte 0x{bad:02x}, not a printable "
                        "ASCII character")
        name = raw.decode("ascii")  # as written: ezc3d matches names case-sensitively
        off_pos = name_end
        offset = r.uint16(off_pos)
        nxt = off_pos + offset if offset else 0
        q = off_pos + 2
        what = f"group {name}" if gid < 0 else f"parameter {name} (group id {gid})"
        if gid < 0:
            dims, ptype, values = (), 0, []
        else:
            ptype = r.int8(q)
            if ptype not in TYPE_SIZES:
                _fail(path, f"byte {at(q)}: parameter {name} has data type {ptype}, expected -1 (char), "
                            "1 (byte), 2 (int16) or 4 (float)")
            nd = r.int8(q + 1)
            if not 0 <= nd <= MAX_DIMENSIONS:
                _fail(path, f"byte {at(q + 1)}: parameter {name} has {nd} dimensions, expected 0 to "
                            f"{MAX_DIMENSIONS}")
            if nd == 0 and ptype == -1:
                _fail(path, f"byte {at(q + 1)}: character parameter {name} has no dimensions")
            if q + 2 + nd > end:
                _fail(path, f"byte {at(q + 2)}: parameter {name}'s dimensions run past the end of the "
                            f"parameter section (byte {at(end)})")
            dims = tuple(r.buf[q + 2:q + 2 + nd]) if nd else (1,)
            indexes = math.prod(max(d, 1) for d in dims)
            if indexes > MAX_INDEXES:
                _fail(path, f"byte {at(q + 2)}: parameter {name} has dimensions {list(dims)} "
                            f"({indexes} indexes, more than {MAX_INDEXES})")
            count = math.prod(dims)
            q += 2 + nd
            nbytes = count * TYPE_SIZES[ptype]
            if q + nbytes + 1 > end:
                _fail(path, f"byte {at(q)}: parameter {name} has dimensions {list(dims)}: {nbytes} bytes "
                            f"of values run past the end of the parameter section (byte {at(end)})")
            values = _values(r, q, ptype, dims, count)
            q += nbytes
        dlen = r.int8(q)
        if dlen < 0:
            _fail(path, f"byte {at(q)}: {what} has a description length of "
                        f"{dlen}")
        rec_end = q + 1 + dlen
        if rec_end > end:
            _fail(path, f"byte {at(q)}: {what}'s description of {dlen} "
                        f"characters runs past the end of the parameter section (byte {at(end)})")
        # ezc3d (without ignore_bad_formatting) wants the next record right here.
        if nxt and nxt != rec_end:
            _fail(path, f"byte {at(off_pos)}: {what} says the next record is "
                        f"at byte {at(nxt)}, but this record ends at byte {at(rec_end)}")
        if gid < 0:
            if -gid in groups:
                _fail(path, f"byte {at(pos + 1)}: group {name} reuses id {gid} of group "
                            f"{groups[-gid][0]} (byte {groups[-gid][1]})")
            if any(g[0] == name for g in groups.values()):
                _fail(path, f"byte {at(pos)}: a second group is named {name}")
            groups[-gid] = (name, at(pos))
        else:
            records.append((gid, name, at(pos), ptype, dims, values))
        if not nxt:
            end = (f"byte {at(off_pos)}: the parameter records end here ({what} gives 0 as the "
                   "offset of the next record)")
            break
        pos = nxt
    params = _Parameters()
    params.end = end
    for gid, name, offset, ptype, dims, values in records:
        if gid not in groups:
            _fail(path, f"byte {offset}: parameter {name} belongs to group id {gid}, which no group "
                        "record defines")
        gname = groups[gid][0]
        params[gname, name] = Parameter(gname, name, offset, ptype, dims, values)
    return params


def _values(r: _Reader, q: int, ptype: int, dims: tuple, count: int) -> list:
    if ptype == -1:
        raw = r.buf[q:q + count].replace(b"\0", b"")  # ezc3d drops NULs
        width = dims[0]
        if len(dims) == 1:
            return [raw.decode("latin-1").rstrip(" ")] if width else []
        data = r.buf[q:q + count]
        n = count // width if width else math.prod(dims[1:])
        return [data[i * width:(i + 1) * width].replace(b"\0", b"").decode("latin-1").rstrip(" ")
                for i in range(n)]
    if ptype == 1:
        return list(struct.unpack_from(f"{count}b", r.buf, q))
    if ptype == 2:
        return list(struct.unpack_from(f"{r.endian}{count}h", r.buf, q))
    return [r.float32(q + 4 * i) for i in range(count)]
