"""PLY particle sequences: one binary little-endian file per frame, particles matched by id, births and
deaths kept as the alive mask; every bad file one clear error."""

from __future__ import annotations

import os
import struct

import numpy as np
import pytest

from rtedit.errors import OutputPathError, PointFileError
from rtedit.io import load, save
from rtedit.io.ply_files import frame_paths, read_ply_sequence, sequence_files, write_ply_sequence
from rtedit.motion.point_motion import PointMotion, fill_absent


def _particles(n_frames=9, n=7, seed=0) -> PointMotion:
    """Particles with ids out of order, one born late, one dying early, one away for two frames, one
    that lives for a single frame."""
    rng = np.random.default_rng(seed)
    alive = np.ones((n_frames, n), dtype=bool)
    alive[:4, 1] = False        # born at frame 4
    alive[6:, 2] = False        # dies after frame 5
    alive[3:5, 3] = False       # away in frames 3 and 4
    alive[:, 4] = False
    alive[2, 4] = True          # exists only in frame 2
    raw = rng.normal(size=(n_frames, n, 3)) * 10
    temp = rng.uniform(300, 2000, (n_frames, n))
    age = np.repeat(np.arange(n_frames)[:, None] / 24.0, n, 1)
    filled = fill_absent(np.concatenate([raw, temp[..., None], age[..., None]], -1), alive)
    ids = np.array([40, 3, 17, 8, 99, 12, 25])[:n]
    order = np.argsort(ids)  # the reader gives particles in ascending id order
    return PointMotion(filled[:, order, :3], 24.0, None, {}, "m", "particles",
                       attributes={"temperature": filled[:, order, 3], "age": filled[:, order, 4]},
                       ids=ids[order], alive=alive[:, order])


def _same(q: PointMotion, p: PointMotion):
    np.testing.assert_array_equal(q.ids, p.ids)
    np.testing.assert_array_equal(q.alive_mask, p.alive_mask)
    assert (q.n_frames, q.fps, q.units, q.kind) == (p.n_frames, p.fps, p.units, p.kind)
    # float32 in the files; the absent frames filled by the same rule from the float32 values
    expect = fill_absent(p.positions.astype(np.float32), p.alive_mask)
    np.testing.assert_array_equal(q.positions, expect)
    assert list(q.attributes) == list(p.attributes)
    for key in p.attributes:
        expect = fill_absent(p.attributes[key][..., None], p.alive_mask)[..., 0].astype(np.float32)
        np.testing.assert_array_equal(q.attributes[key], expect)


def test_round_trip_with_births_and_deaths(tmp_path):
    p = _particles()
    save(p, tmp_path / "cloud.####.ply")
    names = sorted(os.listdir(tmp_path))
    assert names == [f"cloud.{i:04d}.ply" for i in range(1, 10)]
    for start in ("cloud.####.ply", "cloud.0001.ply", "cloud.0005.ply"):
        _same(load(tmp_path / start), p)
    # each file holds the particles of its frame and no other
    vertices = [int(open(tmp_path / n, "rb").read(400).split(b"element vertex ")[1].split(b"\n")[0])
                for n in names]
    assert vertices == list(p.alive_mask.sum(axis=1))
    # and a second round trip changes nothing
    q = load(tmp_path / "cloud.0001.ply")
    save(q, tmp_path / "again.ply")
    assert os.path.exists(tmp_path / "again.0001.ply")
    r = load(tmp_path / "again.0001.ply")
    np.testing.assert_array_equal(r.positions, q.positions)
    np.testing.assert_array_equal(r.alive_mask, q.alive_mask)


def test_before_birth_at_birth_position_after_death_at_last(tmp_path):
    p = _particles()
    save(p, tmp_path / "c.ply")
    q = load(tmp_path / "c.0001.ply")
    col = {int(i): k for k, i in enumerate(q.ids)}
    late, dying, away = col[3], col[17], col[8]
    np.testing.assert_array_equal(q.positions[:4, late], np.repeat(q.positions[4:5, late], 4, 0))
    np.testing.assert_array_equal(q.positions[6:, dying], np.repeat(q.positions[5:6, dying], 3, 0))
    mid = 0.5 * (q.positions[2, away] + q.positions[5, away])  # frames 3, 4: on the line from 2 to 5
    np.testing.assert_allclose(q.positions[3:5].mean(axis=0)[away], mid, atol=1e-5)
    birth, death = q.lifetimes()
    assert (birth[late], death[dying], birth[col[99]], death[col[99]]) == (4, 5, 2, 2)


def test_npz_keeps_the_mask_ids_and_attributes(tmp_path):
    p = _particles()
    save(p, tmp_path / "c.npz")
    q = load(tmp_path / "c.npz")
    np.testing.assert_array_equal(q.positions, p.positions)
    np.testing.assert_array_equal(q.alive, p.alive)
    np.testing.assert_array_equal(q.ids, p.ids)
    for key in p.attributes:
        np.testing.assert_array_equal(q.attributes[key], p.attributes[key])


