"""Style transfer against ground truth (issue 13): the posture descriptor's known answers, then the
Bandai-Namco set, where the normal run given a walk's style is compared with the run performed in it."""

from __future__ import annotations


import numpy as np
import pytest

from rtedit.analysis import style_truth as st
from rtedit.motion import facing
from rtedit.motion.kinematics import positions
from rtedit.motion.roles import roles_of
from rtedit.synth import generate
from tests.conftest import clip_path

NAMED = ("old", "tired", "sad", "happy", "angry", "giant")
LOOPS = 4


def moved(motion, angle: float, shift) -> object:
    """The motion turned about the vertical by ``angle`` and carried by ``shift``."""
    turned = facing.turn(motion, angle)
    tr = turned.translations.copy()
    tr[:, 0] += shift
    return turned.replace(translations=tr)


@pytest.fixture(scope="module")
def walk():
    return generate("walk")


# Known answers ------------------------------------------------------------------------------------


def test_descriptor_ignores_where_the_body_is_and_which_way_it_faces(walk):
    d = st.descriptor(walk)
    again = st.descriptor(moved(walk, 2.0, [310.0, 0.0, -75.0]))
    assert d.shape == (len(st.body_joints(walk)), 3)
    np.testing.assert_allclose(again, d, atol=1e-9)


def test_heading_frame_puts_the_hips_across_and_the_pelvis_at_the_origin(walk):
    roles = roles_of(walk.skeleton)
    joints = list(st.body_joints(walk))
    frames = st.posture_frames(moved(walk, -1.1, [5.0, 0.0, 5.0]))
    left, right, pelvis = (joints.index(roles.get(r)) for r in ("left_hip", "right_hip", "pelvis"))
    across = frames[:, left] - frames[:, right]
    np.testing.assert_allclose(frames[:, pelvis], 0.0, atol=1e-12)
    np.testing.assert_allclose(across[:, 2], 0.0, atol=1e-9)  # facing is measured across the hips
    assert np.all(across[:, 0] > 0)                            # facing +Z, the left hip is on +X
    # Turning keeps lengths: each joint's distance from the pelvis over body height.
    p = positions(walk)
    from rtedit.motion.kinematics import height
    dist = np.linalg.norm(p[:, joints] - p[:, [roles.get("pelvis")]], axis=-1) / height(walk)
    np.testing.assert_allclose(np.linalg.norm(frames, axis=-1), dist, atol=1e-9)


def test_ground_root_is_not_part_of_the_body():
    from rtedit.io import load
    from tests.conftest import MOCAP, require
    path = MOCAP / "bandai" / "dataset-1_walk_old_001.bvh"
    require(path.is_file(), f"clip {path} not found")
    m = load(path)
    assert 0 not in st.body_joints(m) and m.skeleton.names[0] == "joint_Root"


def test_share_is_one_at_the_truth_zero_at_the_base_and_linear_between():
    rng = np.random.default_rng(0)
    base, truth = rng.normal(size=(22, 3)), rng.normal(size=(22, 3))
    assert st.share(truth, base, truth) == 1.0
    assert st.share(base, base, truth) == 0.0
    assert st.share(0.25 * base + 0.75 * truth, base, truth) == pytest.approx(0.75)
    assert st.share(2 * base - truth, base, truth) == pytest.approx(-1.0)
    assert np.isnan(st.share(base, base, base))
    np.testing.assert_allclose(st.baseline(base, truth, truth), base)
    np.testing.assert_allclose(st.baseline(base, truth + 1.0, truth), base + 1.0)


def test_gait_phase_starts_at_each_left_contact_and_rises_to_the_next(walk):
    from rtedit.motion.contacts import foot_contacts
    starts = st.contact_starts(foot_contacts(walk.skeleton, positions(walk), walk.fps)["Left"])
    phase = st.gait_phase(walk)
    assert starts.size >= 2
    np.testing.assert_allclose(phase[starts], 0.0, atol=1e-12)
    assert np.all((phase >= 0) & (phase < 1))
    inside = np.arange(starts[0], starts[1])
    np.testing.assert_allclose(phase[inside], (inside - starts[0]) / (starts[1] - starts[0]))


def test_phase_bins_average_back_to_the_descriptor(walk):
    phase = st.gait_phase(walk)
    per_bin = st.phase_descriptors(walk, phase=phase)
    counts = np.bincount(st.phase_bins(phase), minlength=st.N_BINS)
    assert per_bin.shape == (st.N_BINS, len(st.body_joints(walk)), 3) and np.all(counts > 0)
    np.testing.assert_allclose(np.tensordot(counts, per_bin, axes=1) / counts.sum(), st.descriptor(walk),
                               atol=1e-12)


