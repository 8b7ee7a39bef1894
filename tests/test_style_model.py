"""A style learned once (rtedit.edit.style_model): learning, the style file, applying it to other bases."""

from __future__ import annotations

import contextlib
import io
import json

import numpy as np
import pytest

from conftest import clip_path
from rtedit import pipeline
from rtedit.cli import main
from rtedit.edit import style_model as sm
from rtedit.edit.settings import Settings, SettingsError
from rtedit.edit.transfer import TransferSpec, posture
from rtedit.io import load


def _bandai(mocap, name: str) -> str:
    return str(clip_path(mocap, f"bandai/dataset-1_{name}_001.bvh"))


@pytest.fixture(scope="module")
def old_style(mocap, tmp_path_factory):
    """The old walk's style learned from the normal walk and given to the tiled normal run, the style saved."""
    folder = tmp_path_factory.mktemp("style")
    style, out = folder / "old.npz", folder / "direct.bvh"
    argv = ["transfer", _bandai(mocap, "run_normal"), _bandai(mocap, "walk_old"), "--style-neutral",
            _bandai(mocap, "walk_normal"), "--loop", "4", "-o", str(out), "--save-style", str(style), "--json"]
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        assert main(argv) == 0
    return {"style": style, "direct": out, "folder": folder, "summary": json.loads(printed.getvalue())}


def _run(argv, capsys) -> dict:
    code = main(argv)
    captured = capsys.readouterr()
    assert code == 0, captured.err
    return json.loads(captured.out)


def _error(argv, capsys, code: int = 1) -> str:
    """The one error line of a refused command: exit 1 for bad input, 2 for options that do not go together."""
    got = main(argv)
    err = capsys.readouterr().err
    assert got == code and "Traceback" not in err and err.count("\n") == 1, err
    return err


# ------------------------------------------------------------------------------------- numeric core

def test_gait_phase_is_linear_between_onsets_and_carries_on_outside():
    phase = sm.gait_phase(np.array([2, 12, 32]), 40)
    assert np.allclose(phase[[2, 7, 12, 22]], [0.0, 0.5, 0.0, 0.5])
    assert np.isclose(phase[0], 0.8) and np.isclose(phase[37], 0.25)   # before: the first cycle's rate; after: the last's
    assert sm.gait_phase(np.array([5]), 10) is None


def test_phase_curve_recovers_a_fourier_series_and_the_mean_without_phase():
    phase = np.random.default_rng(0).random(200)
    values = np.stack([1.5 + 0.3 * np.cos(2 * np.pi * phase), -2 + 0.7 * np.sin(4 * np.pi * phase)], axis=1)
    coef = sm.phase_curve(phase, values, order=2)
    assert np.allclose(coef[0], [1.5, -2]) and np.isclose(coef[1, 0], 0.3) and np.isclose(coef[4, 1], 0.7)
    assert np.allclose(sm.phase_values(coef, phase, 200), values)
    assert np.allclose(sm.phase_curve(None, values)[0], values.mean(axis=0))


def test_style_difference_is_zero_for_equal_clips_and_the_mean_difference_without_a_gait():
    rng = np.random.default_rng(1)
    u, phase = rng.normal(size=(50, 2)), rng.random(50)
    assert np.array_equal(sm.style_difference(u, u, (phase, phase, rng.random(30)), 30), np.zeros((30, 2)))
    d = sm.style_difference(u, u + [1.0, -2.0], (phase, None, phase), 7)
    assert d.shape == (7, 2) and np.allclose(d, [1.0, -2.0])


# ------------------------------------------------------------------------------------- the file

def test_save_load_round_trip_gives_equal_arrays(mocap, tmp_path):
    settings = Settings(transfer=TransferSpec(neutral=True))
    data = pipeline.load_inputs([_bandai(mocap, n) for n in ("run_normal", "walk_old", "walk_normal")])
    fitted = pipeline.decompose(data, settings, ("run", "old", "normal"))
    style = fitted.style
    assert style.names == ("normal", "old") and style.components
    sm.save_style(style, tmp_path / "old.npz")
    back = sm.load_style(tmp_path / "old.npz")
    assert back.components == style.components and back.names == style.names
    for name in ("mean_", "mixing_", "sources_", "explained_variance_"):
        assert np.array_equal(getattr(back.model, name), getattr(style.model, name)), name
    assert back.model.get_params() == style.model.get_params()
    assert np.array_equal(back.model.data_.x, style.model.data_.x)
    assert back.model.data_.frame_ranges == style.model.data_.frame_ranges
    for a, b in zip(back.model.data_.clips, style.model.data_.clips):
        for m, n in ((a.motion, b.motion), (a.original, b.original)):
            assert np.array_equal(m.rotations, n.rotations) and np.array_equal(m.translations, n.translations)
        assert np.array_equal(a.turned_by, b.turned_by) and (a.start, a.stop) == (b.start, b.stop)
    assert np.allclose(back.scores, style.scores, rtol=1e-12, atol=0)   # equal sources, summed in another memory order


