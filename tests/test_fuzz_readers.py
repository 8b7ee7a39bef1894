"""Fuzzing every reader (issue 10): only rtedit's typed errors, each naming the real place of the fault.

The mutations and the rules live in ``tests/fuzz_mutations.py`` (shared with
``benchmarks/stress_readers.py``, which runs 10,000 cases per format). Here a
fixed number of seeded cases per format runs, sized to stay well under 60 s
in all on two busy cores; C3D cases run in a worker process so that a native
crash in ezc3d fails the test instead of killing pytest. A failure prints the
case's description and the command that replays it alone.

Below the fuzz tests: one regression test per problem the fuzz found, each a
minimal mutated file, and a scan of the readers for catch-all handlers.
"""

from __future__ import annotations

import io
import json
import re
from pathlib import Path

import numpy as np
import pytest

import fuzz_mutations as fm
from conftest import MOCAP, REPO, require
from rtedit.errors import BVHParseError, FileFormatError, PointFileError, RteditError

SEED = 10
HANG_SECONDS = 15.0
CASES = {"bvh": 350, "trc": 500, "c3d": 400, "npz_points": 500, "npz_motion": 400, "model": 250, "project": 800}


def _report(fmt: str, failures: list, n: int) -> str:
    lines = [r.line() for r in failures[:25]]
    first = failures[0]
    return (f"{len(failures)} of {n} {fmt} cases broke the rules:\n" + "\n".join(lines)
            + f"\nreplay one: python tests/fuzz_mutations.py show {fmt} --seed {SEED} --index {first.index}")


@pytest.mark.parametrize("fmt", [f for f in fm.FORMATS if f != "c3d"])
def test_fuzz_reader(fmt, tmp_path):
    mocap = None
    if fmt == "bvh":
        missing = [c for c in fm.BVH_CLIPS if not (MOCAP / c).is_file()]
        require(not missing, f"real clips {missing} not found in {MOCAP} (set RTEDIT_SHARED_DATA)")
        mocap = MOCAP
    bases = fm.make_bases(tmp_path, (fmt,), mocap)
    # A hang guard, not a speed measure (the stress script counts cases over 2 s on a quiet machine).
    results = [fm.run_case(fm.make_case(fmt, bases, SEED, i), tmp_path, slow_seconds=HANG_SECONDS)
               for i in range(CASES[fmt])]
    failures = [r for r in results if r.failed]
    assert not failures, _report(fmt, failures, len(results))
    # the mutations reach both outcomes: some files stay valid, most are refused
    statuses = {r.status for r in results}
    assert statuses == {"accepted", "typed"}, statuses


def test_fuzz_c3d_in_a_worker_process(tmp_path):
    results, setup, _ = fm.run_worker("c3d", SEED, 0, CASES["c3d"], tmp_path, None, timeout=50)
    failures = [r for r in results if r.failed]
    assert len(results) == CASES["c3d"]
    assert not failures, _report("c3d", failures, len(results))


def test_cases_are_the_same_bytes_in_every_run(tmp_path):
    formats = ("trc", "c3d", "npz_points", "npz_motion", "model", "project")
    a, b = (fm.make_bases(tmp_path / name, formats) for name in "ab")
    for fmt in formats:
        assert [x.data for x in a[fmt]] == [x.data for x in b[fmt]], fmt
        for i in range(20):
            assert fm.make_case(fmt, a, SEED, i).data == fm.make_case(fmt, b, SEED, i).data, (fmt, i)


