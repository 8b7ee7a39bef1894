"""The built-in face, its 109-marker layout and the synthetic face takes, against known answers (issue 14)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import REPO, SHARED_DATA, require
from scipy.signal import welch

from rtedit.cli import main
from rtedit.face import LABELS, MarkerLayout, build_layout, default_layout, load_default_face
from rtedit.face.ict import load_face
from rtedit.io import load, save
from rtedit.motion.point_motion import PointMotion
from rtedit.synth import EMOTIONS, face_take
from rtedit.synth.face import BLINK_CLOSING, BLINK_OPENING, SENTENCE, SYLLABLES, sentence_visemes

SHARED_FACE = SHARED_DATA / "face" / "ict_face.npz"
ASSET = REPO / "assets" / "face"


@pytest.fixture(scope="module")
def face():
    return load_default_face()


@pytest.fixture(scope="module")
def layout():
    return default_layout()


# The asset

def test_the_asset_matches_the_shared_file_within_its_stated_precision(face):
    require(SHARED_FACE.is_file(), f"the ICT-FaceKit export is not at {SHARED_FACE} (set RTEDIT_SHARED_DATA)")
    src = np.load(SHARED_FACE, allow_pickle=False)
    z = np.load(ASSET / "ict_face.npz", allow_pickle=False)
    step = float(z["expression_delta_step"])
    assert step == 2e-4 and float(z["expression_delta_max_error"]) <= step / 2 + 1e-9
    assert np.array_equal(face.vertices, src["neutral"].astype(np.float64))  # bit for bit
    assert np.array_equal(face.quads, src["quads"])
    assert np.array_equal(face.landmarks_multipie68, src["landmarks_multipie68"])
    assert face.face_vertex_count == int(src["face_vertex_count"]) == 9409
    assert face.narrow_face_vertex_count == 6706 and face.units == str(src["units"]) == "cm"
    names = [str(n) for n in src["expression_names"]]
    left_out = sorted(set(names) - set(face.expression_names))
    assert left_out == ["PupilDilate_L", "PupilDilate_R"]
    assert all(np.abs(src["expression_deltas"][names.index(n)]).max() < 0.01 for n in left_out)
    full = src["expression_deltas"][[names.index(n) for n in face.expression_names]]
    assert np.abs(face.expression_deltas - full).max() <= step / 2 + 1e-6
    # The shared file read by the same loader gives the same face.
    assert load_face(SHARED_FACE).expression_deltas.shape == (57, 11248, 3)


def test_the_asset_is_small_and_ships_with_its_licence():
    assert (ASSET / "ict_face.npz").stat().st_size < 3_000_000
    notice = (ASSET / "ICT-FaceKit-LICENSE.txt").read_text()
    assert "MIT License" in notice and "USC Institute for Creative Technologies" in notice
    assert (REPO / "tools" / "make_face_asset.py").is_file()
    assert "Third-party data" in (REPO / "README.md").read_text()


def test_expression_shapes_move_what_their_names_say(face):
    lm = face.landmarks_multipie68
    jaw = face.deform({"jawOpen": 1.0})
    assert jaw[lm[8], 1] - face.vertices[lm[8], 1] < -2.0  # the chin drops
    blink = face.deform({"eyeBlink_L": 1.0}) - face.vertices
    assert blink[lm[43], 1] < -0.5 and np.abs(blink[lm[38]]).max() < 1e-6  # the left (+X) upper lid only
    assert face.vertices[lm[43], 0] > 0


# The layout

def test_the_layout_has_109_named_markers_on_distinct_vertices_with_region_labels(face, layout):
    assert len(layout) == 109 and len(set(layout.names)) == 109
    assert len(set(layout.vertices.tolist())) == 109
    assert set(layout.labels) == set(LABELS)
    counts = layout.counts()
    assert counts == {"mouth": 12, "upper_lip": 8, "lower_lip": 8, "jaw": 17, "brows": 14, "eyelids": 14,
                      "cheeks": 18, "forehead": 10, "stable": 8}  # five of the jaw's under the chin
    regions = layout.regions
    assert len(regions["mouth"]) == 28 and set(regions["upper_lip"]) < set(regions["mouth"])
    # Built from the mesh, deterministically.
    again = build_layout(face)
    assert again.names == layout.names and np.array_equal(again.vertices, layout.vertices)


def test_lips_carry_at_least_12_markers_and_upper_and_lower_are_told_apart(face, layout):
    regions = layout.regions
    upper, lower = regions["upper_lip"], regions["lower_lip"]
    assert len(upper) + len(lower) >= 12 and len(upper) >= 6 and len(lower) >= 6
    lm = set(face.landmarks_multipie68[[49, 50, 51, 52, 53, 61, 62, 63]].tolist())
    assert set(layout.vertices[list(upper)].tolist()) == lm
    moved = np.linalg.norm(face.deform({"jawOpen": 1.0}, vertices=layout.vertices) - layout.positions(face.vertices),
                           axis=1)
    assert moved[list(upper)].mean() < 0.2 * moved[list(lower)].mean()


def test_markers_are_mirrored_left_and_right(face, layout):
    v = layout.positions(face.vertices)
    for i, name in enumerate(layout.names):
        if name.endswith("_L"):
            j = layout.index(name[:-2] + "_R")
            assert v[i, 0] > 0 and np.abs(v[j] - v[i] * [-1, 1, 1]).max() < 0.01, name
        elif name.endswith("_C"):
            assert abs(v[i, 0]) < 1e-6, name


def test_the_marker_map_round_trips_through_json(layout):
    data = json.loads(layout.to_json_text())
    assert data == {n: int(v) for n, v in zip(layout.names, layout.vertices)}
    back = MarkerLayout.from_json(data)
    assert back.names == layout.names and back.labels == layout.labels
    assert np.array_equal(back.vertices, layout.vertices)
    assert MarkerLayout.from_json({"a": 3}).labels == ("other",)


# The takes

def test_markers_sit_on_the_mesh(face, layout):
    still = face_take("neutral", seed=2, noise=0.0, head_motion_on=False)
    rest = np.flatnonzero(~still.weights.any(axis=1))
    assert rest[0] == 0 and len(rest) > 30  # the neutral take starts at rest
    assert np.array_equal(still.markers.positions[rest], np.broadcast_to(face.vertices[layout.vertices],
                                                                          (len(rest), len(layout), 3)))
    take = face_take("happy", seed=2, noise=0.0)
    frames = [0, 150, 300, 450]
    mesh = take.mesh(frames)
    assert mesh.shape == (4, face.n_vertices, 3)
    skin = np.setdiff1d(np.arange(len(layout)), layout.regions["stable"])
    assert np.abs(take.markers.positions[frames][:, skin] - mesh[:, layout.vertices[skin]]).max() < 1e-9
    # The stable markers ride on the skull: their rest places, moved by the head alone.
    stable = list(layout.regions["stable"])
    head = take.head[frames]
    on_skull = np.einsum("fij,sj->fsi", head[:, :3, :3], face.vertices[layout.vertices[stable]]) + head[:, None, :3, 3]
    assert np.abs(take.markers.positions[frames][:, stable] - on_skull).max() < 1e-9
    assert np.abs(mesh[:, layout.vertices[stable]] - on_skull).max() > 0.05  # where the face's shapes would take them
    assert np.abs(take.mesh(150, rigid=False) - face.deform(take.weights[150])).max() < 1e-12
    noisy = face_take("happy", seed=2)
    error = noisy.markers.positions - take.markers.positions
    assert abs(error.std() - 0.03) < 0.002 and abs(error.mean()) < 0.002  # 0.3 mm
    assert take.markers.units == "cm" and take.markers.fps == 120 and take.markers.names == layout.names
    assert take.markers.regions == layout.regions


N_SYLLABLES = sum(s is not None for s in SYLLABLES)


def _spoken(take):
    """Frames from the first syllable's start to the sentence's last syllable's end."""
    start, end = take.syllables[0][0], take.syllables[N_SYLLABLES - 1][1]
    return int(start * take.fps), int(end * take.fps)


