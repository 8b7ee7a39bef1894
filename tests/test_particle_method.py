"""The method on explosions (the paper's 7.3): decomposition, scale about a frame, joined transfer, attributes.

Small particle counts (3,000) keep each test to a few seconds; the
decomposition of 100,000 particles is timed in benchmarks/bench_particle_ica.py.
"""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from rtedit import pipeline
from rtedit.analysis.plume import component_features, plume_signals
from rtedit.cli import main
from rtedit.decompose import MotionICA
from rtedit.decompose.fastica import centred_gram, whiten
from rtedit.edit import Scale
from rtedit.edit.operations import EditContext, EditError, Groups, from_dict
from rtedit.edit.settings import Decomposition, Settings
from rtedit.edit.transfer import TransferSpec
from rtedit.io import load, save
from rtedit.synth.explosion import explosion

N = 3000
K5 = Settings(decomposition=Decomposition(5))


@pytest.fixture(scope="module")
def cloud():
    return explosion(N, seed=0)


@pytest.fixture(scope="module")
def fitted(cloud):
    return pipeline.decompose([cloud], K5).model


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """The same particles (emitter and seed) at two buoyancies, and a run with other particles."""
    folder = tmp_path_factory.mktemp("explosions")
    paths = {"weak": folder / "weak.npz", "strong": folder / "strong.npz", "fewer": folder / "fewer.npz"}
    save(explosion(N, seed=0, buoyancy=120.0), str(paths["weak"]))
    save(explosion(N, seed=0, buoyancy=220.0), str(paths["strong"]))
    save(explosion(N // 2, seed=0), str(paths["fewer"]))
    return {k: str(v) for k, v in paths.items()}


def _best(model, name):
    return component_features(model)["best"][name]


# The Gram route ---------------------------------------------------------------------------------------------

def test_the_gram_matrix_is_centred_block_by_block_without_losing_a_small_motion_on_a_large_offset():
    rng = np.random.default_rng(0)
    motion = rng.normal(size=(40, 5000)) * 1e-3
    x = motion + 1e6  # a millimetre of motion a thousand kilometres out
    exact = (motion - motion.mean(0)) @ (motion - motion.mean(0)).T
    got = centred_gram(x, x.mean(axis=0))
    assert np.abs(got - exact).max() < 1e-6 * np.abs(exact).max()  # x itself holds the motion to 1e-7
    m = x.mean(axis=0)  # the Gram matrix of X less the mean's share, centred after: cancellation
    uncentred = x @ x.T - np.outer(x @ m, np.ones(40)) - np.outer(np.ones(40), x @ m) + m @ m
    assert np.abs(uncentred - exact).max() > 1e-2 * np.abs(exact).max()
    white = whiten(x, 3)
    assert np.allclose(white.scores.T @ white.scores / 40, np.eye(3), atol=1e-9)
    np.testing.assert_allclose(white.dewhiten, (x - m).T @ white.scores / 40, rtol=0, atol=1e-9)


def test_spatial_ica_recovers_independent_maps_under_correlated_time_courses():
    rng = np.random.default_rng(1)
    maps = np.c_[rng.laplace(size=20000), rng.uniform(-1, 1, 20000), rng.exponential(size=20000) - 1.0]
    t = np.linspace(0, 1, 90)
    courses = np.c_[t, t ** 2, np.sin(3 * t)]  # all rising: correlated in time (0.97 between the first two)
    x = courses @ maps.T + 1e-4 * rng.normal(size=(90, 20000))
    spatial = MotionICA(3, independence="spatial").fit(x)
    found = np.abs(np.corrcoef(maps.T, spatial.mixing_.T)[:3, 3:]).max(axis=1)
    assert found.min() > 0.99
    centred = courses - courses.mean(0)
    assert np.abs(np.corrcoef(centred.T, spatial.sources_.T)[:3, 3:]).max(axis=1).min() > 0.99
    temporal = MotionICA(3).fit(x)
    assert np.abs(spatial.reconstruction() - temporal.reconstruction()).max() < 1e-9  # the same 3 components


# Component facts --------------------------------------------------------------------------------------------

def test_component_facts_on_the_explosion(cloud, fitted):
    assert fitted.independence == "spatial" and fitted.converged_
    facts = component_features(fitted)
    assert len(facts["components"]) == 5
    assert abs(facts["best"]["height"]["r"]) >= 0.9
    assert abs(facts["best"]["drift"]["r"]) >= 0.95
    assert abs(facts["best"]["radius"]["r"]) >= 0.7
    # The burst (0.1 s, under a metre of a 30 m rise) is below what 5 components resolve: reported, not found.
    assert abs(facts["best"]["burst"]["r"]) < 0.6
    assert facts["best"]["height"]["component"] != facts["best"]["drift"]["component"]
    assert abs(sum(fitted.explained_variance_) - 1.0) < 0.05  # the shares sum to what the 5 components hold


def test_decompose_json_and_text_name_the_best_components(files, capsys):
    assert main(["decompose", files["weak"], "-k", "5", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    rows = s["component_features"]
    assert [r["component"] for r in rows] == [1, 2, 3, 4, 5]
    assert all(set(r) == {"component", "height", "radius", "burst", "drift"} for r in rows)
    best = s["best_components"]["height"]
    assert abs(best["r"]) >= 0.9 and abs(rows[best["component"] - 1]["height"]) == abs(best["r"])
    assert main(["decompose", files["weak"], "-k", "5"]) == 0
    text = capsys.readouterr().out
    assert f"height: component {best['component']} (r = " in text and "radius: component" in text
    assert "burst: component" in text


def test_analyze_reads_the_plume_as_decompose_does(files, capsys):
    assert main(["decompose", files["weak"], "-k", "5", "--json"]) == 0
    decomposed = json.loads(capsys.readouterr().out)
    assert main(["analyze", files["weak"], "-k", "5", "--json"]) == 0
    analysed = json.loads(capsys.readouterr().out)
    assert analysed["component_features"] == decomposed["component_features"]
    assert [r["component"] for r in analysed["components"]] == [1, 2, 3, 4, 5]
    assert main(["analyze", files["weak"], "-k", "5"]) == 0
    text = capsys.readouterr().out
    best = decomposed["best_components"]["height"]
    assert "plume (" in text and f"height: component {best['component']} (r = " in text


# Scale about a frame -----------------------------------------------------------------------------------------

def test_scale_about_a_frame_by_hand():
    u = np.array([[1.0, 10.0], [2.0, 20.0], [4.0, 40.0], [-1.0, 5.0]])
    ctx = EditContext(1.0, np.eye(2))
    out, _, _ = Scale(0, 3.0, anchor=1).apply(u, np.zeros((4, 2)), Groups.identity(2), ctx)
    # u' = u(F) + A (u - u(F)) with u(F) = 2: 2 + 3 (1 - 2) = -1, 2, 2 + 3 * 2 = 8, 2 + 3 (-3) = -7
    np.testing.assert_array_equal(out[:, 0], [-1.0, 2.0, 8.0, -7.0])
    np.testing.assert_array_equal(out[:, 1], u[:, 1])
    zero, _, _ = Scale(1, 0.0, anchor=2).apply(u, np.zeros((4, 2)), Groups.identity(2), ctx)
    np.testing.assert_array_equal(zero[:, 1], [40.0] * 4)  # zero about a frame holds that frame's value
    plain, _, _ = Scale(0, 3.0).apply(u, np.zeros((4, 2)), Groups.identity(2), ctx)
    np.testing.assert_array_equal(plain[:, 0], 3 * u[:, 0])  # the paper's u' = a u
    with pytest.raises(EditError, match="past the end"):
        Scale(0, 2.0, anchor=4).apply(u, np.zeros((4, 2)), Groups.identity(2), ctx)
    for bad in (-1, 1.5, True, "0"):
        with pytest.raises(EditError, match="anchor"):
            Scale(0, 2.0, anchor=bad)


def test_scale_about_a_frame_keeps_that_frame_exactly_with_a_range(fitted):
    u = fitted.sources_
    rec = Scale(1, 1.7, (20, 90), 0.3, anchor=50)
    out, _, _ = rec.apply(u, np.zeros((u.shape[0], 1)), Groups.identity(5), EditContext(33.0, fitted.mixing_))
    assert out[50, 1] == u[50, 1]
    w = np.zeros(u.shape[0])
    from rtedit.edit.operations import window
    w = window(u.shape[0], (20, 90), int(round(0.3 * 33.0)))
    np.testing.assert_allclose(out[:, 1], u[:, 1] + 0.7 * w * (u[:, 1] - u[50, 1]), rtol=0, atol=1e-12)


def test_anchor_round_trips_in_records_and_projects(files, tmp_path):
    rec = Scale(0, 1.5, (0, 60), 0.2, anchor=0)
    d = rec.to_dict()
    assert d["anchor"] == 0 and from_dict(d) == rec
    assert "anchor" not in Scale(0, 1.5).to_dict()  # old records read and write as before
    project = tmp_path / "p.json"
    out = tmp_path / "o.npz"
    assert main(["edit", files["weak"], "-k", "5", "--scale", "1:1.5@0", "-o", str(out), "--project",
                 str(project)]) == 0
    saved = json.loads(project.read_text())
    assert saved["edits"] == [{"op": "scale", "component": 0, "factor": 1.5, "frames": None, "fade": 0.2, "anchor": 0}]
    again = tmp_path / "again.npz"
    assert main(["apply", str(project), "-o", str(again)]) == 0
    np.testing.assert_array_equal(load(str(again)).positions, load(str(out)).positions)
    saved["edits"][0]["anchor"] = -3
    project.write_text(json.dumps(saved))
    from rtedit.edit.project import ProjectError, load_project
    with pytest.raises(ProjectError, match="anchor"):
        load_project(project)


def test_scale_about_a_frame_on_the_command_line(files, tmp_path, capsys):
    for text, code in (("1:1.5@-1", 2), ("1:1.5@", 2), ("1:1.5@x", 2), ("1:1.5@120", 1), ("1:1.5@119", 0)):
        out = tmp_path / f"e{code}.npz"
        assert main(["edit", files["weak"], "-k", "5", f"--scale={text}", "-o", str(out), "--force"]) == code, text
        err = capsys.readouterr().err
        if code:
            assert len(err.strip().splitlines()) == 1 and "--scale" in err and "Traceback" not in err
        else:
            edited, original = load(str(out)), load(files["weak"])
            np.testing.assert_array_equal(edited.positions[119], original.positions[119])


def test_height_by_one_and_a_half_about_the_first_frame(cloud, fitted):
    h = _best(fitted, "height")["component"] - 1
    result = pipeline.produce(fitted, [Scale(h, 1.5, anchor=0)], K5, [cloud]).result
    before, after = plume_signals(cloud.positions, cloud.alive), plume_signals(result.positions, result.alive)
    assert after.height[-1] - before.height[-1] >= 0.30 * before.rise()
    np.testing.assert_array_equal(result.positions[0], cloud.positions[0])
    assert result.n_points == cloud.n_points
    np.testing.assert_array_equal(result.ids, cloud.ids)
    np.testing.assert_array_equal(result.alive_mask, cloud.alive_mask)
    assert result.positions[..., 1].min() >= 0.0  # the ground rule: none below the input's lowest height
    # without the anchor the paper's scale moves the first frame (and the ground rule has to hold it up)
    plain = pipeline.produce(fitted, [Scale(h, 1.5)], K5, [cloud]).result
    assert np.abs(plain.positions[0] - cloud.positions[0]).max() > 0.5


def test_zeroing_the_drift_component_removes_the_drift(cloud, fitted):
    """Over seeds the drift component holds 89-97 % of the drift (median 92 %; the rise holds the rest)."""
    removed = []
    for seed, (motion, model) in enumerate([(cloud, fitted)] + [
            (m, pipeline.decompose([m], K5).model) for m in (explosion(N, seed=1), explosion(N, seed=2))]):
        d = _best(model, "drift")["component"] - 1
        result = pipeline.produce(model, [Scale(d, 0.0, anchor=0)], K5, [motion]).result
        before = plume_signals(motion.positions, motion.alive).horizontal_drift()
        after = plume_signals(result.positions, result.alive).horizontal_drift()
        assert before > 3.0  # the wind carries the plume some metres
        np.testing.assert_array_equal(result.positions[0], motion.positions[0])
        removed.append(1 - after / before)
    assert min(removed) >= 0.85 and np.median(removed) >= 0.90, removed


def test_the_edit_report_gives_the_plume_and_the_ground(files, tmp_path, capsys):
    assert main(["edit", files["weak"], "-k", "5", "--scale", "1:1.5@0", "-o", str(tmp_path / "e.npz"), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["plume"]["top_first"][0] == s["plume"]["top_first"][1]
    assert s["plume"]["rise"][1] > s["plume"]["rise"][0]
    assert s["ground"] == 0.0 and s["clamped"] >= 0 and 0 <= s["clamped_share"] < 0.1


# Joined explosions -------------------------------------------------------------------------------------------

def test_transfer_gives_the_weak_explosion_the_strong_ones_rise(files, tmp_path, capsys):
    out = tmp_path / "t.npz"
    assert main(["transfer", files["weak"], files["strong"], "-k", "5", "-o", str(out), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    weak, strong, result = (load(p) for p in (files["weak"], files["strong"], str(out)))
    tops = [plume_signals(m.positions, m.alive).height[-1] for m in (weak, strong, result)]
    assert tops[1] - tops[0] > 5.0  # the stronger buoyancy rises higher
    assert (tops[2] - tops[0]) / (tops[1] - tops[0]) >= 0.6
    assert s["moved_share"] == pytest.approx((tops[2] - tops[0]) / (tops[1] - tops[0]), rel=1e-6)
    assert len(s["difference_shares"]) == 5 and abs(sum(s["difference_shares"]) - 1) < 1e-9
    np.testing.assert_array_equal(result.ids, weak.ids)
    assert result.n_frames == weak.n_frames and result.positions[..., 1].min() >= 0.0
    assert np.abs(result.positions[0] - weak.positions[0]).max() < 0.05  # both start alike: frame 0 hardly moves
    assert main(["transfer", files["weak"], files["strong"], "-k", "5", "-o", str(tmp_path / "t2.npz")]) == 0
    text = capsys.readouterr().out
    assert "of the way from A's to B's" in text and "differ between weak.npz and strong.npz" in text


def test_particles_that_do_not_correspond_are_refused(files, tmp_path, capsys):
    code = main(["transfer", files["weak"], files["fewer"], "-o", str(tmp_path / "x.npz")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and len(err) == 1
    assert f"fewer.npz has {N // 2} particles, weak.npz {N}" in err[0] and "registration problem" in err[0]
    strong = load(files["strong"])
    other_ids = replace(strong, ids=strong.ids + 7)
    save(other_ids, str(tmp_path / "other_ids.npz"))
    assert main(["decompose", files["weak"], str(tmp_path / "other_ids.npz")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "has no particle with id 0" in err[0] and "do not correspond" in err[0]
    save(explosion(N, seed=5, buoyancy=220.0), str(tmp_path / "seed5.npz"))  # the same ids, another seed
    assert main(["transfer", files["weak"], str(tmp_path / "seed5.npz"), "-o", str(tmp_path / "y.npz")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "seed5.npz's particles are born elsewhere than weak.npz's" in err[0], err


def test_particles_in_another_order_join_by_id(files, tmp_path):
    weak, strong = load(files["weak"]), load(files["strong"])
    order = np.random.default_rng(2).permutation(N)
    shuffled = replace(strong, positions=strong.positions[:, order], ids=strong.ids[order], names=None,
                       attributes={k: v[:, order] for k, v in strong.attributes.items()},
                       alive=None if strong.alive is None else strong.alive[:, order])
    a = pipeline.decompose([weak, strong], K5).model
    b = pipeline.decompose([weak, shuffled], K5).model
    np.testing.assert_allclose(b.data_.x, a.data_.x, rtol=0, atol=0)
    np.testing.assert_allclose(b.sources_, a.sources_, atol=1e-9)


# Attributes --------------------------------------------------------------------------------------------------

def test_temperature_decomposed_with_the_positions(cloud, tmp_path):
    settings = Settings(decomposition=Decomposition(5, attributes=("temperature",)))
    model = pipeline.decompose([cloud], settings).model
    fd = model.data_
    assert fd.x.shape[1] == 4 * N and fd.attribute_names == ("temperature",)
    pos_var = fd.x[:, :3 * N].var(axis=0).mean()
    assert fd.x[:, 3 * N:].var(axis=0).mean() == pytest.approx(pos_var, rel=1e-9)  # scaled to the positions'
    # no edit: the temperature comes back as it was (float32, as stored)
    same = pipeline.produce(model, [], settings, [cloud]).result
    np.testing.assert_allclose(same.attributes["temperature"], cloud.attributes["temperature"], rtol=0, atol=1e-3)
    np.testing.assert_array_equal(same.attributes["age"], cloud.attributes["age"])
    # an edit carries the temperature with the motion: the same u' drives both, frame F stays as it was
    h = _best(model, "height")["component"] - 1
    edited = pipeline.produce(model, [Scale(h, 1.5, anchor=0)], settings, [cloud])
    du = edited.edited.sources[:, h] - model.sources_[:, h]
    map_t = model.mixing_[3 * N:, h] / fd.attribute_scales[0]
    change = edited.result.attributes["temperature"].astype(float) - same.attributes["temperature"]
    np.testing.assert_allclose(change, np.outer(du, map_t), rtol=0, atol=0.05)
    assert np.abs(change).max() > 20.0  # kelvin: the colours change
    np.testing.assert_array_equal(edited.result.attributes["temperature"][0], same.attributes["temperature"][0])
    # without --attributes the temperature stays as it was while the particles move
    plain = pipeline.produce(pipeline.decompose([cloud], K5).model, [Scale(h, 1.5, anchor=0)], K5, [cloud]).result
    np.testing.assert_array_equal(plain.attributes["temperature"], cloud.attributes["temperature"])
    # settings, projects and model files keep the attributes
    assert Settings.from_dict(settings.to_dict()) == settings
    from rtedit.decompose.model_file import load_model, save_model
    save_model(model, str(tmp_path / "m.npz"))
    back = load_model(str(tmp_path / "m.npz"))
    assert back.data_.attribute_names == ("temperature",) and back.data_.attribute_scales == fd.attribute_scales
    from rtedit.decompose.project_into import project_into
    np.testing.assert_allclose(project_into(back, cloud).sources_, model.sources_, atol=1e-8)


def test_a_transfer_with_temperature_brings_the_temperatures_toward_the_other_explosions(files):
    weak, strong = load(files["weak"]), load(files["strong"])
    settings = Settings(decomposition=Decomposition(5, attributes=("temperature",)), transfer=TransferSpec())
    result = pipeline.run([weak, strong], settings).result
    ta, tb, tr = (m.attributes["temperature"].astype(float) for m in (weak, strong, result))
    assert np.sqrt(((tr - tb) ** 2).mean()) < 0.95 * np.sqrt(((ta - tb) ** 2).mean())
    plain = pipeline.run([weak, strong], replace(settings, decomposition=Decomposition(5))).result
    np.testing.assert_array_equal(plain.attributes["temperature"], weak.attributes["temperature"])


def test_attributes_on_the_command_line(files, tmp_path, capsys):
    assert main(["decompose", files["weak"], "-k", "5", "--attributes", "temperature", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["dims"] == 4 * N and [a["name"] for a in s["attributes"]] == ["temperature"]
    assert main(["decompose", files["weak"], "--attributes", "density"]) == 1
    assert "no particle attribute 'density' (it has temperature, age)" in capsys.readouterr().err
    from rtedit.synth import generate
    save(generate("walk", cycles=1), str(tmp_path / "walk.bvh"))
    assert main(["decompose", str(tmp_path / "walk.bvh"), "--attributes", "temperature"]) == 1
    assert "is for particles" in capsys.readouterr().err
    assert main(["decompose", files["weak"], "--attributes", "temperature,temperature"]) == 2
    capsys.readouterr()


def test_skeleton_options_on_particles_are_refused(files, tmp_path, capsys):
    for extra, says in ((["--loop", "2"], "--loop tiles a skeletal cycle"),
                        (["--representation", "quaternions"], "--representation quaternions is for skeletons")):
        assert main(["decompose", files["weak"], "-k", "3", *extra]) == 1
        assert says in capsys.readouterr().err
    assert main(["analyze", files["weak"], "-k", "3", "--plot", str(tmp_path / "p.txt")]) == 2
    assert "name it .png" in capsys.readouterr().err and not (tmp_path / "p.txt").exists()


def test_correspondence_refusals_say_why(tmp_path):
    """Another unit is named as such (not as particles born elsewhere); a point emitter has no spread."""
    from rtedit.decompose.particles import join_particles
    from rtedit.errors import RteditError
    weak = explosion(300, frames=12)
    in_cm = replace(weak, positions=100.0 * weak.positions, units="cm")
    with pytest.raises(RteditError, match="input 2 is in cm, input 1 in m: convert one first"):
        join_particles([weak, in_cm])
    point = replace(weak, positions=np.ones_like(weak.positions))  # every particle born at one point
    moved = replace(point, positions=point.positions + 0.5)
    with pytest.raises(RteditError, match="born elsewhere"):
        join_particles([point, moved])
    assert join_particles([point, point]).x.shape[0] == 2 * point.n_frames
