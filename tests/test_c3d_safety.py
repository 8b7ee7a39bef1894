"""Damaged C3D files give PointFileError naming the byte or header word, never a crash (issue 10).

Test files are written by ezc3d itself, then damaged by hand or by a seeded
byte-flip fuzz. The fuzz runs in a subprocess (this file run as a script) that
forks one child per file with an address-space cap and an alarm, so that a
segfault, an abort, a runaway allocation or a hang fails the test with the case
named instead of killing pytest or swapping the machine.
"""

from __future__ import annotations

import json
import math
import os
import struct
import subprocess
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from rtedit.errors import PointFileError
from rtedit.io import load
from rtedit.io.c3d_check import check_c3d

REPO = Path(__file__).resolve().parent.parent


def write_c3d(path, n_frames=10, n_points=4, n_analogs=0, spf=2, fps=120.0, gaps=False, seed=0):
    """Write a C3D with ezc3d; return the positions it holds, (frames, points, 3), NaN at gaps."""
    import ezc3d
    rng = np.random.default_rng(seed)
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [fps]
    c["parameters"]["POINT"]["LABELS"]["value"] = [f"M{i}" for i in range(n_points)]
    c["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    data = np.ones((4, n_points, n_frames))
    data[:3] = rng.normal(size=(3, n_points, n_frames)) * 100
    if gaps:
        data[3, 0, 1:3] = -1
        data[:3, 0, 1:3] = np.nan
    c["data"]["points"] = data
    if n_analogs:
        c["parameters"]["ANALOG"]["RATE"]["value"] = [fps * spf]
        c["parameters"]["ANALOG"]["LABELS"]["value"] = [f"A{i}" for i in range(n_analogs)]
        c["data"]["analogs"] = rng.normal(size=(1, n_analogs, n_frames * spf))
    c.write(str(path))
    return np.transpose(data[:3], (2, 1, 0)).astype(np.float32).astype(np.float64)


SIZES = {
    "1x1": dict(n_frames=1, n_points=1),
    "small": dict(n_frames=10, n_points=4),
    "analogs+gaps": dict(n_frames=120, n_points=12, n_analogs=4, spf=2, gaps=True, seed=1),
    "face": dict(n_frames=300, n_points=60, gaps=True, seed=2),
    "many-analogs": dict(n_frames=50, n_points=6, n_analogs=8, spf=10, seed=3),
    "300-points": dict(n_frames=3, n_points=300, seed=4),  # LABELS2 past 255 points
}


def _ezc3d_positions(path):
    """Positions as read_c3d made them before the checks: ezc3d's points, gaps NaN."""
    import ezc3d
    c = ezc3d.c3d(str(path))
    pos = np.transpose(np.asarray(c["data"]["points"], dtype=np.float64)[:3], (2, 1, 0))
    gaps = np.transpose(np.asarray(c["data"]["meta_points"]["residuals"]), (2, 1, 0))[..., 0] < 0
    pos[gaps] = np.nan
    return pos


@pytest.mark.parametrize("name", list(SIZES))
def test_valid_files_still_read_identically(tmp_path, name):
    kw = SIZES[name]
    path = tmp_path / f"{name}.c3d"
    expected = write_c3d(path, **kw)
    layout = check_c3d(path)
    assert (layout.n_frames, layout.n_points, layout.n_analogs) == (kw["n_frames"], kw["n_points"],
                                                                     kw.get("n_analogs", 0))
    q = load(path)
    np.testing.assert_array_equal(q.positions, _ezc3d_positions(path))
    np.testing.assert_allclose(q.positions, expected, rtol=0, atol=0)  # float32 as written, NaN at gaps
    assert q.fps == 120.0 and q.units == "mm"
    assert q.names == tuple(f"M{i}" for i in range(kw["n_points"]))


# --- hand-made damage -------------------------------------------------------------------------

def _small(tmp_path, **kw):
    path = tmp_path / "x.c3d"
    write_c3d(path, **{"n_frames": 10, "n_points": 4, **kw})
    return path


def _patch(path, offset, fmt, *values):
    b = bytearray(path.read_bytes())
    struct.pack_into(fmt, b, offset, *values)
    path.write_bytes(bytes(b))


def _record(path, group, name):
    """Byte offsets in a parameter record: start, next-offset field, type, dimension count."""
    p = check_c3d(path).parameters[group, name]
    off = p.offset + 2 + len(name)
    return {"start": p.offset, "next": off, "type": off + 2, "ndims": off + 3, "dims": off + 4}


FORK = sys.platform.startswith("linux")  # fork, RLIMIT_AS and /proc


def _refused(path, pattern):
    """load() raises PointFileError for ``path`` whose message (without the path) matches.

    It runs in a forked child where it can: should the checks let a file
    through that crashes ezc3d, this test fails alone instead of killing pytest.
    """
    import re
    if FORK:
        res = _run_one(str(path), 20, 1 << 30, load)
        assert res["kind"] == "typed", res
        assert res["path"] == str(path)
        message = res["msg"]
    else:
        with pytest.raises(PointFileError) as e:
            load(path)
        assert e.value.path == str(path)
        message = e.value.message
    assert re.search(pattern, message), message
    return message


def test_point_count_huge(tmp_path):
    path = _small(tmp_path)
    used = _record(path, "POINT", "USED")["start"]
    _patch(path, 2, "<H", 0xFFFF)
    _refused(path, rf"^byte {used}: parameter POINT:USED is 4 but header word 2 \(number of points\) is 65535$")


def test_point_count_huge_in_header_and_parameter(tmp_path):
    path = _small(tmp_path)
    _patch(path, _record(path, "POINT", "USED")["dims"], "<h", 30000)
    _patch(path, 2, "<H", 30000)
    _refused(path, r"^10 frames of 30000 points and 0 analog values need 4800000 bytes from byte 1536 "
                   r"\(header word 9\), but the file ends at byte 2560$")


def test_point_count_negative_in_parameter(tmp_path):
    path = _small(tmp_path)
    _patch(path, _record(path, "POINT", "USED")["dims"], "<h", -1)
    _refused(path, r"parameter POINT:USED is -1, expected a count of points")


def test_frame_range_inverted(tmp_path):
    path = _small(tmp_path)
    _patch(path, 6, "<HH", 10, 3)  # words 4-5
    _refused(path, r"^header words 4-5 \(first and last frame\) are 10 and 3: the last frame comes before "
                   r"the first$")


def test_frame_range_huge(tmp_path):
    path = _small(tmp_path)
    frames = _record(path, "POINT", "FRAMES")
    _patch(path, 8, "<H", 65000)
    _refused(path, rf"^byte {frames['start']}: parameter POINT:FRAMES is 10 but header words 4-5 \(first and "
                   r"last frame, 1 and 65000\) make 65000 frames$")
    _patch(path, frames["dims"], "<H", 65000)
    _refused(path, r"^65000 frames of 4 points .* need 4160000 bytes from byte 1536 \(header word 9\), "
                   r"but the file ends at byte 2560$")


def test_data_start_past_end(tmp_path):
    path = _small(tmp_path)
    _patch(path, 16, "<H", 60000)  # word 9
    _refused(path, r"^header word 9 \(data start block\) is 60000: byte 30719488 is past the end of the "
                   r"file \(2560 bytes\)$")


def test_data_start_inside_parameters(tmp_path):
    path = _small(tmp_path)
    _patch(path, 16, "<H", 2)
    _refused(path, r"^header word 9 \(data start block\) is 2, inside the parameter section \(blocks 2-3\)$")


def test_parameter_block_past_end(tmp_path):
    path = _small(tmp_path)
    _patch(path, 0, "B", 200)
    _refused(path, r"^byte 0: the parameter section at block 200 \(byte 101888\) is past the end of the "
                   r"file \(2560 bytes\)$")


def test_parameter_block_count_past_end(tmp_path):
    path = _small(tmp_path)
    _patch(path, 514, "B", 9)
    _refused(path, r"^byte 514: 9 parameter blocks from byte 512 end at byte 5120, past the end of the "
                   r"file \(2560 bytes\)$")


def test_processor_type_unknown(tmp_path):
    path = _small(tmp_path)
    _patch(path, 515, "B", 170)
    _refused(path, r"^byte 515: processor type 170, expected 84 \(Intel\), 85 \(DEC\) or 86 \(MIPS\)$")


@pytest.mark.parametrize("dims", [[255] * 7, [0] + [255] * 6])
def test_parameter_dimension_product_huge(tmp_path, dims):
    # With a 0 the parameter holds no bytes, but ezc3d still walks 255**6 indexes.
    path = _small(tmp_path)
    r = _record(path, "POINT", "LABELS")
    _patch(path, r["ndims"], "b", 7)
    _patch(path, r["dims"], "7B", *dims)
    _refused(path, rf"^byte {r['dims']}: parameter LABELS has dimensions \[{', '.join(map(str, dims))}\] "
                   rf"\({255 ** 6 * max(dims[0], 1)} indexes, more than 131072\)$")


def test_parameter_dimension_count_negative(tmp_path):
    path = _small(tmp_path)
    r = _record(path, "POINT", "RATE")
    _patch(path, r["ndims"], "b", -3)
    _refused(path, rf"^byte {r['ndims']}: parameter RATE has -3 dimensions, expected 0 to 7$")


def test_character_parameter_without_dimensions(tmp_path):
    path = _small(tmp_path)
    r = _record(path, "POINT", "UNITS")
    _patch(path, r["ndims"], "b", 0)
    _refused(path, rf"^byte {r['ndims']}: character parameter UNITS has no dimensions$")


def test_description_length_negative(tmp_path):
    # ezc3d made this a string of 4294967295 characters (read as unsigned).
    path = _small(tmp_path)
    r = _record(path, "POINT", "SCALE")
    desc = r["dims"] + 4  # scalar float: no dimension bytes, 4 bytes of value
    _patch(path, desc, "b", -1)
    _refused(path, rf"^byte {desc}: parameter SCALE \(group id 1\) has a description length of -1$")


def test_negative_name_lengths_are_locked_records(tmp_path):
    path = tmp_path / "x.c3d"
    expected = write_c3d(path, n_frames=10, n_points=4, n_analogs=2)
    layout = check_c3d(path)
    for p in layout.parameters.values():  # lock every parameter: a legal negative name length
        _patch(path, p.offset, "b", -len(p.name))
    np.testing.assert_allclose(load(path).positions, expected, rtol=0, atol=0)


def test_negative_name_length_running_into_next_records(tmp_path):
    path = _small(tmp_path)
    start = _record(path, "POINT", "USED")["start"]
    _patch(path, start, "b", -128)
    message = _refused(path, r"^byte \d+: parameter name 'USED'\.\.\. \(of 128 characters\) holds byte 0x")
    assert int(message.split(":")[0].split()[1]) > start


def test_next_record_pointer_inside_the_record(tmp_path):
    path = _small(tmp_path)
    r = _record(path, "POINT", "RATE")
    _patch(path, r["next"], "<H", 2)
    _refused(path, rf"^byte {r['next']}: parameter RATE \(group id 1\) says the next record is at byte "
                   rf"{r['next'] + 2}, but this record ends at byte \d+$")


def test_records_ending_early_name_the_place(tmp_path):
    # A next-record offset of 0 (or a name length of 0) ends the records; what is then
    # missing is named with the byte where they ended.
    path = _small(tmp_path)
    r = _record(path, "POINT", "UNITS")
    _patch(path, r["next"], "<H", 0)
    _refused(path, rf"^byte {r['next']}: the parameter records end here \(parameter UNITS \(group id 1\) gives "
                   r"0 as the offset of the next record\), and the POINT group has no RATE parameter$")
    path = _small(tmp_path)
    _patch(path, r["start"], "b", 0)
    _refused(path, rf"^byte {r['start']}: the parameter records end here \(a name length of 0\), and the "
                   r"POINT group has no RATE parameter$")


def test_group_id_without_group(tmp_path):
    path = _small(tmp_path)
    start = _record(path, "POINT", "RATE")["start"]
    _patch(path, start + 1, "b", 99)
    _refused(path, rf"^byte {start}: parameter RATE belongs to group id 99, which no group record defines$")


def test_empty_scalar_parameter(tmp_path):
    # ezc3d reads USED[0] from an empty vector; this one becomes a 1-D of length 0
    path = _small(tmp_path)
    r = _record(path, "POINT", "USED")
    b = bytearray(path.read_bytes())
    # ndims 0 + 2 value bytes -> ndims 1, dims [0]: the record keeps its length...
    b[r["ndims"]:r["ndims"] + 3] = bytes([1, 0, 1])  # ...and a 1-byte description
    path.write_bytes(bytes(b))
    _refused(path, rf"^byte {r['start']}: parameter POINT:USED holds no value \(dimensions \[0\]\)$")


@pytest.mark.parametrize("cut, pattern", [
    (2000, r"^10 frames of 4 points and 0 analog values need 640 bytes from byte 1536 \(header word 9\), "
           r"but the file ends at byte 2000$"),
    (700, r"^byte 514: 2 parameter blocks from byte 512 end at byte 1536, past the end of the file "
          r"\(700 bytes\)$"),
    (300, r"^the file is 300 bytes, shorter than the 512-byte C3D header$"),
    (0, r"^the file is 0 bytes, shorter than the 512-byte C3D header$"),
], ids=["in-data", "in-parameters", "in-header", "empty"])
def test_truncated_file(tmp_path, cut, pattern):
    path = _small(tmp_path)
    path.write_bytes(path.read_bytes()[:cut])
    _refused(path, pattern)


def test_infinite_coordinate(tmp_path):
    path = _small(tmp_path)
    layout = check_c3d(path)
    _patch(path, layout.point_offset(2, 1) + 4, "<f", math.inf)
    _refused(path, rf"^byte {1536 + 2 * 64 + 16 + 4}: frame 3, point M1: coordinate y is inf; coordinates "
                   r"must be finite \(1 are not\)$")


def test_analog_scale_shorter_than_channels(tmp_path):
    # ezc3d indexed ANALOG:SCALE by channel without a bound: past its end it read stray memory
    path = tmp_path / "x.c3d"
    write_c3d(path, n_frames=10, n_points=4, n_analogs=3)
    r = _record(path, "ANALOG", "SCALE")
    _patch(path, r["dims"], "B", 2)  # 2 of 3 values; the record keeps its length:
    b = bytearray(path.read_bytes())  # the 3rd value's bytes start a description up to the next record
    end = r["next"] + struct.unpack_from("<H", b, r["next"])[0]
    desc = r["dims"] + 1 + 8
    b[desc] = end - desc - 1
    path.write_bytes(bytes(b))
    _refused(path, rf"^byte {r['start']}: parameter ANALOG:SCALE has 2 values for 3 channels \(ANALOG:USED\)$")


def test_analog_rate_huge_without_analogs(tmp_path):
    # ezc3d made 8333333 empty analog samples per frame: 15 s and 2 GB for this 2.5 KB file
    path = _small(tmp_path)
    r = _record(path, "ANALOG", "RATE")
    _patch(path, r["dims"], "<f", 1e9)
    _refused(path, rf"^byte {r['start']}: parameter ANALOG:RATE is 1000000000.0: 8333333 analog samples in "
                   r"each of 10 frames, more than the file's 2560 bytes could hold$")


def test_analog_offset_name_in_lower_case(tmp_path):
    # ezc3d matches names exactly: "OFFsET" leaves ANALOG:OFFSET empty, and ezc3d read
    # each channel's offset past the end of that empty vector (a segfault).
    path = tmp_path / "x.c3d"
    write_c3d(path, n_frames=10, n_points=4, n_analogs=3)
    start = _record(path, "ANALOG", "OFFSET")["start"]
    _patch(path, start + 2 + 3, "c", b"s")
    _refused(path, r"^parameter ANALOG:OFFSET has 0 values for 3 channels \(ANALOG:USED\)$")


# --- other processor types ----------------------------------------------------------------------

def _reencode(path, out, processor):
    """Rewrite an Intel file's header, parameters and data for DEC (85) or MIPS (86)."""
    layout = check_c3d(path)
    b = bytearray(path.read_bytes())
    src = bytes(b)

    def conv_float(pos):
        t = src[pos:pos + 4]
        if processor == 85:  # ezc3d's DEC reading, inverted
            b[pos:pos + 4] = bytes((t[2], t[3] + 1 if t[3] else 0, t[0], t[1]))
        else:
            b[pos:pos + 4] = t[::-1]

    def conv_word(pos):
        if processor == 86:
            b[pos:pos + 2] = src[pos:pos + 2][::-1]

    floats = {12, 20} | {2 * (153 - 1) + 4 * i for i in range(18)}  # words 7-8, 11-12, event times
    pos = 2
    while pos < 2 * 198:
        if pos in floats:
            conv_float(pos)
            pos += 4
        else:
            conv_word(pos)
            pos += 2
    b[512 + 3] = processor
    pstart = 512
    records = sorted([(p.offset, p) for p in layout.parameters.values()], key=lambda t: t[0])
    # group records: only the next-offset word
    pos = pstart + 4
    while src[pos]:
        nlen = abs(struct.unpack_from("b", src, pos)[0])
        off = pos + 2 + nlen
        nxt = struct.unpack_from("<H", src, off)[0]
        conv_word(off)
        if pos in dict(records):
            p = dict(records)[pos]
            nd = src[off + 3]
            q = off + 4 + nd
            for i in range(math.prod(p.dims) if p.type in (2, 4) else 0):
                (conv_word if p.type == 2 else conv_float)(q + i * p.type)
        if not nxt:
            break
        pos = off + nxt
    for f in range(layout.n_frames):
        for i in range(layout.n_points):
            q = layout.point_offset(f, i)
            for k in range(3):
                conv_float(q + 4 * k)
            if processor == 85:  # DEC keeps residual then camera mask
                b[q + 12:q + 16] = src[q + 14:q + 16] + src[q + 12:q + 14]
    out.write_bytes(bytes(b))


def test_dec_file_reads_like_intel(tmp_path):
    path = _small(tmp_path, gaps=True)
    dec = tmp_path / "dec.c3d"
    _reencode(path, dec, 85)
    assert dec.read_bytes() != path.read_bytes()
    layout = check_c3d(dec)
    assert (layout.processor, layout.frame_rate, layout.n_frames) == ("DEC", 120.0, 10)
    np.testing.assert_array_equal(load(dec).positions, load(path).positions)


def test_mips_file_is_parsed_then_refused(tmp_path):
    # Big-endian: every check passes on the swapped words, then ezc3d's limit is stated.
    path = _small(tmp_path)
    mips = tmp_path / "mips.c3d"
    _reencode(path, mips, 86)
    _refused(mips, r"^byte 515: processor type 86 \(MIPS, big-endian\): the C3D reader \(ezc3d\) does not "
                   r"read such files$")


# --- fuzz -----------------------------------------------------------------------------------------

FUZZ_BASES = {"small": SIZES["small"], "analogs+gaps": SIZES["analogs+gaps"], "face": SIZES["face"]}
# Messages of a runaway allocation that hit the child's address-space cap.
RUNAWAY = ("bad_alloc", "length_error", "_M_", "memory")


def _mutate(base: bytes, rng, lo: int, hi: int) -> bytes:
    b = bytearray(base)
    for _ in range(int(rng.integers(1, 5))):
        i = int(rng.integers(lo, min(hi, len(b))))
        mode = int(rng.integers(0, 4))
        if mode == 0:
            b[i] ^= 1 << int(rng.integers(0, 8))
        elif mode == 1:
            b[i] = int(rng.integers(0, 256))
        elif mode == 2:
            b[i] = (0x00, 0xFF, 0x80, 0x7F, 0x01)[int(rng.integers(0, 5))]
        else:
            b[i] ^= 0xFF
    return bytes(b)


def _fuzz_cases(bases: dict, n: int, seed: int):
    rng = np.random.default_rng(seed)
    names = sorted(bases)
    for k in range(n):
        name = names[int(rng.integers(len(names)))]
        base = bases[name]
        kind = ("head", "head", "head", "any", "any", "cut")[int(rng.integers(6))]
        if kind == "head":
            data = _mutate(base, rng, 0, 2048)
        elif kind == "any":
            data = _mutate(base, rng, 0, len(base))
        else:
            data = base[:int(rng.integers(0, len(base)))]
        yield f"{kind} #{k} of {name}", data


def _run_one(path: str, timeout: int, extra_address_space: int, reader=None) -> dict:
    """``reader`` (read_c3d) in a forked child under an address-space cap and an alarm."""
    import resource
    import signal
    import time
    from rtedit.io.point_files import read_c3d
    reader = reader or read_c3d
    r, w = os.pipe()
    t0 = time.monotonic()
    pid = os.fork()
    if pid == 0:  # child
        os.close(r)
        try:
            import faulthandler
            faulthandler.disable()  # pytest's, which would print the crash being counted
            null = os.open(os.devnull, os.O_WRONLY)
            os.dup2(null, 1)
            os.dup2(null, 2)
            with open("/proc/self/status") as f:
                vm = next(int(line.split()[1]) * 1024 for line in f if line.startswith("VmSize:"))
            resource.setrlimit(resource.RLIMIT_AS, (vm + extra_address_space,) * 2)
            signal.alarm(timeout)  # default action: the child dies by SIGALRM
            try:
                m = reader(path)
                out = {"kind": "accepted", "inf": int(np.isinf(m.positions).sum()),
                       "fps_ok": bool(np.isfinite(m.fps) and m.fps > 0)}
            except PointFileError as e:
                out = {"kind": "typed", "msg": e.message, "path": e.path}
            except BaseException as e:  # noqa: BLE001 - the fuzz reports whatever escapes
                out = {"kind": "other", "msg": f"{type(e).__name__}: {e}"[:300]}
            os.write(w, json.dumps(out).encode())
        finally:
            os._exit(0)
    os.close(w)
    chunks = []
    while chunk := os.read(r, 65536):
        chunks.append(chunk)
    os.close(r)
    _, status, usage = os.wait4(pid, 0)
    res = json.loads(b"".join(chunks)) if chunks else {"kind": "other", "msg": "no result"}
    if os.WIFSIGNALED(status):
        res = {"kind": "signal", "msg": f"killed by {signal.Signals(os.WTERMSIG(status)).name} "
                                        f"(return code {-os.WTERMSIG(status)})"}
    res["seconds"] = time.monotonic() - t0
    res["rss_mb"] = usage.ru_maxrss / 1024
    return res


def fuzz(workdir: str, n: int, seed: int, timeout: int = 5, extra_mb: int = 1024) -> dict:
    """Run ``n`` damaged files through read_c3d; summarise what came out."""
    import resource
    import time
    import ezc3d  # noqa: F401 - loaded before forking, as in the editor
    import rtedit.io.point_files  # noqa: F401
    bases = {}
    for name, kw in FUZZ_BASES.items():
        p = Path(workdir) / f"base-{name}.c3d"
        write_c3d(p, **kw)
        bases[name] = p.read_bytes()
    parent_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    s = {"cases": 0, "accepted": 0, "typed": Counter(), "other": [], "slow": [], "peak_mb": 0.0,
         "parent_mb": parent_mb}
    t0 = time.monotonic()
    path = str(Path(workdir) / "case.c3d")
    for label, data in _fuzz_cases(bases, n, seed):
        with open(path, "wb") as f:
            f.write(data)
        res = _run_one(path, timeout, extra_mb << 20)
        s["cases"] += 1
        s["peak_mb"] = max(s["peak_mb"], res["rss_mb"])
        if res["seconds"] > 2:
            s["slow"].append(f"{label}: {res['seconds']:.1f} s")
        if res["kind"] == "accepted" and res["inf"] == 0 and res["fps_ok"]:
            s["accepted"] += 1
        elif res["kind"] == "accepted":
            s["other"].append(f"{label}: accepted with {res['inf']} infinite coordinates or a bad rate")
        elif res["kind"] == "typed" and not any(w in res["msg"] for w in RUNAWAY):
            s["typed"][_message_kind(res["msg"])] += 1
        else:
            s["other"].append(f"{label}: {res['kind']}: {res['msg']}")
    s["seconds"] = time.monotonic() - t0
    return s


def _message_kind(msg: str) -> str:
    import re
    msg = re.sub(r"^byte \d+: ", "", msg)
    msg = re.sub(r"name '.*'\.\.\. .*", "name holds a byte that is not printable ASCII", msg)
    msg = re.sub(r"\b\d+(\.\d+)?(e[-+]?\d+)?\b", "N", msg)
    return msg[:90]


@pytest.mark.skipif(not FORK, reason="fork, RLIMIT_AS and /proc are Linux's")
def test_fuzz_gives_only_typed_errors(tmp_path):
    proc = subprocess.run([sys.executable, __file__, "fuzz", str(tmp_path), "150", "10"],
                          capture_output=True, text=True, timeout=120, cwd=REPO,
                          env={**os.environ, "PYTHONPATH": str(REPO)})
    assert proc.returncode == 0, f"fuzz driver died ({proc.returncode}):\n{proc.stderr[-3000:]}"
    s = json.loads(proc.stdout.splitlines()[-1])
    report = (f"{s['cases']} cases in {s['seconds']:.1f} s: {s['accepted']} accepted, "
              f"{sum(s['typed'].values())} PointFileError, {len(s['other'])} other, {len(s['slow'])} slow; "
              f"peak child RSS {s['peak_mb']:.0f} MB (parent {s['parent_mb']:.0f} MB)")
    print(report)
    for kind, count in sorted(s["typed"].items(), key=lambda t: -t[1]):
        print(f"  {count:4d}  {kind}")
    assert not s["other"], report + "\n" + "\n".join(s["other"])
    assert not s["slow"], report + "\n" + "\n".join(s["slow"])
    assert s["peak_mb"] < s["parent_mb"] + 100, report
    assert s["accepted"] > 0 and sum(s["typed"].values()) > 0, report


if __name__ == "__main__" and sys.argv[1:2] == ["fuzz"]:
    workdir, n, seed = sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    print(json.dumps(fuzz(workdir, n, seed)))