@pytest.mark.parametrize("emotion", EMOTIONS)
def test_the_speech_rhythm_peaks_between_4_and_6_hz(emotion):
    take = face_take(emotion, seed=1)
    a, b = _spoken(take)
    jaw = take.sources["speech"][a:b, 0]
    # Welch's spectrum in 0.5 Hz bins; below 1 Hz lies the phrase's envelope (the pause, the sentence).
    f, power = welch(jaw, fs=take.fps, nperseg=240, noverlap=180, detrend="linear")
    above = f >= 1.0
    peak = f[above][np.argmax(power[above])]
    assert 4.0 <= peak <= 6.0, (emotion, peak)
    syllables = take.syllables[:N_SYLLABLES]
    rate = len(syllables) / sum(e - s for s, e in syllables)
    assert 4.0 <= rate <= 6.0, rate
    # The jaw source drives the jaw: the chin marker follows it.
    chin = take.layout.index("Chin_C")
    y = face_take(emotion, seed=1, noise=0.0, head_motion_on=False).markers.positions[:, chin, 1]
    assert np.corrcoef(y, take.sources["speech"][:, 0])[0, 1] < -0.95


def test_blinks_come_about_every_3_seconds_and_last_150_ms():
    take = face_take("neutral", seed=4, duration=120.0, noise=0.0, head_motion_on=False)
    blink = take.sources["blink"][:, 0]
    on = np.diff(np.r_[0, (blink > 0).astype(int), 0])
    starts, ends = np.flatnonzero(on == 1), np.flatnonzero(on == -1)
    assert len(starts) == len(take.blinks)
    rate = len(starts) / take.markers.duration
    assert 0.25 <= rate <= 0.35, rate
    lengths = (ends - starts) / take.fps
    assert np.all(np.abs(lengths - (BLINK_CLOSING + BLINK_OPENING)) <= 1.5 / take.fps), lengths
    assert BLINK_CLOSING + BLINK_OPENING == pytest.approx(0.150)
    # The upper lid markers close on every blink; the lower lids hardly move.
    upper = take.layout.index("UpperLid1_L")
    y = take.markers.positions[:, upper, 1]
    peaks = starts + int(BLINK_CLOSING * take.fps)
    assert np.all(y[starts - 1] - y[peaks] > 0.4)