def test_the_place_rule_fails_a_wrong_place():
    """The rule the fuzz applies can fail: a line outside the case's windows, a key or byte other than the
    mutated one, or no place at all."""
    text = fm.Case("bvh", 0, "t", b"", windows=[(10, 12)], also={3})
    assert fm.place_problem(text, "/x/t.bvh:11:4: bad", "/x/t.bvh") is None
    assert fm.place_problem(text, "/x/t.bvh:3:1: count", "/x/t.bvh") is None
    assert "not where the fault is" in fm.place_problem(text, "/x/t.bvh:9:1: bad", "/x/t.bvh")
    assert "not where the fault is" in fm.place_problem(text, "/x/t.bvh:13:1: bad", "/x/t.bvh")
    assert "no path:line:col" in fm.place_problem(text, "/x/t.bvh: bad", "/x/t.bvh")
    binary = fm.Case("model", 0, "m", b"", keys={"mixing"}, offsets={400, 512})
    assert fm.place_problem(binary, "m.npz: key 'mixing' must be finite", "m.npz") is None
    assert fm.place_problem(binary, "m.npz: byte 512: damaged", "m.npz") is None
    assert fm.place_problem(binary, "m.npz: key 'sources' must be finite", "m.npz")
    assert fm.place_problem(binary, "m.npz: byte 0: damaged", "m.npz")
    assert "neither" in fm.place_problem(binary, "m.npz: not readable", "m.npz")


# ------------------------------------------------------------------------------------------------ helpers

TINY = (REPO / "tests" / "data" / "tiny.bvh").read_text()


def _error(read, path) -> RteditError:
    with pytest.raises(RteditError) as e:
        read(str(path))
    return e.value


def _place(e: RteditError, path) -> tuple[int, int]:
    m = re.search(re.escape(str(path)) + r":(\d+):(\d+): ", str(e))
    assert m, f"no path:line:col in {e}"
    return int(m.group(1)), int(m.group(2))


# -------------------------------------------------------------------------------------------------- BVH


@pytest.mark.parametrize("number", ["1_000", "\u0661\u0662"])
def test_bvh_a_number_only_python_float_reads_is_refused_on_its_line(tmp_path, number):
    """Before: numpy refused the motion line, float() took the token, and the error fell back to the
    first motion line: ``t.bvh:28:1: motion data could not be read`` for a fault on line 29."""
    from rtedit.io.bvh_reader import read_bvh
    path = tmp_path / "t.bvh"
    path.write_text(TINY.replace("1 2 3 90 0 0 0 0 0 90 0 0", f"1 2 3 90 {number} 0 0 0 0 90 0 0"),
                    encoding="utf-8")
    e = _error(read_bvh, path)
    assert isinstance(e, BVHParseError) and _place(e, path) == (29, 10) and "expected a number" in str(e)
    path.write_text(TINY.replace("OFFSET 0 2 0", f"OFFSET 0 {number} 0"), encoding="utf-8")
    assert _place(_error(read_bvh, path), path) == (8, 12)


def test_bvh_reach_is_bounded_without_forward_kinematics(tmp_path, monkeypatch):
    """Before: every read ran forward kinematics to check the joints' distance (about 40 % of reading a
    3,000-joint chain, which the fuzz timed at over 2 s): ``AssertionError: forward kinematics ran``."""
    from rtedit.io import bvh_reader

    def no_fk(motion):
        raise AssertionError("forward kinematics ran")

    path = tmp_path / "t.bvh"
    path.write_text(TINY)
    monkeypatch.setattr(bvh_reader, "positions", no_fk)
    assert bvh_reader.read_bvh(path).n_frames == 2
    monkeypatch.undo()
    path.write_text(TINY.replace("OFFSET 0 2 0", "OFFSET 0 1e12 0"))
    e = _error(bvh_reader.read_bvh, path)
    assert "from the origin in frame 0" in str(e) and _place(e, path)[0] == 28


# -------------------------------------------------------------------------------------------------- TRC


def _trc(tmp_path, edit=None) -> Path:
    from rtedit.io.point_files import write_trc
    from rtedit.motion.point_motion import PointMotion
    path = tmp_path / "p.trc"
    pos = np.arange(18, dtype=float).reshape(3, 2, 3)
    write_trc(PointMotion(pos, 60.0, ("A", "B"), {}, "mm"), path, force=True)
    if edit is not None:
        data = edit(path.read_bytes())
        path.write_bytes(data)
    return path


