"""One pipeline: every setting reaches the result, and every entry point gives the same array."""

from __future__ import annotations

from dataclasses import fields, replace

import numpy as np
import pytest

from rtedit import pipeline
from rtedit.cli import main
from rtedit.edit.postprocess import PostOptions
from rtedit.edit.project import Project, load_project, save_project
from rtedit.edit.settings import Decomposition, Playback, Preparation, Settings, SettingsError
from rtedit.edit.transfer import TransferSpec
from rtedit.io import load, save
from rtedit.motion import facing
from rtedit.motion.motion import Motion
from rtedit.motion.skeleton import Skeleton
from rtedit.synth import generate

BASE = Settings(transfer=TransferSpec())


@pytest.fixture(scope="module")
def clips(tmp_path_factory):
    """A walk with a leading reference pose, and a sneak turned 40 degrees on longer bones."""
    folder = tmp_path_factory.mktemp("clips")
    walk = generate("walk")
    rest = np.zeros_like(walk.rotations[:1])
    rest[..., 0] = 1.0
    walk = walk.replace(rotations=np.concatenate([rest, walk.rotations]),
                        translations=np.concatenate([walk.translations[:1], walk.translations]))
    sneak = facing.turn(generate("sneak", seed=3), np.radians(40.0))
    sk = sneak.skeleton
    longer = Skeleton(sk.names, sk.parents, sk.offsets * 1.15, sk.channels, sk.end_sites)
    sneak = Motion(longer, sneak.rotations, sneak.translations * 1.15, sneak.fps)
    paths = [str(folder / "walk.bvh"), str(folder / "sneak.bvh")]
    save(walk, paths[0])
    save(sneak, paths[1])
    return paths


@pytest.fixture(scope="module")
def base_result(clips):
    return pipeline.run(clips, BASE).result


def _spec(**changes):
    return replace(BASE, transfer=replace(BASE.transfer, **changes))


# One change from the defaults per entry; each decides the result.
CHANGES = {
    "prepare.facing": replace(BASE, prepare=Preparation(facing="none")),
    "prepare.drop_rest_pose": replace(BASE, prepare=Preparation(drop_rest_pose=False)),
    "prepare.retarget": replace(BASE, prepare=Preparation(retarget=False)),
    "prepare.frames": replace(BASE, prepare=Preparation(frames=(None, (0, 200)))),
    "decomposition.n_components": replace(BASE, decomposition=Decomposition(n_components=4)),
    "decomposition.variance": replace(BASE, decomposition=Decomposition(n_components=None, variance=0.9)),
    "decomposition.representation": replace(BASE, decomposition=Decomposition(representation="expmap")),
    "decomposition.seed": replace(BASE, decomposition=Decomposition(seed=7)),
    "transfer": replace(BASE, transfer=None),
    "transfer.components": _spec(components=(0,)),
    "transfer.align_dof": _spec(align_dof="RightUpLeg:Xrotation"),
    "transfer.timing": _spec(timing="style"),
    "transfer.frames": _spec(frames=(100, 250)),
    "transfer.amount": _spec(amount=0.5),
    "transfer.fade": _spec(frames=(100, 250), fade=0.6),
    "post.filter": replace(BASE, post=PostOptions(filter=False)),
    "post.cutoff": replace(BASE, post=PostOptions(cutoff=2.0)),
    "post.bone_lengths": replace(BASE, post=PostOptions(bone_lengths=False)),
    "post.foot_ik": replace(BASE, post=PostOptions(foot_ik=False)),
    "pure": replace(BASE, pure=True),
    # Left and right legs swapped: the time warp follows the other thigh.
    "joint_map": replace(BASE, joint_map=tuple(sorted(
        (f"{a}_{p}", f"{b}{n}") for a, b in (("left", "Right"), ("right", "Left"))
        for p, n in (("hip", "UpLeg"), ("knee", "Leg"), ("ankle", "Foot"), ("toe", "ToeBase"))))),
}
# Settings that decide how a result plays or is labelled, not its frames.
NOT_IN_THE_ARRAY = {"playback.speed", "playback.loop", "component_names"}