def test_two_emotions_speak_the_same_sentence_with_different_timing():
    neutral, sad = face_take("neutral", seed=0), face_take("sad", seed=0)
    n = len(sentence_visemes())
    assert neutral.viseme_sequence[:n] == sad.viseme_sequence[:n] == sentence_visemes()
    assert "storm" in SENTENCE
    t_neutral = np.array([a for _, a, _ in neutral.visemes[:n]])
    t_sad = np.array([a for _, a, _ in sad.visemes[:n]])
    assert np.abs(t_sad - t_neutral).max() > 0.1  # the sad take is slower
    length = lambda take: take.visemes[n - 1][2] - take.visemes[0][1]  # noqa: E731
    assert length(sad) > 1.05 * length(neutral)
    # Different emotions: the emotion source is zero for neutral only, and the faces differ.
    assert not neutral.sources["emotion"].any() and sad.sources["emotion"].min() > 0.8
    brow = neutral.face.expression_index("browInnerUp_L")
    assert sad.weights[:, brow].mean() > neutral.weights[:, brow].mean() + 0.4
    assert neutral.blinks != sad.blinks


def test_a_take_is_the_same_for_a_seed_and_another_for_another_seed():
    a, b = face_take("angry", seed=5), face_take("angry", seed=5)
    assert np.array_equal(a.markers.positions, b.markers.positions)
    assert np.array_equal(a.weights, b.weights) and np.array_equal(a.head, b.head)
    assert all(np.array_equal(a.sources[k], b.sources[k]) for k in a.sources)
    assert a.visemes == b.visemes and a.blinks == b.blinks
    c = face_take("angry", seed=6)
    assert not np.allclose(a.markers.positions, c.markers.positions)
    assert c.viseme_sequence[:len(sentence_visemes())] == a.viseme_sequence[:len(sentence_visemes())]