@pytest.mark.parametrize("old,new,place", [
    # before: ``p.trc:1:1: bytes that are not text: this is not a TRC file``
    (b"\tB\t", b"\tB\xff\t", (4, 18)),
    # before: MotionError ``frame rate must be positive, got nan`` (no file, no line)
    (b"60\t60\t3", b"nan\t60\t3", (3, 1)),
    # before: MotionError ``frame rate must be positive, got -0.0``
    (b"60\t60\t3", b"-0\t60\t3", (3, 1)),
    # before: accepted; NumFrames 0 gave an empty motion
    (b"60\t60\t3\t2", b"60\t60\t0\t2", (3, 7)),
    # before: accepted, the line read as a frame of gaps
    (b"\n2\t", b"\nx\t", (8, 1)),
    # before: accepted a coordinate of 1e308 (1e12 is the limit BVH and NPZ use)
    (b"\t3.000000\t", b"\t1e308\t", (7, 39)),
])
def test_trc_faults_are_placed(tmp_path, old, new, place):
    from rtedit.io.point_files import read_trc
    path = _trc(tmp_path, lambda d: d.replace(old, new, 1))
    e = _error(read_trc, path)
    assert isinstance(e, PointFileError) and _place(e, path) == place, str(e)


def test_trc_cut_in_its_header_is_placed_at_the_end(tmp_path):
    """Before: ``p.trc:1:1: expected 'PathFileType' on the first line`` for a file cut on line 3."""
    from rtedit.io.point_files import read_trc
    path = _trc(tmp_path, lambda d: d[: d.index(b"\n", d.index(b"\n") + 1) + 5])
    e = _error(read_trc, path)
    assert _place(e, path) == (3, 5) and "five header lines" in str(e)


def test_trc_nan_is_a_gap(tmp_path):
    from rtedit.io.point_files import read_trc
    path = _trc(tmp_path, lambda d: d.replace(b"\t3.000000\t", b"\tNaN\t", 1))
    assert np.isnan(read_trc(str(path)).positions[0, 1, 0])


# -------------------------------------------------------------------------------------------------- NPZ


def _points_npz(tmp_path, **change) -> Path:
    from rtedit.io.point_files import write_npz_points
    from rtedit.motion.point_motion import PointMotion
    path = tmp_path / "p.npz"
    write_npz_points(PointMotion(np.ones((4, 3, 3)), 30.0, ("a", "b", "c"), {"left": (0, 1)}, "mm"), path, force=True)
    if change:
        with np.load(path) as z:
            members = {k: z[k] for k in z.files}
        members.update(change)
        for k in [k for k, v in change.items() if v is None]:
            del members[k]
        path.write_bytes(fm.npz_bytes(members))
    return path


def _named(e: RteditError, key: str) -> bool:
    return f"key {key!r}" in str(e)


def _flip_inside(path: Path, member: str) -> None:
    """Flip one bit in the middle of an NPZ member's stored bytes."""
    import zipfile
    data = bytearray(path.read_bytes())
    info = zipfile.ZipFile(path).getinfo(member + ".npy")
    n, m = np.frombuffer(bytes(data[info.header_offset + 26:info.header_offset + 30]), "<u2")
    data[info.header_offset + 30 + n + m + info.compress_size - 3] ^= 0x10
    path.write_bytes(bytes(data))


def _header_lie(a: np.ndarray, shape: tuple) -> bytes:
    buf = io.BytesIO()
    np.lib.format.write_array(buf, a)
    raw = buf.getvalue()
    return raw.replace(repr(tuple(a.shape)).encode(), repr(shape).encode().ljust(len(repr(tuple(a.shape)))), 1)


def _flipped(path: Path, member: str) -> Path:
    _flip_inside(path, member)
    return path


def _cut(path: Path, n: int) -> Path:
    path.write_bytes(path.read_bytes()[:n])
    return path