def test_offsets_at_bin_centres_and_round_the_cycle():
    offsets = np.arange(10.0)[:, None]
    centres = (np.arange(10) + 0.5) / 10
    np.testing.assert_allclose(st.offsets_at(offsets, centres)[:, 0], np.arange(10.0))
    # Past the last centre the offset goes back toward the first: 9 at 0.95, halfway (4.5) at 0, 0 at 0.05.
    np.testing.assert_allclose(st.offsets_at(offsets, np.array([0.0, 0.99, 0.05]))[:, 0], [4.5, 5.4, 0.0])


def test_a_result_equal_to_the_base_keeps_everything_and_a_moved_one_does_not(walk):
    same = st.kept(walk, walk)
    assert same["frames"] and same["path"] and same["contacts"] and same["contact_lift"] == 0.0
    shifted = moved(walk, 0.0, [20.0, 0.0, 0.0])
    assert not st.kept(walk, shifted)["path"]
    lifted = moved(walk, 0.0, [0.0, 10.0, 0.0])
    assert st.kept(walk, lifted)["path"] and not st.kept(walk, lifted)["contacts"]
    assert not st.kept(walk, walk.frames(0, walk.n_frames - 1))["frames"]


# The Bandai-Namco set -----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def bandai(mocap):
    """Every named style evaluated both ways (the transfers made once for the module)."""
    from rtedit import pipeline
    from rtedit.edit.postprocess import PostOptions, finish
    from rtedit.edit.settings import Preparation, Settings
    from rtedit.edit.transfer import TransferSpec
    from rtedit.io import load
    from rtedit.motion.loops import tile

    def path(content, style):
        return clip_path(mocap, f"bandai/dataset-1_{content}_{style}_001.bvh")

    base_path, neutral_path = path("run", "normal"), path("walk", "normal")
    base, walk_neutral = tile(load(base_path), LOOPS), load(neutral_path)
    settings = Settings(prepare=Preparation(loops=(LOOPS, 1)), transfer=TransferSpec())
    learned = Settings(prepare=Preparation(loops=(LOOPS, 1, 1)), transfer=TransferSpec(neutral=True))
    phase = st.gait_phase(base)
    out = {}
    for s in NAMED:
        walk_style, truth = load(path("walk", s)), load(path("run", s))
        results = {"joined": pipeline.run([str(base_path), str(path("walk", s))], settings).result,
                   "neutral": pipeline.run([str(base_path), str(path("walk", s)), str(neutral_path)], learned).result}
        offsets = st.offsets_at(st.phase_offsets(walk_style, walk_neutral), phase)
        results["phase offset"] = finish(st.offset_positions(base, offsets), base, PostOptions()).motion
        out[s] = {"clips": (base, truth, walk_style, walk_neutral),
                  "eval": st.evaluate(base, truth, walk_style, walk_neutral, results)}
    return out


def test_the_baseline_is_the_base_plus_the_walks_constant_difference(bandai):
    base, truth, ws, wn = bandai["old"]["clips"]
    d = [st.descriptor(m) for m in (base, truth, ws, wn)]
    expected = 1 - np.linalg.norm(d[0] + d[2] - d[3] - d[1]) / np.linalg.norm(d[0] - d[1])
    assert bandai["old"]["eval"]["baseline"]["share"] == pytest.approx(expected)
    turned = moved(base, 0.7, [40.0, 0.0, 40.0])
    np.testing.assert_allclose(st.descriptor(turned), d[0], atol=1e-9)
    assert st.share(d[1], d[0], d[1]) == 1.0 and st.share(d[0], d[0], d[1]) == 0.0


def test_issue_calibration_counts_the_ground_root(bandai):
    """The issue's baseline figures (old 0.48, tired 0.33, sad 0.41, happy 0.21, angry 0.53, giant 0.31)
    come back within 0.03 only when the static joint_Root is counted as a joint: run_normal_001 carries
    its path on joint_Root, the other clips on Hips, so that "joint" relative to the pelvis is the clip's
    travel. The body alone gives the lower figures the acceptance is held to."""
    issue = {"old": 0.48, "tired": 0.33, "sad": 0.41, "happy": 0.21, "angry": 0.53, "giant": 0.31}
    for s, want in issue.items():
        base, truth, ws, wn = bandai[s]["clips"]
        every = np.arange(base.skeleton.n_joints)
        d = [st.descriptor(m, every) for m in (base, truth, ws, wn)]
        assert st.share(st.baseline(d[0], d[2], d[3]), d[0], d[1]) == pytest.approx(want, abs=0.03), s
        assert bandai[s]["eval"]["baseline"]["share"] < want - 0.05, s