def test_head_motion_is_small_and_rigid():
    take = face_take("surprised", seed=3, noise=0.0)
    R, t = take.head[:, :3, :3], take.head[:, :3, 3]
    assert np.abs(np.einsum("fij,fkj->fik", R, R) - np.eye(3)).max() < 1e-12
    angle = np.degrees(np.arccos(np.clip((np.trace(R, axis1=1, axis2=2) - 1) / 2, -1, 1)))
    assert 0.5 < angle.max() < 6.0 and np.abs(take.sources["head"][:, 3:]).max() < 0.4
    still = face_take("surprised", seed=3, noise=0.0, head_motion_on=False)
    expected = np.einsum("fij,fmj->fmi", R, still.markers.positions) + t[:, None]
    assert np.abs(take.markers.positions - expected).max() < 1e-9


# Files

def test_point_data_round_trips_through_c3d_with_gaps(tmp_path):
    rng = np.random.default_rng(0)
    p = rng.normal(size=(20, 4, 3)) * 10
    p[3, 1] = np.nan
    points = PointMotion(p, 120.0, ("a", "b", "Upper_C", "d"), units="cm")
    save(points, tmp_path / "p.c3d")
    back = load(tmp_path / "p.c3d")
    assert back.names == points.names and back.fps == 120 and back.units == "cm"
    assert np.isnan(back.positions[3, 1]).all() and np.isfinite(np.delete(back.positions, 1, axis=1)).all()
    ok = np.isfinite(p)
    assert np.abs(back.positions[ok] - p[ok]).max() < 1e-5  # float32


def test_demo_face_writes_five_takes_the_face_and_the_marker_map(tmp_path, capsys, face, layout):
    out = tmp_path / "faces"
    assert main(["demo", "face", "--out", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert [t["emotion"] for t in report["takes"]] == list(EMOTIONS) and report["sentence"] == SENTENCE
    assert sorted(p.name for p in out.iterdir()) == sorted([f"{e}.c3d" for e in EMOTIONS] + ["face.obj",
                                                                                            "markers.json"])
    for emotion in ("neutral", "sad"):
        back = load(out / f"{emotion}.c3d")
        take = face_take(emotion, seed=0)
        assert back.names == layout.names and back.fps == 120 and back.units == "cm"
        assert np.abs(back.positions - take.markers.positions).max() < 2e-5  # float32 of ~15 cm
    assert json.loads((out / "markers.json").read_text()) == layout.to_json()
    lines = (out / "face.obj").read_text().splitlines()
    v = np.array([[float(x) for x in line.split()[1:]] for line in lines if line.startswith("v ")])
    f = np.array([[int(x) for x in line.split()[1:]] for line in lines if line.startswith("f ")])
    assert np.abs(v - face.vertices).max() < 1e-6 and np.array_equal(f - 1, face.quads)
    # Existing files are kept without --force; --headless renders a video (tests/test_render_face_cli.py), not a PNG.
    assert main(["demo", "face", "--out", str(out)]) == 1
    assert "file exists" in capsys.readouterr().err
    assert main(["demo", "face", "--out", str(out), "--force"]) == 0
    capsys.readouterr()
    assert main(["demo", "face", "--headless", str(out / "demo.png")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "video" in err[0]