POINT_FAULTS = {
    # before: ``p.npz: NPZ has no 'fps' (frames per second)``: the rule wants ``key 'fps'``
    "fps deleted": (lambda t: _points_npz(t, fps=None), "key 'fps'"),
    # before: TypeError: int() argument must be a string, a bytes-like object or a real number, not 'dict'
    "region of an object": (lambda t: _points_npz(t, regions=np.array('{"left": {}}')), "key 'regions'"),
    # before: accepted positions holding inf (a PointMotion may hold NaN gaps, never inf)
    "inf position": (lambda t: _points_npz(t, positions=np.where(np.arange(36).reshape(4, 3, 3) == 7, np.inf, 1.0)),
                     "key 'positions'"),
    # before: MemoryError: Unable to allocate 1.11 TiB for an array with shape (152000000000,) ...
    "header claims a huge shape": (lambda t: _points_npz(t, positions=_header_lie(np.ones((4, 3, 3)),
                                                                                  (10 ** 9, 38, 4))),
                                   "key 'positions'"),
    # before: ``not a readable NPZ file (Bad CRC-32 for file 'positions.npy')``: no key, no byte
    "CRC": (lambda t: _flipped(_points_npz(t), "positions"), "key 'positions'"),
    # before: ``not a readable NPZ file (File is not a zip file)``: no byte
    "cut at byte 500": (lambda t: _cut(_points_npz(t), 500), "byte 500:"),
}


def test_npz_entry_whose_comment_swallows_the_next_is_named(tmp_path):
    """A central directory entry whose comment length covers the next entry exactly: zipfile reads one
    entry fewer and the file looks like it lacks a key. Before (this reader's first rewrite, found by the
    stress run): ``byte 792779: the central directory holds 38 entries up to this one ...``, the last
    entry instead of the one at fault."""
    import struct
    import zipfile
    from rtedit.io import load
    path = _points_npz(tmp_path)
    data = bytearray(path.read_bytes())
    with zipfile.ZipFile(path) as z:
        start, names = z.start_dir, [i.filename for i in z.infolist()]
    entries, p = [], start
    for name in names:
        n, m, k = struct.unpack("<HHH", data[p + 28:p + 34])
        entries.append((p, 46 + n + m + k))
        p += 46 + n + m + k
    (fps_at, _), (_, next_size) = entries[names.index("fps.npy")], entries[names.index("fps.npy") + 1]
    data[fps_at + 32:fps_at + 34] = struct.pack("<H", next_size)
    path.write_bytes(bytes(data))
    e = _error(load, path)
    assert f"byte {fps_at}:" in str(e) and "comment" in str(e), str(e)


@pytest.mark.parametrize("fault", POINT_FAULTS)
def test_npz_points_faults_name_their_key_or_byte(tmp_path, fault):
    from rtedit.io import load
    make, place = POINT_FAULTS[fault]
    e = _error(load, make(tmp_path))
    assert isinstance(e, PointFileError) and place in str(e), str(e)


def _motion_npz(tmp_path, **change) -> Path:
    from rtedit.io.bvh_reader import parse_bvh
    from rtedit.io.npz_motion import write_npz_motion
    from rtedit.motion.channels import motion_from_channels
    bvh = parse_bvh(TINY)
    path = tmp_path / "m.npz"
    write_npz_motion(motion_from_channels(bvh.skeleton, bvh.channel_values, 2.0), path, force=True)
    if change:
        with np.load(path) as z:
            members = {k: z[k] for k in z.files}
        for k, v in change.items():
            members[k] = v(members[k]) if callable(v) else v
        path.write_bytes(fm.npz_bytes(members))
    return path


def _skeleton_json(edit):
    def change(a):
        d = json.loads(str(a))
        edit(d)
        return np.array(json.dumps(d))
    return change


def _scaled_quaternion(r):
    r = r.copy()
    r[1, 2] *= 1e308
    return r


MOTION_FAULTS = {
    # before: RecursionError: maximum recursion depth exceeded while decoding a JSON array from a unicode string
    "deep JSON": dict(skeleton=lambda a: np.array(str(a).replace('"end_sites": [', '"end_sites": ['
                                                                  + "[" * 5000 + "]" * 5000 + ", "))),
    # before: OverflowError: Python int too large to convert to C long
    "huge parent": dict(skeleton=_skeleton_json(lambda d: d["parents"].__setitem__(1, 10 ** 23))),
    # before: accepted a joint name no file can hold (a lone surrogate from a JSON escape)
    "lone surrogate": dict(skeleton=_skeleton_json(lambda d: d["names"].__setitem__(1, "Chest\udcff"))),
    # before: accepted; forward kinematics of a 1e308-long quaternion are not finite
    "huge quaternion": dict(rotations=_scaled_quaternion),
}


