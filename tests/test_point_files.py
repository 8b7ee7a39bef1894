"""Marker and particle files: NPZ, C3D (written by ezc3d itself), TRC."""

from __future__ import annotations

import numpy as np
import pytest

from rtedit.errors import FileFormatError, PointFileError
from rtedit.io import load
from rtedit.io.point_files import write_npz_points, write_trc
from rtedit.motion.point_motion import PointMotion


def _points(n_frames=12, n_points=5, seed=0) -> PointMotion:
    rng = np.random.default_rng(seed)
    return PointMotion(rng.normal(size=(n_frames, n_points, 3)) * 100, 120.0,
                       tuple(f"M{i}" for i in range(n_points)), {"mouth": (0, n_points - 1)}, "mm")


def test_npz_round_trip(tmp_path):
    p = _points()
    path = tmp_path / "p.npz"
    write_npz_points(p, path)
    q = load(path)
    np.testing.assert_array_equal(q.positions, p.positions)
    assert (q.fps, q.names, q.regions, q.units) == (p.fps, p.names, p.regions, p.units)
    with np.load(path, allow_pickle=False) as z:
        assert str(z["format"]) == "rtedit-points/1"


def test_npz_without_format_key_but_with_positions_is_point_data(tmp_path):
    path = tmp_path / "plain.npz"
    np.savez(path, positions=np.zeros((3, 2, 3)), fps=30.0)
    q = load(path)
    assert q.n_frames == 3 and q.n_points == 2 and q.units == "unknown"


@pytest.mark.parametrize("content,message", [
    ({"fps": 30.0}, "key 'positions' is missing"),
    ({"positions": np.zeros((3, 2)), "fps": 30.0}, "shape"),
    ({"positions": np.zeros((3, 2, 3))}, "key 'fps' is missing"),
    ({"positions": np.zeros((3, 2, 3)), "fps": -1.0}, "positive"),
    ({"positions": np.zeros((3, 2, 3)), "fps": 30.0, "format": np.array("rtedit-model/1")}, "not motion or point data.*it is a decomposition"),
])
def test_bad_npz(tmp_path, content, message):
    path = tmp_path / "bad.npz"
    np.savez(path, **content)
    with pytest.raises(PointFileError, match=message):
        load(path)


def test_npz_with_pickled_objects_is_refused(tmp_path):
    path = tmp_path / "pickle.npz"
    np.savez(path, positions=np.array([object()], dtype=object), fps=30.0)
    with pytest.raises(PointFileError):
        load(path)


def test_not_a_zip(tmp_path):
    path = tmp_path / "x.npz"
    path.write_text("hello")
    with pytest.raises(PointFileError, match="byte 5: not an NPZ"):
        load(path)


def test_trc_round_trip_with_gaps(tmp_path):
    p = _points()
    pos = p.positions.copy()
    pos[3, 1] = np.nan
    p = PointMotion(pos, p.fps, p.names, {}, "mm")
    path = tmp_path / "p.trc"
    write_trc(p, path)
    q = load(path)
    np.testing.assert_allclose(q.positions, p.positions, atol=1e-6)
    assert np.isnan(q.positions[3, 1]).all() and q.units == "mm" and q.names == p.names


def test_trc_bad_number_says_where(tmp_path):
    p = _points(n_frames=3, n_points=2)
    path = tmp_path / "p.trc"
    write_trc(p, path)
    lines = path.read_text().split("\n")
    fields = lines[6].split("\t")
    fields[3] = "oops"
    lines[6] = "\t".join(fields)
    path.write_text("\n".join(lines))
    with pytest.raises(PointFileError) as e:
        load(path)
    assert e.value.line == 7 and "oops" in e.value.message


def test_c3d_written_by_ezc3d(tmp_path):
    import ezc3d
    p = _points(n_frames=10, n_points=4)
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [p.fps]
    c["parameters"]["POINT"]["LABELS"]["value"] = list(p.names)
    data = np.ones((4, p.n_points, p.n_frames))
    data[:3] = np.transpose(p.positions, (2, 1, 0))
    c["data"]["points"] = data
    path = str(tmp_path / "p.c3d")
    c.write(path)
    q = load(path)
    assert q.fps == p.fps and q.names == p.names and q.n_frames == p.n_frames
    np.testing.assert_allclose(q.positions, p.positions, rtol=1e-5, atol=1e-3)


def test_c3d_garbage(tmp_path):
    path = tmp_path / "g.c3d"
    path.write_bytes(b"\x00" * 10)
    with pytest.raises(PointFileError, match="10 bytes, shorter than the 512-byte C3D header") as e:
        load(path)
    assert e.value.path == str(path)


def test_unknown_extension(tmp_path):
    with pytest.raises(FileFormatError, match="unknown file type '.fbx'"):
        load(tmp_path / "a.fbx")