def test_a_bad_style_file_is_one_line_naming_the_file(mocap, old_style, tmp_path, capsys):
    base = _bandai(mocap, "run_normal")
    out = str(tmp_path / "out.bvh")
    model = tmp_path / "model.npz"
    assert main(["decompose", _bandai(mocap, "walk_normal"), "-o", str(model)]) == 0
    capsys.readouterr()
    assert "not an rtedit style: key 'format' is 'rtedit-model/1'" in _error(
        ["transfer", base, "--style-model", str(model), "-o", out], capsys)
    err = _error(["transfer", base, "--style-model", base, "-o", out], capsys)
    assert err.startswith(f"rtedit: error: {base}: ") and "not an NPZ" in err
    z = dict(np.load(old_style["style"]))
    z["mixing"] = z["mixing"][:, :2]
    np.savez(tmp_path / "cut.npz", **z)
    assert "cut.npz: key 'sources' must have shape" in _error(
        ["transfer", base, "--style-model", str(tmp_path / "cut.npz"), "-o", out], capsys)
    z = dict(np.load(old_style["style"]))
    meta = json.loads(str(z["meta"]))
    meta["components"] = [9]
    z["meta"] = np.array(json.dumps(meta))
    np.savez(tmp_path / "comp.npz", **z)
    assert "comp.npz: key 'meta' components: component 10 does not exist" in _error(
        ["transfer", base, "--style-model", str(tmp_path / "comp.npz"), "-o", out], capsys)
    assert not (tmp_path / "out.bvh").exists()


# ------------------------------------------------------------------------------------- on real data

def test_style_neutral_moves_the_run_toward_the_styled_run(mocap, old_style):
    s = old_style["summary"]
    truth = posture(load(_bandai(mocap, "run_old")))["trunk_lean"]   # 26.5 degrees
    base, result = s["base"]["trunk_lean"], s["result"]["trunk_lean"]
    assert abs(base - 7.5) < 0.5 and abs(truth - 26.5) < 0.5
    assert abs(result - truth) < 0.3 * abs(base - truth), (base, result, truth)   # measured 26.0
    assert s["result"]["knee_flexion"] > s["base"]["knee_flexion"] + 3        # toward run_old's 53.6 from 40.2
    assert s["learned_from"] == ["dataset-1_walk_normal_001.bvh", "dataset-1_walk_old_001.bvh"]
    assert s["components"] == [1, 2, 3, 4, 5]      # auto: one content, so every component's difference is style
    for key in ("components", "style_scores", "base", "style", "neutral", "result", "moved_share",
                "foot_slide_before", "foot_slide_after", "foot_slide_base", "feet", "bone_length_error_after"):
        assert key in s, key
    assert s["feet"]["ok"] and s["bone_length_error_after"] < 1e-6
    assert load(old_style["direct"]).n_frames == 93


def test_a_saved_style_gives_the_same_output_as_learning_it(mocap, old_style, capsys):
    again = old_style["folder"] / "from_file.bvh"
    s = _run(["transfer", _bandai(mocap, "run_normal"), "--style-model", str(old_style["style"]), "--loop", "4",
              "-o", str(again), "--json"], capsys)
    a, b = load(old_style["direct"]), load(again)
    assert a.n_frames == b.n_frames
    assert np.abs(a.rotations - b.rotations).max() < 1e-9 and np.abs(a.translations - b.translations).max() < 1e-9
    assert s["components"] and "neutral" in s


def test_amount_scales_the_style_and_a_range_limits_it(mocap, old_style, capsys):
    base = _bandai(mocap, "run_normal")
    lean = {}
    for amount in ("0.5", "1"):
        out = old_style["folder"] / f"amount{amount}.bvh"
        lean[amount] = _run(["transfer", base, "--style-model", str(old_style["style"]), "--loop", "4",
                             "--amount", amount, "-o", str(out), "--json", "--force"], capsys)["result"]["trunk_lean"]
    s = _run(["transfer", base, "--style-model", str(old_style["style"]), "--loop", "4", "--range", "40:93",
              "-o", str(old_style["folder"] / "ranged.bvh"), "--json"], capsys)
    assert s["base"]["trunk_lean"] + 3 < lean["0.5"] < lean["1"] - 3
    ranged = load(old_style["folder"] / "ranged.bvh")
    from rtedit.motion.kinematics import positions, trunk_lean
    per_frame = trunk_lean(ranged.skeleton, positions(ranged))
    assert per_frame[:30].mean() < s["base"]["trunk_lean"] + 2 < per_frame[60:].mean() - 10


