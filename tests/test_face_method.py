"""The method on faces against known answers (issue 14): head motion, joined takes, ICA against PCA,
the emotion mix (Fig. 5), the translation between emotions (Fig. 6), the region metrics and the command line.

The synthetic takes of :mod:`rtedit.synth.face` know their sources (speech, emotion, emphasis, blinks) and
the head's transforms, so every figure here has an answer to meet. Run with ``-s`` to see the figures.
"""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from rtedit import pipeline
from rtedit.analysis.metrics import component_table, regions_of
from rtedit.cli import main
from rtedit.decompose.marker_takes import join_takes
from rtedit.edit.align import sample_rows
from rtedit.edit.face_emotion import align_takes, edit_figures, translation
from rtedit.edit.settings import Decomposition, Settings
from rtedit.edit.transfer import TransferSpec
from rtedit.errors import RteditError
from rtedit.face.head_motion import estimate_head_motion, least_moving_markers, remove_head_motion, \
    restore_head_motion, stable_markers
from rtedit.face.regions import face_regions, mouth_signal
from rtedit.io import load, save
from rtedit.synth.face import NOISE, face_take, face_takes

K = 8  # speech (jaw, rounding, spreading, closure), emotion, brow emphasis, blink and one to spare


def corr(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Correlation of a signal (n,) with each column of b (n, k)."""
    a = a - a.mean()
    b = b - b.mean(axis=0)
    return (a @ b) / (np.linalg.norm(a) * np.linalg.norm(b, axis=0) + 1e-300)


def canonical(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Canonical correlations between the column spaces of a and b, largest first."""
    qa, _ = np.linalg.qr(a - a.mean(axis=0))
    qb, _ = np.linalg.qr(b - b.mean(axis=0))
    return np.linalg.svd(qa.T @ qb, compute_uv=False)


@pytest.fixture(scope="module")
def takes():
    return face_takes(("neutral", "sad", "angry"))


def truth(takes, names, kind: str) -> np.ndarray:
    """A source kind over the joined takes: (frames, channels)."""
    return np.concatenate([takes[n].sources[kind] for n in names])


@pytest.fixture(scope="module")
def neutral_sad(takes):
    data = [takes["neutral"].markers, takes["sad"].markers]
    return data, pipeline.decompose(data, Settings(decomposition=Decomposition(K)), ("neutral", "sad")).model


@pytest.fixture(scope="module")
def three(takes):
    names = ("neutral", "sad", "angry")
    data = [takes[n].markers for n in names]
    return data, pipeline.decompose(data, Settings(decomposition=Decomposition(K)), names).model


# Head motion

def _rigid_stable_take(take):
    """The take's markers with its stable markers exactly rigid (no noise, no expression moves them)."""
    rest = take.face.vertices[take.layout.vertices]
    stable = list(take.markers.regions["stable"])
    pos = take.true_markers(rigid=False).copy()
    pos[:, stable] = rest[stable]
    r, t = take.head[:, :3, :3], take.head[:, :3, 3]
    return replace(take.markers, positions=np.einsum("fij,fpj->fpi", r, pos) + t[:, None]), rest[stable]


def test_procrustes_recovers_known_head_transforms(takes):
    take = takes["sad"]
    markers, rest = _rigid_stable_take(take)
    head = estimate_head_motion(markers, reference=rest, smooth_hz=None)  # the per-frame fit
    assert head.angle_to(take.head[:, :3, :3]).max() < 1e-4  # degrees
    assert np.abs(head.translations - take.head[:, :3, 3]).max() < 1e-9
    smooth = estimate_head_motion(markers, reference=rest)  # the default low-pass keeps a slow head's motion
    assert smooth.angle_to(take.head[:, :3, :3]).max() < 0.01
    # Without a reference shape the transforms are relative to the take's own mean head pose.
    own = estimate_head_motion(markers, smooth_hz=None)
    rel_true = np.einsum("fij,kj->fik", take.head[:, :3, :3], take.head[0, :3, :3])
    rel = replace(own, rotations=np.einsum("fij,kj->fik", own.rotations, own.rotations[0]))
    assert rel.angle_to(rel_true).max() < 1e-4


def test_head_motion_of_the_built_in_takes_and_its_exact_put_back(takes):
    for emotion, take in takes.items():
        rest = take.face.vertices[take.layout.vertices][list(take.markers.regions["stable"])]
        head = estimate_head_motion(take.markers, reference=rest)
        err = head.angle_to(take.head[:, :3, :3])
        per_frame = estimate_head_motion(take.markers, reference=rest, smooth_hz=None).angle_to(take.head[:, :3, :3])
        print(f"{emotion}: head rotation off by {np.sqrt(np.mean(err ** 2)):.3f} deg RMS, {err.max():.3f} at worst; "
              f"per frame (not low-passed) {np.sqrt(np.mean(per_frame ** 2)):.3f} RMS (0.3 mm noise)")
        # The target: within 0.1 degree (RMS over the take); the noise bounds a frame's fit alone to ~0.2.
        assert np.sqrt(np.mean(err ** 2)) < 0.1 and err.max() < 0.4
        stabilised, h = remove_head_motion(take.markers)
        back = restore_head_motion(stabilised, h)
        assert np.abs(back.positions - take.markers.positions).max() < 1e-10


def test_least_moving_markers_stand_in_for_a_stable_set(takes):
    take = takes["angry"]
    chosen = least_moving_markers(take.markers.positions)
    names = [take.layout.names[i] for i in chosen]
    assert "HeadTop_C" in names and not any(n.startswith(("LowerLip", "UpperLip", "Chin", "Brow")) for n in names)
    rest = take.face.vertices[take.layout.vertices][list(chosen)]
    err = estimate_head_motion(take.markers, chosen, reference=rest).angle_to(take.head[:, :3, :3])
    assert np.sqrt(np.mean(err ** 2)) < 0.3
    own = replace(take.markers, names=tuple(f"M{i}" for i in range(take.markers.n_points)), regions={})
    assert stable_markers(own) == chosen  # a user's markers with no stable region: the same choice


def test_head_motion_through_gaps(takes):
    take = takes["neutral"]
    pos = take.markers.positions.copy()
    stable = list(take.markers.regions["stable"])
    pos[100:140, stable[:6]] = np.nan  # only two stable markers seen: those frames are interpolated
    pos[300:320, stable[0]] = np.nan
    gappy = replace(take.markers, positions=pos)
    rest = take.face.vertices[take.layout.vertices][stable]
    err = estimate_head_motion(gappy, reference=rest).angle_to(take.head[:, :3, :3])
    assert err.max() < 1.5 and np.sqrt(np.mean(err ** 2)) < 0.35
    with pytest.raises(RteditError, match="at least 3 stable markers"):
        estimate_head_motion(take.markers, stable[:2])


# Joined takes, ICA against PCA

def test_ica_recovers_emotion_blink_and_speech_sources(takes, neutral_sad):
    _, model = neutral_sad
    u = model.sources_
    names = ("neutral", "sad")
    found = {}
    for kind in ("emotion", "blink", "emphasis"):
        c = np.abs(corr(truth(takes, names, kind)[:, 0], u))
        found[kind] = (int(np.argmax(c)), float(c.max()))
    rest = [i for i in range(K) if i not in (found["emotion"][0], found["blink"][0])]
    speech = canonical(truth(takes, names, "speech"), u[:, rest])
    print(f"ICA (k={K}) on joined neutral + sad: |corr| emotion {found['emotion'][1]:.3f}, blink "
          f"{found['blink'][1]:.3f}, brow emphasis {found['emphasis'][1]:.3f}; speech canonical correlations "
          f"{', '.join(f'{v:.3f}' for v in speech[:3])}")
    assert found["emotion"][1] >= 0.9 and found["blink"][1] >= 0.9
    assert found["emotion"][0] != found["blink"][0]
    assert np.all(speech[:3] >= 0.9)


def test_pca_separates_emotion_from_speech_less_well(takes, neutral_sad):
    """The paper's finding (7.1): principal components mix the emotion with speech, independent ones do not."""
    _, model = neutral_sad
    x = model.data_.x - model.data_.x.mean(axis=0)
    pcs = np.linalg.svd(x, full_matrices=False)[0][:, :K]
    names = ("neutral", "sad")
    emotion = truth(takes, names, "emotion")[:, 0]
    speech = truth(takes, names, "speech")
    ica = model.sources_
    e_ica, e_pca = np.abs(corr(emotion, ica)), np.abs(corr(emotion, pcs))
    i, p = int(np.argmax(e_ica)), int(np.argmax(e_pca))
    # How much speech the emotion's component carries: its multiple correlation with the three speech signals.
    leak_ica = canonical(ica[:, [i]], speech)[0]
    leak_pca = canonical(pcs[:, [p]], speech)[0]
    blink = truth(takes, names, "blink")[:, 0]
    print(f"emotion: ICA {e_ica.max():.3f} (speech in that component {leak_ica:.3f}), best PC {e_pca.max():.3f} "
          f"(speech {leak_pca:.3f}); blink: ICA {np.abs(corr(blink, ica)).max():.3f}, best PC "
          f"{np.abs(corr(blink, pcs)).max():.3f}")
    assert e_ica.max() > e_pca.max()
    assert leak_ica < leak_pca


def test_d_emotion_and_region_influence_name_the_components(takes, neutral_sad):
    """Fig. 2: d_emotion peaks at the emotion component; Eq. 5 gives the eyelids to the blink component, the brows to
    the emphasis component and the mouth to the speech components."""
    _, model = neutral_sad
    rows = component_table(model)
    u = model.sources_
    names = ("neutral", "sad")
    best = {kind: int(np.argmax(np.abs(corr(truth(takes, names, kind)[:, 0], u))))
            for kind in ("emotion", "blink", "emphasis")}
    d_emotion = np.array([r["d_emotion"] for r in rows])
    assert int(np.argmax(d_emotion)) == best["emotion"]
    assert [r["component"] - 1 for r in rows if r["style"]] == [best["emotion"]]
    regions = set(regions_of(model.data_))
    assert regions == {"mouth", "upper_lip", "lower_lip", "jaw", "brows", "eyelids", "cheeks", "forehead"}
    influence = {region: np.abs([r[f"d_region[{region}]"] for r in rows]) for region in regions}
    print("Eq. 5 |d_region,i| per component:")
    for region, v in influence.items():
        print(f"  {region:10} " + " ".join(f"{x:.3f}" for x in v))
    assert int(np.argmax(influence["eyelids"])) == best["blink"]
    assert int(np.argmax(influence["brows"])) == best["emphasis"]
    speech_like = canonical(truth(takes, names, "speech"), u)  # every component, for the mouth's ranking
    assert speech_like[0] > 0.9
    mouth_top = int(np.argmax(influence["mouth"]))
    assert mouth_top not in best.values()
    assert np.abs(corr(truth(takes, names, "speech")[:, 0], u[:, [mouth_top]]))[0] > 0.5


# The mix (Fig. 5)

def _mixed(neutral_sad, amount):
    data, model = neutral_sad
    settings = Settings(decomposition=Decomposition(K), transfer=TransferSpec(amount=amount))
    return pipeline.produce(model, (), settings, data)


def _offsets(a: np.ndarray, b: np.ndarray, idx) -> float:
    """RMS over a region's markers of the time-mean difference of two motions (the emotion's level)."""
    return float(np.sqrt(np.mean(np.sum((a[:, idx] - b[:, idx]).mean(axis=0) ** 2, axis=-1))))


def test_mixing_at_0_percent_gives_the_neutral_take(takes, neutral_sad):
    out = _mixed(neutral_sad, 0.0)
    assert np.abs(out.result.positions - takes["neutral"].markers.positions).max() < 1e-9


def test_mixing_at_100_percent_gives_the_sad_take_after_dtw(takes, neutral_sad):
    """At 100 % the neutral take wears the sad take's emotion: the time-mean pose of every region is the DTW-aligned
    sad take's within the markers' noise, where the neutral take's is ten times further. Frame by frame the two
    still differ by the speech's own timing (a frame's error at a syllable's peak speed is 1 mm) and the blinks,
    which fall elsewhere in each take."""
    _, model = neutral_sad
    out = _mixed(neutral_sad, 1.0)
    tr = out.transfer
    taken = model.data_.takes
    neutral = taken[0].motion.positions
    sad = sample_rows(taken[1].motion.positions, tr.warp)
    result = tr.stabilised.positions
    assert np.abs(taken[0].head.restore(result) - out.result.positions).max() < 1e-9
    for region, idx in regions_of(model.data_).items():
        before, after = _offsets(neutral, sad, idx), _offsets(result, sad, idx)
        print(f"{region:10} time-mean distance from sad: neutral {before:.3f} cm, 100 % mix {after:.3f} cm")
        assert after <= NOISE
        assert before >= 0.06
    u = model.sources_
    (b0, b1) = model.data_.frame_ranges[1]
    for c in tr.components:
        assert np.allclose(tr.sources[:, c], sample_rows(u[b0:b1, [c]], tr.warp)[:, 0])


def test_mixing_in_percent_is_linear_in_the_emotion(takes, neutral_sad):
    _, model = neutral_sad
    taken = model.data_.takes
    neutral = taken[0].motion.positions
    full = _mixed(neutral_sad, 1.0).transfer.stabilised.positions
    part = _mixed(neutral_sad, 0.3).transfer.stabilised.positions
    assert np.allclose(part, neutral + 0.3 * (full - neutral), atol=1e-9)
    figures = _mixed(neutral_sad, 0.3).transfer.figures
    assert figures["mix_percent"] == pytest.approx(30.0)
    assert figures["moved_share"]["brows"] == pytest.approx(0.3, abs=0.02)
    whole = _mixed(neutral_sad, 1.0).transfer.figures["d_region"]["brows"]["result_to_base"]
    assert figures["d_region"]["brows"]["result_to_base"] == pytest.approx(0.3 * whole)


# The translation between emotions (Fig. 6)

def test_translating_neutral_to_angry(takes, three):
    """Translating the neutral take's emotion component(s) to the angry take's level (neutral + sad + angry joined):
    the brows' d_region to the angry take falls to under a third of the neutral take's, and their RMS distance
    from the neutral mean pose goes at least 80 % of the way to the angry take's; the mouth still speaks the neutral
    take's speech: its motion about its mean pose (d_region against a still mouth) is within 10 % of the neutral
    take's, with the residual kept and in the paper's pure reconstruction."""
    data, model = three
    records, comps, scores = translation(model, target=2)
    assert len(comps) >= 1 and all(scores[c] > 5 for c in comps)
    mouth = np.asarray(model.data_.reference.regions["mouth"])
    a0, a1 = model.data_.frame_ranges[0]
    neutral = model.data_.takes[0].motion.positions

    def motion(x):
        return float(np.sqrt(np.mean(np.sum((x[:, mouth] - x[:, mouth].mean(axis=0)) ** 2, axis=-1))))

    for pure in (False, True):
        settings = Settings(decomposition=Decomposition(K), pure=pure)
        out = pipeline.produce(model, records, settings, data)
        x = out.edited.x[a0:a1]
        f = edit_figures(model, x, other=2)
        brows = f["d_region"]["brows"]
        print(f"pure={pure}: brows d_region to angry {brows['style_to_base']:.3f} -> {brows['result_to_style']:.3f} "
              f"cm, share of the way {f['moved_share']['brows']:.2f}; mouth motion "
              f"{motion(neutral):.3f} -> {motion(x.reshape(neutral.shape)):.3f} cm")
        assert brows["result_to_style"] < brows["style_to_base"] / 3
        assert f["moved_share"]["brows"] > 0.8
        assert abs(motion(x.reshape(neutral.shape)) - motion(neutral)) <= 0.1 * motion(neutral)
        back = model.data_.takes[0].head.restore(x.reshape(neutral.shape))
        assert np.abs(out.result.positions - back).max() < 1e-9  # the neutral take's head motion put back


# Joining

def test_marker_takes_join_only_with_the_same_markers(takes):
    neutral, sad = takes["neutral"].markers, takes["sad"].markers
    order = np.random.default_rng(0).permutation(sad.n_points)
    shuffled = replace(sad, positions=sad.positions[:, order], names=tuple(sad.names[i] for i in order), regions={})
    a = join_takes([neutral, sad])
    b = join_takes([neutral, shuffled])
    assert np.allclose(a.x, b.x)
    fewer = replace(sad, positions=sad.positions[:, 1:], names=sad.names[1:], regions={}, ids=None)
    with pytest.raises(RteditError, match=f"has no marker '{sad.names[0]}'.*same markers"):
        join_takes([neutral, fewer], names=("neutral.c3d", "sad.c3d"))
    from rtedit.synth import generate
    with pytest.raises(RteditError, match="a skeleton joins only with skeletons"):
        pipeline.features_of([generate("walk"), neutral], Settings())


def test_takes_at_another_rate_are_resampled(takes):
    sad = takes["sad"].markers
    slow = replace(sad, positions=sad.positions[::2], fps=60.0)
    fd = join_takes([takes["neutral"].markers, slow])
    assert fd.frame_ranges[1][1] - fd.frame_ranges[1][0] == (slow.n_frames - 1) * 2 + 1
    with pytest.raises(RteditError, match="resampling is off"):
        join_takes([takes["neutral"].markers, slow], resample=False)


def test_the_jaw_signal_times_speech(takes):
    jaw, label = mouth_signal(takes["neutral"].markers)
    assert label == "jaw opening (Chin_C to NoseBone_C)"
    assert corr(takes["neutral"].sources["speech"][:, 0], jaw[:, None])[0] > 0.95
    own = replace(takes["neutral"].markers, names=tuple(f"M{i}" for i in range(109)))
    jaw2, label2 = mouth_signal(own)  # regions without the layout's names: the most moving jaw marker
    assert corr(takes["neutral"].sources["speech"][:, 0], jaw2[:, None])[0] > 0.85 and "M" in label2
    assert face_regions(own.names) == {}


# Command line

@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("face")
    assert main(["demo", "face", "--out", str(out)]) == 0
    return out


def _json(capsys, argv) -> dict:
    capsys.readouterr()
    assert main(argv + ["--json"]) == 0
    return json.loads(capsys.readouterr().out)


def _one_line(capsys, argv, status=1) -> str:
    capsys.readouterr()
    assert main(argv) == status
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and err.startswith("rtedit: error: ")
    return err


def test_cli_info_decompose_analyze_on_face_takes(demo, capsys, tmp_path):
    n, s = str(demo / "neutral.c3d"), str(demo / "sad.c3d")
    info = _json(capsys, ["info", n])
    assert info["kind"] == "markers" and info["regions"]["mouth"] == 28 and info["regions"]["stable"] == 8
    model = tmp_path / "model.npz"
    d = _json(capsys, ["decompose", n, s, "-k", str(K), "-o", str(model)])
    assert d["representation"] == "markers" and d["frame_ranges"] == [[0, 601], [601, 1202]]
    assert len(d["suggested_style_components"]) == 1
    a = _json(capsys, ["analyze", n, s, "-k", str(K)])
    assert set(a["regions"]) == {"mouth", "upper_lip", "lower_lip", "jaw", "brows", "eyelids", "cheeks", "forehead"}
    assert "Chin_C" in a["regions"]["jaw"] and len(a["regions"]["mouth"]) == 28
    emotion = d["suggested_style_components"][0]
    rows = a["components"]
    assert max(rows, key=lambda r: r["d_emotion"])["component"] == emotion
    assert all(f"d_region[{r}]" in rows[0] for r in a["regions"])


def test_cli_transfer_mix_and_translate(demo, capsys, tmp_path):
    n, s, angry = (str(demo / f"{e}.c3d") for e in ("neutral", "sad", "angry"))
    out = tmp_path / "mix.c3d"
    r = _json(capsys, ["transfer", n, s, "-k", str(K), "--mix", "30", "-o", str(out), "--project",
                       str(tmp_path / "mix.json")])
    assert r["mode"] == "replace" and r["mix_percent"] == pytest.approx(30) and r["amount"] == pytest.approx(0.3)
    assert r["align_signal"].startswith("jaw opening") and set(r["moved_share"]) >= {"mouth", "brows"}
    written = load(out)
    assert written.n_points == 109 and written.n_frames == 601 and written.names == load(n).names
    # The project replays to the same markers.
    assert main(["apply", str(tmp_path / "mix.json"), "-o", str(tmp_path / "again.npz")]) == 0
    assert np.abs(load(tmp_path / "again.npz").positions - written.positions).max() < 1e-4  # C3D stores float32
    zero = tmp_path / "zero.npz"
    assert main(["transfer", n, s, "-k", str(K), "--amount", "0", "-o", str(zero)]) == 0
    assert np.abs(load(zero).positions - load(n).positions).max() < 1e-9
    t = _json(capsys, ["transfer", n, angry, "-k", str(K), "--translate", "-o", str(tmp_path / "angry.trc")])
    assert t["mode"] == "translate" and len(t["offsets"]) == len(t["components"]) >= 1
    assert t["moved_share"]["brows"] > 0.8
    capsys.readouterr()
    assert main(["transfer", n, angry, "-k", str(K), "--translate", "-o", str(tmp_path / "angry2.c3d")]) == 0
    text = capsys.readouterr().out
    assert "moved by" in text and "brows" in text and "written to" in text


def test_cli_edit_markers(demo, capsys, tmp_path):
    n, s = str(demo / "neutral.c3d"), str(demo / "sad.c3d")
    same = tmp_path / "same.c3d"
    assert main(["edit", n, "-k", str(K), "-o", str(same)]) == 0
    assert np.abs(load(same).positions - load(n).positions).max() < 1e-4
    muted = tmp_path / "muted.trc"
    e = _json(capsys, ["edit", n, "-k", str(K), "--zero", "1", "-o", str(muted)])
    assert e["n_components"] == K
    change = np.abs(load(muted).positions - load(n).positions).max()
    assert change > 0.2  # the largest component (speech) muted
    model = tmp_path / "model.npz"
    assert main(["decompose", n, s, "-k", str(K), "-o", str(model)]) == 0
    projected = tmp_path / "projected.npz"
    assert main(["edit", s, "--model", str(model), "-o", str(projected)]) == 0
    assert np.abs(load(projected).positions - load(s).positions).max() < 1e-4


def test_cli_own_markers_with_stable_markers(demo, tmp_path, capsys, takes):
    """A user's own markers (names rtedit does not know, so no regions): left as they are the head's motion takes
    components and ICA misses the blinks; with --stable-markers auto (the least-moving markers) it finds them."""
    paths = []
    for name, emotion in (("a.c3d", "neutral"), ("b.c3d", "sad")):
        t = load(demo / f"{emotion}.c3d")
        save(replace(t, names=tuple(f"M{i:03d}" for i in range(t.n_points)), regions={}), tmp_path / name)
        paths.append(str(tmp_path / name))
    from rtedit.decompose.model_file import load_model
    blink = truth(takes, ("neutral", "sad"), "blink")[:, 0]
    found = {}
    for label, extra in (("as is", []), ("auto", ["--stable-markers", "auto"]),
                         ("named", ["--stable-markers", "M108,M107,M106,M105,M102,M101"])):
        model = tmp_path / f"{label}.npz"
        assert main(["decompose", *paths, "-k", str(K), "-o", str(model)] + extra) == 0
        found[label] = float(np.abs(corr(blink, load_model(model).sources_)).max())
    print(f"own markers, blink found with |corr| {found}")
    assert found["as is"] < 0.5 and found["auto"] >= 0.9 and found["named"] >= 0.9
    err = _one_line(capsys, ["decompose", *paths, "--stable-markers", "M100,NOPE"])
    assert "a.c3d: --stable-markers: no marker named 'NOPE'" in err


def test_stable_markers_are_kept_in_a_project(demo, tmp_path, capsys):
    """A project made with --stable-markers replays with them: apply gives the transfer's result again."""
    from rtedit.edit.project import load_project
    paths = []
    for name, emotion in (("a.c3d", "neutral"), ("b.c3d", "sad")):
        t = load(demo / f"{emotion}.c3d")
        save(replace(t, names=tuple(f"M{i:03d}" for i in range(t.n_points)), regions={}), tmp_path / name)
        paths.append(str(tmp_path / name))
    names = load(demo / "neutral.c3d").names
    jaw = f"M{names.index('Chin_C'):03d}:M{names.index('NoseBone_C'):03d}"  # the own names say nothing of a jaw
    project, out = tmp_path / "p.json", tmp_path / "x.npz"
    assert main(["transfer", *paths, "-k", str(K), "--align-dof", jaw, "--stable-markers", "auto",
                 "--project", str(project), "-o", str(out)]) == 0
    assert load_project(project).settings.prepare.stable_markers == ("auto",)
    assert main(["apply", str(project), "-o", str(tmp_path / "again.npz")]) == 0
    np.testing.assert_allclose(load(tmp_path / "again.npz").positions, load(out).positions, atol=1e-9)
    assert main(["transfer", *paths, "-k", str(K), "--align-dof", jaw, "-o", str(tmp_path / "plain.npz")]) == 0
    assert np.abs(load(tmp_path / "plain.npz").positions - load(out).positions).max() > 1e-3  # it made a difference


def test_cli_bad_marker_files_are_one_line(demo, capsys, tmp_path):
    n = str(demo / "neutral.c3d")
    broken = tmp_path / "broken.c3d"
    broken.write_bytes((demo / "sad.c3d").read_bytes()[:700])
    err = _one_line(capsys, ["transfer", n, str(broken), "-o", str(tmp_path / "x.c3d")])
    assert "broken.c3d" in err
    take = load(n)
    fewer = replace(take, positions=take.positions[:, 1:], names=take.names[1:], regions={}, ids=None)
    save(fewer, tmp_path / "fewer.c3d")
    err = _one_line(capsys, ["decompose", n, str(tmp_path / "fewer.c3d")])
    assert "same markers" in err and "fewer.c3d" in err
    err = _one_line(capsys, ["transfer", n, str(demo / "sad.c3d"), "-o", str(tmp_path / "x.bvh")])
    assert "markers are written as" in err
    err = _one_line(capsys, ["transfer", n, str(demo / "sad.c3d"), "--mix", "30", "--amount", "0.3",
                             "-o", str(tmp_path / "x.c3d")])
    assert "--amount and --mix" in err
    err = _one_line(capsys, ["transfer", n, str(demo / "sad.c3d"), "--mix", "5000", "-o", str(tmp_path / "x.c3d")],
                    status=2)
    assert "--mix" in err


def _openface_csv(path, take, step: int = 4):
    """A take's 68 Multi-PIE landmarks as OpenFace 2.x writes them (mm, camera coordinates, 30 fps)."""
    face = take.face
    lm = face.deform(take.weights[::step], vertices=face.landmarks_multipie68)
    head = take.head[::step]
    lm = np.einsum("fij,fpj->fpi", head[:, :3, :3], lm) + head[:, None, :3, 3]
    lm = lm + np.random.default_rng(1).normal(0.0, NOISE, lm.shape)
    cam = lm * 10.0 * np.array([1.0, -1.0, -1.0]) + (15.0, -30.0, 600.0)
    cols = ["frame", "face_id", "timestamp", "confidence", "success"]
    cols += [f"{a}_{i}" for a in "XYZ" for i in range(68)]
    lines = [", ".join(cols)]
    for f in range(len(cam)):
        row = [f"{f + 1}", "0", f"{f * step / take.fps:.3f}", "0.98", "1"]
        row += [f"{v:.4f}" for a in range(3) for v in cam[f, :, a]]
        lines.append(", ".join(row))
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def test_cli_openface_tracks_join_and_transfer(takes, tmp_path, capsys):
    """OpenFace CSV tracks (68 landmarks, their head motion in them) go through the same commands."""
    n = _openface_csv(tmp_path / "neutral.csv", takes["neutral"])
    s = _openface_csv(tmp_path / "sad.csv", takes["sad"])
    a = _json(capsys, ["analyze", n, s, "-k", "6"])
    assert {"mouth", "upper_lip", "lower_lip", "jaw", "brows", "eyelids"} <= set(a["regions"])
    assert "stable" not in a["regions"]
    r = _json(capsys, ["transfer", n, s, "-k", "6", "--mix", "100", "-o", str(tmp_path / "sad-neutral.trc")])
    assert r["moved_share"]["brows"] == pytest.approx(1.0, abs=0.1)
    out = load(tmp_path / "sad-neutral.trc")
    assert out.n_points == 68 and out.fps == pytest.approx(30.0)


def _weights_csv(path) -> tuple:
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    assert header[:2] == ["frame", "time"]
    return header[2:], np.array([[float(v) for v in line.split(",")[2:]] for line in lines[1:]])


def test_cli_weights_drive_the_face(demo, takes, capsys, tmp_path):
    """--weights writes the result's expression weights (one column per shape): for the unedited neutral take they
    give back its true mesh (0.3 mm noise and head motion in the markers); after a 100 % sad mix the sad shapes
    are at the sad take's level and the speech is the neutral take's."""
    from rtedit.face import load_default_face
    n, s = str(demo / "neutral.c3d"), str(demo / "sad.c3d")
    e = _json(capsys, ["edit", n, "-k", str(K), "-o", str(tmp_path / "same.c3d"), "--weights",
                       str(tmp_path / "same.csv")])
    assert e["weights"] == str(tmp_path / "same.csv")
    names, w = _weights_csv(tmp_path / "same.csv")
    face, take = load_default_face(), takes["neutral"]
    assert len(w) == take.n_frames and set(names) == set(face.expression_names)
    full = np.zeros((len(w), len(face.expression_names)))
    full[:, [face.expression_index(x) for x in names]] = w
    frames = slice(None, None, 60)
    error = np.linalg.norm(face.deform(full[frames]) - take.mesh(frames, rigid=False), axis=-1)
    area = error[:, :face.narrow_face_vertex_count].mean()
    print(f"fitted weights' mesh {area:.4f} cm from the true mesh over the narrow face area")
    assert area < 0.03
    jaw = names.index("jawOpen")
    assert corr(take.weights[:, face.expression_index("jawOpen")], w[:, [jaw]])[0] > 0.99
    assert main(["transfer", n, s, "-k", str(K), "--mix", "100", "-o", str(tmp_path / "sad.c3d"), "--weights",
                 str(tmp_path / "sad.csv")]) == 0
    names, w = _weights_csv(tmp_path / "sad.csv")
    sad = takes["sad"]
    for shape in ("browInnerUp_L", "mouthFrown_R"):
        assert w[:, names.index(shape)].mean() == pytest.approx(sad.weights[:, face.expression_index(shape)].mean(),
                                                                 abs=0.05)
    assert corr(take.weights[:, face.expression_index("jawOpen")], w[:, [names.index("jawOpen")]])[0] > 0.97
    err = _one_line(capsys, ["edit", n, "-o", str(tmp_path / "x.c3d"), "--weights", str(tmp_path / "w.txt")])
    assert ".csv" in err
    own = load(n)
    save(replace(own, names=tuple(f"M{i}" for i in range(own.n_points)), regions={}), tmp_path / "own.c3d")
    err = _one_line(capsys, ["edit", str(tmp_path / "own.c3d"), "-o", str(tmp_path / "y.c3d"), "--weights",
                             str(tmp_path / "w.csv")])
    assert "on rtedit's face" in err and not (tmp_path / "y.c3d").exists()