def _leaves(kind, prefix=""):
    for f in fields(kind):
        sub = {"prepare": Preparation, "decomposition": Decomposition, "post": PostOptions,
               "playback": Playback, "transfer": TransferSpec}.get(f.name)
        if sub is not None and not prefix:
            if f.name == "transfer":
                yield "transfer"
            yield from _leaves(sub, f"{f.name}.")
        else:
            yield prefix + f.name


def test_every_setting_is_listed():
    """A new setting must be added to CHANGES (or NOT_IN_THE_ARRAY) to be tested here."""
    # Tested elsewhere: a neutral clip or a style file takes other inputs (tests/test_style_model.py);
    # attributes are the particles' (tests/test_particle_method.py); stable markers are for marker takes
    # (tests/test_face_method.py).
    elsewhere = {"prepare.resample", "prepare.loops", "output_clip", "transfer.band", "transfer.neutral",
                 "transfer.style_model", "decomposition.attributes", "prepare.stable_markers"}
    listed = set(CHANGES) | NOT_IN_THE_ARRAY | elsewhere
    assert set(_leaves(Settings)) - listed == set()


@pytest.mark.parametrize("name", sorted(CHANGES))
def test_each_setting_changes_the_result(clips, base_result, name):
    result = pipeline.run(clips, CHANGES[name]).result
    assert result.n_frames != base_result.n_frames or not np.allclose(result.rotations, base_result.rotations,
                                                                       atol=1e-6), name


def test_band(clips):
    """The DTW band only matters where it is narrower than the warp needs: clips of one length."""
    same_length = replace(BASE, prepare=Preparation(frames=(None, (0, 391))))
    wide = pipeline.run(clips, same_length).result
    narrow = pipeline.run(clips, replace(same_length, transfer=replace(BASE.transfer, band=2))).result
    assert not np.allclose(wide.rotations, narrow.rotations, atol=1e-6)


def test_output_clip_and_resample(clips):
    from rtedit.edit import Scale
    edit = Settings()
    a = pipeline.run(clips, edit, [Scale(1, 0.0)]).result
    b = pipeline.run(clips, replace(edit, output_clip=1), [Scale(1, 0.0)]).result
    assert a.skeleton is not b.skeleton and a.n_frames != b.n_frames
    slow = load(clips[1]).resample(60.0)
    kept = pipeline.run([load(clips[0]), slow], BASE).result
    assert kept.n_frames == load(clips[0]).n_frames
    with pytest.raises(Exception, match="resample first"):
        pipeline.run([load(clips[0]), slow], replace(BASE, prepare=Preparation(resample=False)))


def test_settings_round_trip_and_refuse_bad_values():
    s = Settings(prepare=Preparation("frame", False, True, False, ((1, 90), None)),
                 decomposition=Decomposition(None, 0.9, "quaternions", 3),
                 transfer=TransferSpec(components=(1, 2), timing="style", frames=(5, 60), amount=-0.25, band=4),
                 post=PostOptions(False, 3.5, False, True), pure=True, output_clip=1,
                 playback=Playback(0.5, (10, 50)), component_names=((1, "posture"),),
                 joint_map=(("head", "Head"), ("left_hip", "LeftUpLeg")))
    import json
    assert Settings.from_dict(json.loads(json.dumps(s.to_dict()))) == s
    for bad, message in (({"post": {"cutoff": 0}}, "post.cutoff must be a positive"),
                         ({"decomposition": {"n_components": 0}}, "n_components must be a whole number"),
                         ({"playback": {"loop": [5, 2]}}, r"playback.loop must have 0 <= start < stop"),
                         ({"prepare": {"facing": "up"}}, "prepare.facing must be one of"),
                         ({"colour": 1}, "unknown setting 'colour'"),
                         ({"joint_map": {"left_thumb": "LThumb"}}, "unknown role 'left_thumb'"),
                         ({"joint_map": {"head": 3}}, "role 'head' must name a joint")):
        with pytest.raises(SettingsError, match=message):
            Settings.from_dict(bad)