def test_a_style_learned_on_bandai_applied_to_a_cmu_walk(mocap, old_style, tmp_path, capsys):
    base = clip_path(mocap, "cmu/35_01.bvh")
    out = tmp_path / "cmu-old.bvh"
    s = _run(["transfer", str(base), "--style-model", str(old_style["style"]), "-o", str(out), "--json"], capsys)
    result, original = load(out), load(base)
    assert result.skeleton.names == original.skeleton.names and result.n_frames == original.n_frames
    assert np.isfinite(result.rotations).all() and np.isfinite(result.translations).all()
    assert s["result"]["trunk_lean"] > s["base"]["trunk_lean"] + 5       # measured 1.8 -> 23.1


def test_a_style_whose_neutral_is_the_style_leaves_the_base_as_an_identity_edit(mocap, tmp_path, capsys):
    """Known answer: neutral == style has no difference to give, so only post-processing acts."""
    base, walk = _bandai(mocap, "run_normal"), _bandai(mocap, "walk_normal")
    styled, identity = tmp_path / "xx.bvh", tmp_path / "identity.bvh"
    _run(["transfer", base, walk, "--style-neutral", walk, "--loop", "4", "-o", str(styled), "--json"], capsys)
    assert main(["edit", base, "--loop", "4", "--scale", "1:1", "-o", str(identity)]) == 0
    a, b = load(styled), load(identity)
    assert np.abs(a.rotations - b.rotations).max() < 1e-9 and np.abs(a.translations - b.translations).max() < 1e-9


def test_style_options_that_exclude_each_other_are_one_line(mocap, old_style, tmp_path, capsys):
    base, walk = _bandai(mocap, "run_normal"), _bandai(mocap, "walk_normal")
    out, style = str(tmp_path / "o.bvh"), str(old_style["style"])
    assert "exclude each other" in _error(["transfer", base, "--style-neutral", walk, "--style-model", style,
                                           "-o", out], capsys, 2)
    assert "give no STYLE file with --style-model" in _error(["transfer", base, walk, "--style-model", style,
                                                              "-o", out], capsys, 2)
    assert "STYLE.bvh is missing" in _error(["transfer", base, "-o", out], capsys, 2)
    assert "--save-style needs --style-neutral" in _error(["transfer", base, walk, "--save-style",
                                                           str(tmp_path / "s.npz"), "-o", out], capsys, 2)
    assert "--timing style cannot be used" in _error(["transfer", base, walk, "--style-neutral", walk,
                                                      "--timing", "style", "-o", out], capsys, 2)
    assert "--style-range cannot be used with --style-model" in _error(
        ["transfer", base, "--style-model", style, "--style-range", "0:10", "-o", out], capsys, 2)


def test_a_project_replays_a_learned_style(mocap, tmp_path, capsys):
    base, walk, old = (_bandai(mocap, n) for n in ("run_normal", "walk_normal", "walk_old"))
    out, project = tmp_path / "p.bvh", tmp_path / "p.json"
    _run(["transfer", base, old, "--style-neutral", walk, "--loop", "4", "--amount", "0.7", "-o", str(out),
          "--project", str(project), "--json"], capsys)
    assert main(["apply", str(project), "-o", str(tmp_path / "again.bvh")]) == 0
    a, b = load(out), load(tmp_path / "again.bvh")
    assert np.abs(a.rotations - b.rotations).max() < 1e-9


# ------------------------------------------------------------------------------------- settings

def test_settings_round_trip_a_learned_style_and_stay_strict():
    for spec in (TransferSpec(neutral=True, amount=0.5), TransferSpec(style_model="/styles/old.npz")):
        settings = Settings(transfer=spec)
        back = Settings.from_dict(json.loads(json.dumps(settings.to_dict())))
        assert back == settings and back.transfer.learned
    assert not Settings.from_dict({"transfer": {}}).transfer.learned    # projects saved before keep the joined way
    for transfer, key in (({"neutral": "yes"}, "neutral"), ({"style_model": 3}, "style_model"),
                          ({"neutral": True, "style_model": "a.npz"}, "style_model"),
                          ({"neutral": True, "timing": "style"}, "timing"), ({"style_model": ""}, "style_model")):
        with pytest.raises(SettingsError) as e:
            Settings.from_dict({"transfer": transfer})
        assert e.value.key == ("transfer", key), transfer