def _better_way(bandai) -> tuple[str, dict]:
    ways = [w for w in ("joined", "neutral") if all(bandai[s]["eval"]["ways"][w] is not None for s in NAMED)]
    means = {w: float(np.mean([bandai[s]["eval"]["ways"][w]["share"] for s in NAMED])) for w in ways}
    best = max(means, key=means.get)
    return best, {s: bandai[s]["eval"]["ways"][best] for s in NAMED}


def _table(bandai) -> str:
    rows = []
    for s in NAMED:
        e = bandai[s]["eval"]
        cells = [f"baseline {e['baseline']['share']:.2f}"]
        cells += [f"{w} {'pending' if r is None else format(r['share'], '.2f')}" for w, r in e["ways"].items()]
        rows.append(f"{s}: " + ", ".join(cells))
    return "; ".join(rows)


def _comparable(bandai) -> tuple[list[str], dict]:
    """The named styles whose walk and run differ in the same way: the issue's own rule, a constant-offset
    baseline share of at least 0.15 ("below 0.15 for styles whose walk and run differ in kind").

    The issue's calibration (sad 0.41, happy 0.21) counted Bandai's static ground root as a joint, whose
    place relative to the pelvis is the clip's travel (test_issue_calibration_counts_the_ground_root);
    on the body alone, sad's and happy's walks differ from the normal walk the other way than their runs.
    """
    baseline = {s: bandai[s]["eval"]["baseline"]["share"] for s in NAMED}
    return [s for s in NAMED if baseline[s] >= 0.15], {s: round(v, 3) for s, v in baseline.items() if v < 0.15}


def test_acceptance_share_against_the_baseline(bandai):
    best, results = _better_way(bandai)
    shares = {s: r["share"] for s, r in results.items()}
    baseline = float(np.mean([bandai[s]["eval"]["baseline"]["share"] for s in NAMED]))
    mean = float(np.mean(list(shares.values())))
    comparable, differ_in_kind = _comparable(bandai)
    assert set(differ_in_kind) <= {"sad", "happy"} and len(comparable) >= 4, differ_in_kind
    low = {s: round(shares[s], 2) for s in comparable if shares[s] < 0.1}
    assert mean >= 0.8 * baseline and not low, (
        f"not reached: the better way ({best}) moves the posture a mean share of {mean:.3f} of the way "
        f"to the truth over {', '.join(NAMED)}, against 0.8 x the constant-offset baseline's {baseline:.3f} = "
        f"{0.8 * baseline:.3f}; below 0.1 among {comparable}: {low}. Per style: {_table(bandai)}")


def test_acceptance_lean_and_knee_move_toward_the_truth(bandai):
    best, results = _better_way(bandai)
    comparable, _ = _comparable(bandai)
    away = {s: [k for k, ok in results[s]["toward"].items() if not ok] for s in comparable}
    away = {s: ks for s, ks in away.items() if ks}
    assert not away, (
        f"the better way ({best}) moves away from the truth's " + "; ".join(
            f"{s}: " + ", ".join(_lean_knee(bandai[s]["eval"], results[s], k) for k in ks) for s, ks in away.items()))


def _lean_knee(e: dict, r: dict, k: str) -> str:
    walks = e["walk_style"][k] - e["walk_neutral"][k]
    return (f"{k} base {e['base'][k]:.1f} truth {e['truth'][k]:.1f} result {r[k]:.1f} "
            f"(the style's walk differs from the normal walk by {walks:+.1f})")


def test_acceptance_result_keeps_frames_path_and_contacts(bandai):
    best, results = _better_way(bandai)
    broken = {s: {k: r["kept"][k] for k in ("path_error", "contact_lift", "slide", "slide_limit")}
              for s, r in results.items() if not all(r["kept"][k] for k in ("frames", "path", "contacts"))}
    assert not broken, f"the better way ({best}) loses the base's frames, path or contacts: {broken}"


def test_phase_offset_proposal_beats_the_constant_offset_per_phase(bandai):
    """The walks' posture difference per phase, added at the base's phase (a time-varying transfer with
    no decomposition), against the constant offset: as far in the mean posture, further per phase."""
    ev = [bandai[s]["eval"] for s in NAMED]
    prop = [e["ways"]["phase offset"] for e in ev]
    assert np.mean([p["share"] for p in prop]) >= np.mean([e["baseline"]["share"] for e in ev])
    assert np.mean([p["phase_share"] for p in prop]) > np.mean([e["baseline"]["phase_share"] for e in ev])
    assert all(p["kept"]["frames"] and p["kept"]["path"] for p in prop)