def _session_result(project_path, monkeypatch, tmp_path):
    from rtedit.app.session import Session
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    session = Session(autosave=False)
    assert session.open([str(project_path)]), session.errors
    session.wait()
    session.export(str(tmp_path / "from-editor.bvh"))
    session.close()
    return load(tmp_path / "from-editor.bvh")


def test_cli_apply_and_editor_give_the_identical_array(clips, tmp_path, monkeypatch, capsys):
    out, project = tmp_path / "cli.bvh", tmp_path / "p.json"
    assert main(["transfer", *clips, "-o", str(out), "--project", str(project), "--facing", "frame",
                 "--amount", "0.6", "--cutoff", "4", "--foot-ik", "--style-range", "0:300", "--seed", "2"]) == 0
    settings = load_project(project).settings
    assert (settings.prepare.facing, settings.transfer.amount, settings.post.cutoff, settings.post.foot_ik,
            settings.prepare.frames, settings.decomposition.seed) == ("frame", 0.6, 4.0, True, (None, (0, 300)), 2)
    assert main(["apply", str(project), "-o", str(tmp_path / "apply.bvh")]) == 0
    cli, applied = load(out), load(tmp_path / "apply.bvh")
    editor = _session_result(project, monkeypatch, tmp_path)
    direct = pipeline.run(clips, settings).result
    for other in (applied, editor):
        np.testing.assert_array_equal(other.rotations, cli.rotations)
        np.testing.assert_array_equal(other.translations, cli.translations)
    np.testing.assert_allclose(direct.rotations, cli.rotations, atol=1e-6)  # the BVH text keeps 6 decimals


def test_the_recovery_file_keeps_every_setting(clips, tmp_path, monkeypatch):
    from rtedit.app.session import Session, recovery_path
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    session = Session(autosave=True)
    settings = replace(CHANGES["post.cutoff"], playback=Playback(0.5, (3, 40)), component_names=((1, "hunch"),),
                       transfer=TransferSpec(amount=0.4))
    assert session.open_files(clips, settings)
    session.wait()
    session.set_weight(0, 0.5)
    recovered = load_project(recovery_path())
    assert recovered.settings == settings
    assert [r.to_dict() for r in recovered.edits.records] == [{"op": "scale", "component": 0, "factor": 0.5,
                                                               "frames": None, "fade": 0.2}]
    session.close()


def test_save_keeps_the_frame_time_as_read(tmp_path):
    path = tmp_path / "in.bvh"
    save(generate("walk"), path)
    text = path.read_text().replace("Frame Time: 0.0083333", "Frame Time: .008333")
    path.write_text(text)
    motion = load(path)
    assert motion.frame_time == ".008333" and motion.fps == 120.0
    save(motion.frames(2, 50), tmp_path / "out.bvh")
    assert "Frame Time: .008333\n" in (tmp_path / "out.bvh").read_text()
    save(motion, tmp_path / "out.npz")
    back = load(tmp_path / "out.npz")
    assert back.frame_time == ".008333" and np.array_equal(back.rotations, motion.rotations)
    assert motion.resample(60.0).frame_time is None
    with pytest.raises(Exception, match=r"out.trc: a skeletal motion is written as .bvh or .npz"):
        save(motion, tmp_path / "out.trc")


def test_project_of_a_transfer_keeps_its_settings(clips, tmp_path):
    settings = CHANGES["transfer.amount"]
    save_project(Project(clips, settings), tmp_path / "p.json")
    assert load_project(tmp_path / "p.json").settings == settings


@pytest.mark.parametrize("transfer,message", [
    ({"amount": 11.0}, "transfer.amount must be a finite number from -10 to 10"),
    ({"fade": 4000.0}, "transfer.fade must be 0 to 3600 seconds"),
    ({"band": 10 ** 7}, "transfer.band must be a whole number of frames from 1 to 1000000"),
])
def test_a_project_holds_the_transfer_to_the_command_line_bounds(transfer, message):
    with pytest.raises(SettingsError, match=message):
        Settings.from_dict({"transfer": transfer})