def test_names_of_the_files():
    assert frame_paths("out/x.ply", 2) == [os.path.join("out", "x.0001.ply"), os.path.join("out", "x.0002.ply")]
    assert frame_paths("x.##.ply", 2) == ["x.01.ply", "x.02.ply"]
    assert frame_paths("x_0010.ply", 2) == ["x_0010.ply", "x_0011.ply"]
    assert frame_paths("x.#.ply", 11)[-1] == "x.11.ply"


def test_refuses_to_overwrite_without_force(tmp_path):
    p = _particles()
    save(p, tmp_path / "c.ply")
    with pytest.raises(OutputPathError, match="c.0001.ply: file exists; use --force"):
        save(p, tmp_path / "c.ply")
    # a longer sequence left there: its extra frames would read back with the new one
    short = PointMotion(p.positions[:3], p.fps, kind="particles")
    with pytest.raises(OutputPathError, match="file exists"):
        save(short, tmp_path / "c.ply")
    save(short, tmp_path / "c.ply", force=True)
    assert sorted(os.listdir(tmp_path)) == ["c.0001.ply", "c.0002.ply", "c.0003.ply"]
    assert load(tmp_path / "c.0001.ply").n_frames == 3
    (tmp_path / "d.0007.ply").write_bytes(b"")
    with pytest.raises(OutputPathError, match="other file.* of this sequence exist .d.0007.ply.*--force"):
        save(short, tmp_path / "d.ply")
    with pytest.raises(OutputPathError, match="would replace the input"):
        save(short, tmp_path / "c.ply", force=True, inputs=(tmp_path / "c.0002.ply",))


def test_a_sequence_is_never_written_over_its_own_input_even_with_force(tmp_path, capsys):
    """Read as a pattern or through one numbered file, every frame of the input sequence is an input."""
    import hashlib
    from rtedit.cli import main
    from rtedit.synth.explosion import explosion
    seq = tmp_path / "seq"
    seq.mkdir()
    write_ply_sequence(explosion(300, frames=12), str(seq / "e.####.ply"))
    before = {f: hashlib.sha256(f.read_bytes()).hexdigest() for f in seq.iterdir()}
    for source in ("e.####.ply", "e.0001.ply"):
        for out in ("e.ply", "e.0005.ply", "e.####.ply"):
            code = main(["edit", str(seq / source), "-k", "3", "--scale", "1:2@0", "-o", str(seq / out), "--force"])
            err = capsys.readouterr().err
            assert code == 1 and "output would replace the input file" in err, (source, out, err)
    assert {f: hashlib.sha256(f.read_bytes()).hexdigest() for f in seq.iterdir()} == before
    assert main(["edit", str(seq / "e.####.ply"), "-k", "3", "-o", str(tmp_path / "out.ply")]) == 0
    out = capsys.readouterr().out
    assert f"written to {tmp_path / 'out.0001.ply'} .. {tmp_path / 'out.0012.ply'} (12 files)" in out


def _ply(header_lines, body: bytes = b"") -> bytes:
    return ("\n".join(header_lines) + "\n").encode() + body


HEAD = ["ply", "format binary_little_endian 1.0", "element vertex 2", "property float x", "property float y",
        "property float z", "property int id", "end_header"]
GOOD = struct.pack("<fffi", 1, 2, 3, 5) + struct.pack("<fffi", 4, 5, 6, 6)


def test_a_file_other_tools_write(tmp_path):
    """Double coordinates, other properties, no fps comment, a face element after the vertices."""
    head = ["ply", "format binary_little_endian 1.0", "comment made elsewhere", "element vertex 2",
            "property double x", "property double y", "property double z", "property uchar red",
            "element face 1", "property list uchar int vertex_indices", "end_header"]
    body = struct.pack("<dddB", 1, 2, 3, 200) + struct.pack("<dddB", 4, 5, 6, 10) + b"\x03" + b"\0" * 12
    (tmp_path / "one.ply").write_bytes(_ply(head, body))
    with pytest.warns(UserWarning, match="no frame rate.*24 fps"):
        q = load(tmp_path / "one.ply")
    assert q.n_frames == 1 and q.kind == "particles" and q.fps == 24.0
    np.testing.assert_array_equal(q.positions[0], [[1, 2, 3], [4, 5, 6]])
    np.testing.assert_array_equal(q.attributes["red"][0], [200, 10])