@pytest.mark.parametrize("fault", MOTION_FAULTS)
def test_npz_motion_faults_name_their_key(tmp_path, fault):
    from rtedit.io import load
    change = MOTION_FAULTS[fault]
    e = _error(load, _motion_npz(tmp_path, **change))
    assert isinstance(e, FileFormatError) and _named(e, next(iter(change))), str(e)


def test_npz_motion_damaged_member_names_its_key(tmp_path):
    """Before: ``zipfile.BadZipFile: Bad CRC-32 for file 'kind.npy'`` (members were read lazily, outside
    the reader's handler)."""
    from rtedit.io import load
    from rtedit.motion.kinematics import positions
    assert np.isfinite(positions(load(_motion_npz(tmp_path)))).all()
    assert _named(_error(load, _flipped(_motion_npz(tmp_path), "kind")), "kind")


@pytest.fixture(scope="module")
def model_file(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("model")
    fm._make_model(folder / "model.npz")
    return folder / "model.npz"


def _model_variant(model_file, tmp_path, **change) -> Path:
    with np.load(model_file) as z:
        members = {k: z[k] for k in z.files}
    for k, v in change.items():
        members[k] = v(members[k]) if callable(v) else v
    path = tmp_path / "m.npz"
    path.write_bytes(fm.npz_bytes(members))
    return path


def _npy_with_shape_text(text: bytes) -> bytes:
    raw = io.BytesIO()
    np.lib.format.write_array(raw, np.zeros(4))
    return raw.getvalue().replace(b"'shape': (4,)", text.ljust(13))


MODEL_FAULTS = {
    # before: accepted; its sources were infinite
    "infinite sources": (dict(sources=lambda a: np.full_like(a, np.inf)), "sources"),
    # before: accepted, then ValueError: matmul: Input operand 1 has a mismatch in its core dimension 0 ...
    "sources of one column": (dict(sources=lambda a: a[:, 0]), "sources"),
    # before: accepted, then MotionError: feature matrix must have shape (99, 93), got (100, 93)
    "reference a frame short": (dict(reference_rotations=lambda a: a[:-1], reference_translations=lambda a: a[:-1]),
                                "reference_rotations"),
    # before: ``model file is incomplete or malformed (MotionICA.__init__() got an unexpected keyword argument
    # 'colour')``: no key
    "unknown parameter": (dict(meta=lambda a: np.array(str(a).replace('"params": {', '"params": {"colour": 1, '))),
                          "meta"),
    # before (found by the fuzz in this reader's first rewrite): TypeError: unhashable type: 'list'
    "representation a list": (dict(meta=lambda a: np.array(str(a).replace('"representation": "points"',
                                                                           '"representation": [1, 2]', 1))), "meta"),
    # before (found by the stress run): OverflowError: int too large to convert to float
    "variance of 400 digits": (dict(meta=lambda a: np.array(str(a).replace('"variance": 0.95',
                                                                            '"variance": 1' + "0" * 400, 1))), "meta"),
    # before (found by the stress run): ``key 'reference_rotations' gives 90 points columns but key 'x' has 93``
    # for a fault in the skeleton (an End Site flag flipped)
    "skeleton that decodes to other columns": (dict(reference_skeleton=lambda a: np.array(
        str(a).replace("false", "true", 1))), "reference_skeleton"),
    # before: tokenize.TokenError: ('EOF in multi-line statement', (2, 0)) from numpy's .npy header parser
    "unclosed shape": (dict(explained_variance=_npy_with_shape_text(b"'shape': (4,(")), "explained_variance"),
}


@pytest.mark.parametrize("fault", MODEL_FAULTS)
def test_model_faults_name_their_key(model_file, tmp_path, fault):
    from rtedit.decompose.model_file import load_model
    change, key = MODEL_FAULTS[fault]
    e = _error(load_model, _model_variant(model_file, tmp_path, **change))
    assert isinstance(e, FileFormatError) and _named(e, key), str(e)


# ---------------------------------------------------------------------------------------------- project


@pytest.fixture(scope="module")
def project_folder(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("project")
    fm._make_project(folder)
    return folder


def _project_variant(project_folder, edit) -> tuple[Path, str]:
    text = (project_folder / "base.json").read_text()
    path = project_folder / "variant.json"
    new = edit(text)
    path.write_bytes(new if isinstance(new, bytes) else new.encode())
    return path, text


def _line_of(text: str, needle: str) -> int:
    return text[: text.index(needle)].count("\n") + 1


PROJECT_FAULTS = {
    "nesting 3000 deep": ('"speed": 0.5', '"speed": ' + "[" * 3000 + "]" * 3000),  # before: RecursionError
    "1e309": ('"fade": 0.1', '"fade": 1e309'),                  # before: accepted (inf, which JSON cannot hold)
    "NaN": ('"fade": 0.1', '"fade": NaN'),                      # before: accepted (NaN)
    "5000 digits": ('"seed": 3', '"seed": ' + "9" * 5000),       # before: ValueError: Exceeds the limit (4300 digits)
    "speed 'x'": ('"speed": 0.5', '"speed": "x"'),               # before: no line:col
    "op a list": ('"op": "translate"', '"op": [0, -1]'),         # before: no line:col (TypeError: unhashable)
    "repeated key": ('"amount": 0.6', '"amount": 0.6, "amount": 0.6'),  # before: accepted (the last one won)
    "facing 'up'": ('"facing": "clip"', '"facing": "up"'),       # before: no line:col
}


@pytest.mark.parametrize("fault", PROJECT_FAULTS)
def test_project_faults_are_placed_on_their_line(project_folder, fault):
    from rtedit.edit.project import load_project
    needle, new = PROJECT_FAULTS[fault]
    path, text = _project_variant(project_folder, lambda t: t.replace(needle, new, 1))
    e = _error(load_project, path)
    assert _place(e, path)[0] == _line_of(text, needle), str(e)[:300]


def test_project_not_utf8_and_missing_input_are_placed(project_folder):
    from rtedit.edit.project import load_project
    # before: ``variant.json: not UTF-8 text (byte 1286)``: no line:col
    path, text = _project_variant(project_folder, lambda t: t.replace('"bounce"', '"bo\udcffunce"').encode(
        "utf-8", "surrogateescape"))
    line = _line_of(text, '"bounce"')
    col = text.split("\n")[line - 1].index('"bounce"') + 4
    assert _place(_error(load_project, path), path) == (line, col)
    # before: ``variant.json: input .../in/gone.bvh is missing``: no line:col
    path, text = _project_variant(project_folder, lambda t: t.replace("walk.bvh", "gone.bvh"))
    assert _place(_error(load_project, path), path)[0] == _line_of(text, "walk.bvh")


# ---------------------------------------------------------------------------------------------- readers

READERS = ["rtedit/io/bvh_reader.py", "rtedit/io/point_files.py", "rtedit/io/npz_motion.py",
           "rtedit/io/c3d_check.py", "rtedit/decompose/model_file.py", "rtedit/edit/project.py",
           "rtedit/edit/settings.py"]


@pytest.mark.parametrize("module", READERS)
def test_readers_have_no_catch_all_handler(module):
    """A handler that turns any exception into a parse error hides the place of the fault (issue 10)."""
    import ast
    path = REPO / module
    if not path.exists():
        pytest.skip(f"{module} does not exist")
    tree = ast.parse(path.read_text())
    broad = [f"{module}:{h.lineno}" for h in ast.walk(tree) if isinstance(h, ast.ExceptHandler)
             and (h.type is None or any(isinstance(n, ast.Name) and n.id in ("Exception", "BaseException")
                                        for n in ast.walk(h.type)))]
    assert not broad, f"catch-all exception handlers: {broad}"