@pytest.mark.parametrize("data,message", [
    (b"", r"not a PLY file: it starts with b'', not 'ply' \(byte 0\)"),
    (b"\x89PNG\r\n\x1a\n" + b"\0" * 50, r"not a PLY file: it starts with b'\\x89PNG.*\(byte 0\)"),
    (b"ply\nformat binary_little_endian 1.0\nelement vertex 2\n", r"the file ends before the header's 'end_header'"),
    (_ply(HEAD[:1] + ["format ascii 1.0"] + HEAD[2:]), r"the file is ascii; rtedit reads binary_little_endian PLY \(byte 4\)"),
    (_ply(HEAD[:3] + ["property flot x"] + HEAD[4:], GOOD), r"unknown property type 'flot'.* \(byte 62\)"),
    (_ply(HEAD[:2] + ["element vertex lots"] + HEAD[3:], GOOD), r"expected 'element NAME COUNT'.*\(byte 36\)"),
    (_ply(HEAD[:5] + HEAD[6:], GOOD), r"the vertices have no property 'z'"),
    (_ply(HEAD, GOOD[:-5]), r"truncated: its header gives 2 vertices of 16 bytes, which end at byte 163, "
                            r"but the file ends after 1 whole vertices \(byte 158\)"),
    (_ply(HEAD, GOOD[:16] + struct.pack("<fffi", 4, float("nan"), 6, 6)),
     r"vertex 1: y is nan; it must be finite and within .* \(byte 151\)"),
    (_ply(HEAD, GOOD[:16] + struct.pack("<fffi", 4, 5, 6, 5)), r"vertex 1: id 5 is given to two vertices .*\(byte 159\)"),
    (_ply(HEAD[:2] + ["what is this"] + HEAD[2:], GOOD), r"unknown header line 'what is this' \(byte 36\)"),
])
def test_bad_files_give_one_clear_error(tmp_path, data, message):
    path = tmp_path / "bad.ply"
    path.write_bytes(data)
    with pytest.raises(PointFileError, match=message) as e:
        load(path)
    assert str(e.value).startswith(f"{path}: ")


def test_bad_sequences(tmp_path):
    p = _particles()
    save(p, tmp_path / "s.ply")
    os.unlink(tmp_path / "s.0004.ply")
    with pytest.raises(PointFileError, match=r"runs from frame 1 to 9 but frame\(s\) 4 are missing"):
        load(tmp_path / "s.0001.ply")
    with pytest.raises(PointFileError, match="no file matches the sequence"):
        load(tmp_path / "none.####.ply")
    with pytest.raises(PointFileError, match="no such file"):
        load(tmp_path / "none.0001.ply")
    # one frame with other properties than the first
    q = PointMotion(p.positions, p.fps, kind="particles", attributes={"heat": p.attributes["age"]})
    save(q, tmp_path / "t.ply")
    (tmp_path / "other").mkdir()
    save(PointMotion(p.positions[:1], p.fps, kind="particles"), tmp_path / "other" / "t.ply")
    os.replace(tmp_path / "other" / "t.0001.ply", tmp_path / "t.0005.ply")
    with pytest.raises(PointFileError, match=r"t.0005.ply: its vertices have other properties than t.0001.ply's; "
                                             r"missing: heat \(byte \d+\)"):
        load(tmp_path / "t.####.ply")
    # no ids: frames must then hold the same particles
    head = [h for h in HEAD if "id" not in h]
    body = struct.pack("<fff", 1, 2, 3)
    (tmp_path / "u.0001.ply").write_bytes(_ply(head, body * 2))
    (tmp_path / "u.0002.ply").write_bytes(_ply(head[:2] + ["element vertex 1"] + head[3:], body))
    with pytest.raises(PointFileError, match="no 'id' property, so particles are matched by their place"):
        load(tmp_path / "u.0001.ply")


def test_writer_refusals(tmp_path):
    big = PointMotion(np.zeros((1, 1, 3)), 30.0, kind="particles", ids=[2 ** 40])
    with pytest.raises(OutputPathError, match="int id"):
        write_ply_sequence(big, tmp_path / "b.ply")
    odd = PointMotion(np.zeros((1, 1, 3)), 30.0, kind="particles", attributes={"two words": np.zeros((1, 1))})
    with pytest.raises(OutputPathError, match="cannot be a PLY property name"):
        write_ply_sequence(odd, tmp_path / "b.ply")
    assert not os.listdir(tmp_path)


def test_sequence_files_in_order(tmp_path):
    p = PointMotion(np.zeros((12, 2, 3)), 30.0, kind="particles")
    save(p, tmp_path / "z.#.ply")
    files = sequence_files(tmp_path / "z.#.ply")
    assert [f for f, _ in files] == list(range(1, 13))
    assert read_ply_sequence(tmp_path / "z.7.ply").n_frames == 12


def test_mutated_files_fail_only_with_a_placed_error(tmp_path):
    """Seeded byte flips, cuts and insertions of a good file: each reads or gives PointFileError with a byte."""
    import warnings
    p = PointMotion(np.random.default_rng(1).normal(size=(1, 5, 3)), 30.0, kind="particles",
                    attributes={"t": np.ones((1, 5))})
    save(p, tmp_path / "a.ply")
    base = (tmp_path / "a.0001.ply").read_bytes()
    rng = np.random.default_rng(0)
    path = tmp_path / "m.ply"
    for _ in range(400):
        b = bytearray(base)
        op, k = rng.integers(4), int(rng.integers(len(b)))
        if op == 0:
            b[k] = int(rng.integers(256))
        elif op == 1:
            b = b[:k]
        elif op == 2:
            b[k:k] = bytes(rng.integers(0, 256, int(rng.integers(1, 10))).astype(np.uint8))
        else:
            del b[k:k + int(rng.integers(1, 10))]
        path.write_bytes(bytes(b))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                load(path)
            except PointFileError as e:
                assert str(e).startswith(f"{path}: ") and "(byte " in str(e), str(e)
