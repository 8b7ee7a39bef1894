"""Joint roles: found by name on every convention, by topology where names say nothing,
overridden by a joint map; and the commands on rigs that are not CMU's."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from conftest import MOCAP, clip_path, require
from rtedit.cli import main
from rtedit.errors import RteditError
from rtedit.io import load
from rtedit.motion.kinematics import positions
from rtedit.motion.roles import RoleError, bind, detect, name_key, roles_of
from rtedit.motion.skeleton import Skeleton
from rtedit.synth import generate

LEG = ("hip", "knee", "ankle", "toe")
ARM = ("clavicle", "shoulder", "elbow", "wrist")


def build(tree, rename=None) -> Skeleton:
    """A skeleton from (name, parent name, offset) rows, Y up, facing +Z (left is +X)."""
    names = [n for n, _, _ in tree]
    parents = [-1] + [names.index(p) for _, p, _ in tree[1:]]
    end = [n.endswith(("_End", "Nub", "_end")) for n in names]
    channels = [() if e else ("Zrotation", "Xrotation", "Yrotation") for e in end]
    channels[0] = ("Xposition", "Yposition", "Zposition") + channels[0]
    if rename:
        names = [rename(i, n) for i, n in enumerate(names)]
    return Skeleton(tuple(names), np.array(parents), np.array([o for _, _, o in tree], float), tuple(channels),
                    tuple(end))


def by_name(sk: Skeleton, roles) -> dict:
    return {r: sk.names[j] for r, j in roles.joints.items()}


def expect(found: dict, side_names: dict, centre: dict) -> None:
    """Each side role and centre role is the named joint (``{side}`` in names filled in)."""
    for side, short in (("left", "L"), ("right", "R")):
        for part, name in side_names.items():
            want = name.format(side=side, Side=side.capitalize(), s=short, sl=short.lower())
            assert found.get(f"{side}_{part}") == want, (part, side, found)
    for role, name in centre.items():
        assert found.get(role) == name, (role, found)


# --- skeletons of each convention, with their real hierarchies ---------------------------------------

def mixamo():
    p = "mixamorig:"
    t = [(p + "Hips", None, (0, 100, 0)), (p + "Spine", p + "Hips", (0, 10, 0)), (p + "Spine1", p + "Spine", (0, 12, 0)),
         (p + "Spine2", p + "Spine1", (0, 13, 0)), (p + "Neck", p + "Spine2", (0, 15, 0)),
         (p + "Head", p + "Neck", (0, 10, 2)), (p + "HeadTop_End", p + "Head", (0, 18, 0))]
    for side, s in (("Left", 1), ("Right", -1)):
        t += [(p + f"{side}Shoulder", p + "Spine2", (s * 6, 12, 0)), (p + f"{side}Arm", p + f"{side}Shoulder", (s * 12, 0, 0)),
              (p + f"{side}ForeArm", p + f"{side}Arm", (s * 27, 0, 0)), (p + f"{side}Hand", p + f"{side}ForeArm", (s * 26, 0, 0))]
        for finger, z in (("Thumb", 3), ("Index", 1.5), ("Middle", 0), ("Ring", -1.5), ("Pinky", -3)):
            parent = p + f"{side}Hand"
            for k in range(1, 5):
                name = p + f"{side}Hand{finger}{k}"
                t.append((name, parent, (s * (4 if k == 1 else 3), 0, z if k == 1 else 0)))
                parent = name
        t += [(p + f"{side}UpLeg", p + "Hips", (s * 9, -5, 0)), (p + f"{side}Leg", p + f"{side}UpLeg", (0, -42, 0)),
              (p + f"{side}Foot", p + f"{side}Leg", (0, -43, 0)), (p + f"{side}ToeBase", p + f"{side}Foot", (0, -8, 12)),
              (p + f"{side}Toe_End", p + f"{side}ToeBase", (0, 0, 8))]
    return t


def unreal():
    t = [("root", None, (0, 0, 0)), ("pelvis", "root", (0, 96, 0)), ("spine_01", "pelvis", (0, 10, 0)),
         ("spine_02", "spine_01", (0, 12, 0)), ("spine_03", "spine_02", (0, 14, 0)), ("neck_01", "spine_03", (0, 20, 0)),
         ("head", "neck_01", (0, 10, 0)), ("ik_foot_root", "root", (0, 0, 0)), ("ik_hand_root", "root", (0, 0, 0)),
         ("ik_hand_gun", "ik_hand_root", (-50, 120, 20))]
    for side, s in (("l", 1), ("r", -1)):
        t += [(f"clavicle_{side}", "spine_03", (s * 4, 16, 0)), (f"upperarm_{side}", f"clavicle_{side}", (s * 15, 0, 0)),
              (f"lowerarm_{side}", f"upperarm_{side}", (s * 28, 0, 0)), (f"hand_{side}", f"lowerarm_{side}", (s * 26, 0, 0)),
              (f"upperarm_twist_01_{side}", f"upperarm_{side}", (s * 10, 0, 0)),
              (f"lowerarm_twist_01_{side}", f"lowerarm_{side}", (s * 14, 0, 0)),
              (f"index_01_{side}", f"hand_{side}", (s * 9, 0, 2)), (f"index_02_{side}", f"index_01_{side}", (s * 4, 0, 0)),
              (f"thumb_01_{side}", f"hand_{side}", (s * 3, 0, 3)),
              (f"thigh_{side}", "pelvis", (s * 9, -3, 0)), (f"calf_{side}", f"thigh_{side}", (0, -44, 0)),
              (f"foot_{side}", f"calf_{side}", (0, -42, 0)), (f"ball_{side}", f"foot_{side}", (0, -5, 13)),
              (f"thigh_twist_01_{side}", f"thigh_{side}", (0, -22, 0)), (f"calf_twist_01_{side}", f"calf_{side}", (0, -21, 0)),
              (f"ik_foot_{side}", "ik_foot_root", (s * 9, 7, 0)), (f"ik_hand_{side}", "ik_hand_gun", (s * 5, 0, 0))]
    return t


def biped():
    t = [("Bip01", None, (0, 95, 0)), ("Bip01 Footsteps", "Bip01", (0, -95, 0)), ("Bip01 Pelvis", "Bip01", (0, 0, 0)),
         ("Bip01 Spine", "Bip01 Pelvis", (0, 8, 0)), ("Bip01 Spine1", "Bip01 Spine", (0, 14, 0)),
         ("Bip01 Spine2", "Bip01 Spine1", (0, 14, 0)), ("Bip01 Neck", "Bip01 Spine2", (0, 16, 0)),
         ("Bip01 Head", "Bip01 Neck", (0, 8, 0)), ("Bip01 HeadNub", "Bip01 Head", (0, 20, 0))]
    for side, s in (("L", 1), ("R", -1)):
        b = f"Bip01 {side} "
        t += [(b + "Thigh", "Bip01 Spine", (s * 9, -8, 0)), (b + "Calf", b + "Thigh", (0, -42, 0)),
              (b + "Foot", b + "Calf", (0, -40, 0)), (b + "Toe0", b + "Foot", (0, -5, 12)), (b + "Toe0Nub", b + "Toe0", (0, 0, 5)),
              (b + "Clavicle", "Bip01 Neck", (s * 3, 0, 0)), (b + "UpperArm", b + "Clavicle", (s * 15, 0, 0)),
              (b + "Forearm", b + "UpperArm", (s * 27, 0, 0)), (b + "Hand", b + "Forearm", (s * 25, 0, 0)),
              (b + "Finger0", b + "Hand", (s * 3, 0, 3)), (b + "Finger0Nub", b + "Finger0", (s * 3, 0, 0))]
    return t


def smpl(lower=False):
    def n(name):
        if not lower:
            return name
        return re.sub(r"^L_", "left_", re.sub(r"^R_", "right_", name)).lower()
    t = [(n("Pelvis"), None, (0, 90, 0)), (n("Spine1"), n("Pelvis"), (0, 10, 0)), (n("Spine2"), n("Spine1"), (0, 13, 0)),
         (n("Spine3"), n("Spine2"), (0, 5, 0)), (n("Neck"), n("Spine3"), (0, 22, 0)), (n("Head"), n("Neck"), (0, 9, 0))]
    for side, s in (("L", 1), ("R", -1)):
        t += [(n(f"{side}_Hip"), n("Pelvis"), (s * 6, -8, 0)), (n(f"{side}_Knee"), n(f"{side}_Hip"), (0, -38, 0)),
              (n(f"{side}_Ankle"), n(f"{side}_Knee"), (0, -40, 0)), (n(f"{side}_Foot"), n(f"{side}_Ankle"), (0, -5, 12)),
              (n(f"{side}_Collar"), n("Spine3"), (s * 7, 12, 0)), (n(f"{side}_Shoulder"), n(f"{side}_Collar"), (s * 10, 2, 0)),
              (n(f"{side}_Elbow"), n(f"{side}_Shoulder"), (s * 26, 0, 0)), (n(f"{side}_Wrist"), n(f"{side}_Elbow"), (s * 25, 0, 0)),
              (n(f"{side}_Hand"), n(f"{side}_Wrist"), (s * 8, 0, 0))]
    return t


CONVENTIONS = {
    "mixamo": (mixamo, {**{p: "mixamorig:{Side}" + n for p, n in zip(LEG + ARM, (
        "UpLeg", "Leg", "Foot", "ToeBase", "Shoulder", "Arm", "ForeArm", "Hand"))}},
        {"pelvis": "mixamorig:Hips", "spine_1": "mixamorig:Spine", "spine_3": "mixamorig:Spine2",
         "neck": "mixamorig:Neck", "head": "mixamorig:Head"}),
    "unreal": (unreal, {p: n + "_{sl}" for p, n in zip(LEG + ARM, (
        "thigh", "calf", "foot", "ball", "clavicle", "upperarm", "lowerarm", "hand"))},
        {"pelvis": "pelvis", "spine_1": "spine_01", "spine_3": "spine_03", "neck": "neck_01", "head": "head"}),
    "biped": (biped, {p: "Bip01 {s} " + n for p, n in zip(LEG + ARM, (
        "Thigh", "Calf", "Foot", "Toe0", "Clavicle", "UpperArm", "Forearm", "Hand"))},
        {"pelvis": "Bip01 Pelvis", "neck": "Bip01 Neck", "head": "Bip01 Head"}),
    "smpl": (smpl, {p: "{s}_" + n for p, n in zip(LEG + ARM, (
        "Hip", "Knee", "Ankle", "Foot", "Collar", "Shoulder", "Elbow", "Wrist"))},
        {"pelvis": "Pelvis", "spine_1": "Spine1", "spine_3": "Spine3", "neck": "Neck", "head": "Head"}),
    "smpl lower case": (lambda: smpl(lower=True), {p: "{side}_" + n for p, n in zip(LEG + ARM, (
        "hip", "knee", "ankle", "foot", "collar", "shoulder", "elbow", "wrist"))},
        {"pelvis": "pelvis", "neck": "neck", "head": "head"}),
}


@pytest.mark.parametrize("convention", sorted(CONVENTIONS))
def test_names_of_each_convention(convention):
    tree, sides, centre = CONVENTIONS[convention]
    sk = build(tree())
    roles = detect(sk)
    expect(by_name(sk, roles), sides, centre)
    assert roles.guessed == frozenset(), by_name(sk, roles)


@pytest.mark.parametrize("convention", sorted(CONVENTIONS))
def test_topology_finds_legs_and_arms_of_each_convention_without_names(convention):
    """Scrambled names: twist joints, ik_foot bones, a Footsteps bone and fingers must not become limbs."""
    tree, _, _ = CONVENTIONS[convention]
    named = build(tree())
    sk = build(tree(), rename=lambda i, n: f"bone{i:03d}")
    want = {r: named.names[j] for r, j in detect(named).joints.items()}
    got = {r: named.names[j] for r, j in detect(sk).joints.items()}
    for side in ("left", "right"):
        for part in ("hip", "knee", "ankle", "toe", "shoulder", "elbow", "wrist"):
            assert got.get(f"{side}_{part}") == want[f"{side}_{part}"], (side, part, got)
    assert got["head"] == want["head"]


def test_name_keys():
    assert name_key("mixamorig:LeftUpLeg") == ("left", "upleg")
    assert name_key("Bip01 L Thigh") == ("left", "thigh")
    assert name_key("UpperLeg_R") == ("right", "upperleg")
    assert name_key("thigh_twist_01_l") == ("left", "thightwist01")
    assert name_key("LHipJoint") == ("left", "hipjoint")
    assert name_key("joint_Root") == (None, "root")
    assert name_key("RightShin") == ("right", "shin")


def test_cmu_3ds_max_names_put_shoulder_on_the_upper_arm():
    sk = generate("walk").skeleton
    cmu = {r: sk.names[j] for r, j in detect(sk).joints.items()}
    renamed = Skeleton(tuple(MAX.get(n, n) for n in sk.names), sk.parents, sk.offsets, sk.channels, sk.end_sites)
    got = {r: renamed.names[j] for r, j in detect(renamed).joints.items()}
    assert got == {r: MAX.get(n, n) for r, n in cmu.items()}
    assert got["left_shoulder"] == "LeftShoulder" and got["left_clavicle"] == "LeftCollar"


def test_built_in_skeleton():
    motion = generate("walk")
    roles = roles_of(motion.skeleton)
    expect(by_name(motion.skeleton, roles), {"hip": "{Side}UpLeg", "knee": "{Side}Leg", "ankle": "{Side}Foot",
                                            "toe": "{Side}ToeBase", "clavicle": "{Side}Shoulder",
                                            "shoulder": "{Side}Arm", "elbow": "{Side}ForeArm", "wrist": "{Side}Hand"},
           {"pelvis": "Hips", "spine_1": "LowerBack", "neck": "Neck", "head": "Head"})


def _mocap_clips():
    return sorted(str(p.relative_to(MOCAP)) for p in MOCAP.glob("*/*.bvh")) if MOCAP.is_dir() else []


NAMED = {"cmu": "{Side}UpLeg", "xia": "{Side}UpLeg", "bandai": "UpperLeg_{s}"}


@pytest.mark.parametrize("name", _mocap_clips() or ["cmu/35_01.bvh"])
def test_every_real_clip_by_name_and_by_topology(mocap, name):
    motion = load(clip_path(mocap, name))
    sk = motion.skeleton
    pose = positions(motion.frames(1, 2))[0]
    roles = detect(sk, pose)
    expect(by_name(sk, roles), {"hip": NAMED[name.split("/")[0]]}, {"head": "Head"})
    assert roles.guessed == frozenset() and len(roles.joints) >= 20
    scrambled = Skeleton(tuple(f"j{i}" for i in range(sk.n_joints)), sk.parents, sk.offsets, sk.channels,
                         sk.end_sites)
    topo = detect(scrambled, pose)
    for role in ("pelvis", "head", "left_hip", "left_knee", "left_ankle", "left_toe", "right_hip", "right_knee",
                 "right_ankle", "right_toe", "left_shoulder", "left_elbow", "left_wrist", "right_shoulder",
                 "right_elbow", "right_wrist"):
        assert topo.joints.get(role) == roles.joints[role], (role, by_name(sk, topo))
    assert "left_hip" in topo.guessed


def test_every_real_folder_is_there(mocap):
    for folder in NAMED:
        require((mocap / folder).is_dir(), f"{folder} clips not found in {mocap}")


def test_joint_map_overrides_a_wrong_guess():
    """A rig facing -Z in its rest pose, with straight legs and no toes: topology takes its left for its right."""
    tree = [(n, p, (-o[0], o[1], -o[2])) for n, p, o in smpl() if not n.endswith("_Foot")]
    truth = build(tree)
    sk = build(tree, rename=lambda i, n: f"bone{i:03d}")
    wrong = detect(sk)
    assert wrong.joints["left_hip"] == truth.names.index("R_Hip") and "left_hip" in wrong.guessed
    legs = {f"{s}_{p}": sk.names[truth.names.index(f"{s[0].upper()}_{n}")]
            for s in ("left", "right") for p, n in (("hip", "Hip"), ("knee", "Knee"), ("ankle", "Ankle"))}
    bind(sk, legs, source="mirrored.bvh")
    fixed = roles_of(sk)
    for role, joint in legs.items():
        assert sk.names[fixed.joints[role]] == joint
    assert fixed.mapped == frozenset(legs) and not fixed.guessed & fixed.mapped
    with pytest.raises(RoleError, match="mirrored.bvh: the joint map gives 'left_hip' as 'nope'"):
        bind(sk, {**legs, "left_hip": "nope"}, source="mirrored.bvh")  # a misspelt name among real ones
    assert not bind(sk, {"left_hip": "nope"}, source="mirrored.bvh")  # a map for another rig: not applied


def test_a_joint_map_that_makes_no_body_is_refused(mocap, tmp_path):
    """One joint in two roles, a knee not below its hip, a ground root as the pelvis, a role given twice."""
    path = clip_path(mocap, BANDAI_WALK)
    maps = {
        "knees.json": ('{"left_knee": "LowerLeg_R", "right_knee": "LowerLeg_L"}',
                       "left_knee ('LowerLeg_R') does not hang below its left_hip ('UpperLeg_L')"),
        "twice.json": ('{"left_knee": "Foot_L"}', "makes 'Foot_L' both left_knee and left_ankle"),
        "root.json": ('{"pelvis": "joint_Root"}', "pelvis 'joint_Root' is above 'Hips'"),
        "dup.json": ('{"left_knee": "LowerLeg_L",\n "left_knee": "Foot_L"}', "dup.json:2:2: role 'left_knee' is given twice"),
        "typo.json": ('{"left_kneee": "LowerLeg_L"}', "typo.json:1:2: unknown role 'left_kneee'"),
        "other.json": ('{"left_knee": "LeftLeg"}', "names no joint of"),
    }
    for name, (text, message) in maps.items():
        (tmp_path / name).write_text(text)
        with pytest.raises(RoleError, match=re.escape(message)):
            from rtedit.pipeline import load_inputs
            from rtedit.motion.roles import read_joint_map
            motion = load_inputs([str(path)], read_joint_map(tmp_path / name))[0]
            roles_of(motion.skeleton)


# --- the commands ---------------------------------------------------------------------------------

MAX = {"LeftUpLeg": "LeftHip", "LeftLeg": "LeftKnee", "LeftFoot": "LeftAnkle", "LeftToeBase": "LeftToe",
       "RightUpLeg": "RightHip", "RightLeg": "RightKnee", "RightFoot": "RightAnkle", "RightToeBase": "RightToe",
       "LeftShoulder": "LeftCollar", "LeftArm": "LeftShoulder", "LeftForeArm": "LeftElbow", "LeftHand": "LeftWrist",
       "RightShoulder": "RightCollar", "RightArm": "RightShoulder", "RightForeArm": "RightElbow",
       "RightHand": "RightWrist", "Spine": "Chest", "Spine1": "Chest2"}


def max_names(src, dst):
    """A CMU clip as CMU's 3ds Max conversion names its joints (the BVH text rewritten)."""
    text = src.read_bytes().decode("ascii")
    text = re.sub(r"\b(ROOT|JOINT) (\w+)", lambda m: f"{m.group(1)} {MAX.get(m.group(2), m.group(2))}", text)
    dst.write_bytes(text.encode("ascii"))
    return str(dst)


def finite(path) -> None:
    m = load(path)
    assert np.isfinite(m.rotations).all() and np.isfinite(m.translations).all()


def test_transfer_and_edit_on_3ds_max_names(mocap, tmp_path, capsys):
    base = max_names(clip_path(mocap, "cmu/35_01.bvh"), tmp_path / "walk.bvh")
    style = max_names(clip_path(mocap, "cmu/35_17.bvh"), tmp_path / "run.bvh")
    assert main(["transfer", base, style, "-o", str(tmp_path / "t.bvh"), "--foot-ik", "--json"]) == 0
    renamed = json.loads(capsys.readouterr().out)
    finite(tmp_path / "t.bvh")
    assert main(["transfer", str(clip_path(mocap, "cmu/35_01.bvh")), str(clip_path(mocap, "cmu/35_17.bvh")),
                 "-o", str(tmp_path / "cmu.bvh"), "--foot-ik", "--json"]) == 0
    original = json.loads(capsys.readouterr().out)
    assert renamed["result"] == pytest.approx(original["result"])
    assert np.allclose(load(tmp_path / "t.bvh").rotations, load(tmp_path / "cmu.bvh").rotations)
    assert main(["edit", base, "--scale", "1:2", "--foot-ik", "-o", str(tmp_path / "e.bvh")]) == 0
    finite(tmp_path / "e.bvh")


BANDAI_WALK = "bandai/dataset-1_walk_normal_001.bvh"


def test_transfer_and_edit_on_bandai_walks(mocap, tmp_path, capsys):
    base = str(clip_path(mocap, BANDAI_WALK))
    style = str(clip_path(mocap, "bandai/dataset-1_walk_old_001.bvh"))
    assert main(["transfer", base, style, "-o", str(tmp_path / "t.bvh"), "--foot-ik", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    finite(tmp_path / "t.bvh")
    # The dataset's own figures: walk normal 2.7 / 31.0 deg, walk old 17.5 / 38.6.
    assert s["base"]["trunk_lean"] == pytest.approx(2.7, abs=0.3)
    assert s["base"]["knee_flexion"] == pytest.approx(31.0, abs=0.5)
    assert s["style"]["trunk_lean"] == pytest.approx(17.5, abs=0.3)
    assert s["style"]["knee_flexion"] == pytest.approx(38.6, abs=0.5)
    assert s["moved_share"]["trunk_lean"] > 0.5
    assert main(["edit", base, "--scale", "1:2", "--foot-ik", "-o", str(tmp_path / "e.bvh")]) == 0
    finite(tmp_path / "e.bvh")


def test_info_prints_roles_and_a_joint_map_overrides_them(mocap, tmp_path, capsys):
    path = str(clip_path(mocap, BANDAI_WALK))
    assert main(["info", "--json", path]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["roles"]["left_hip"] == "UpperLeg_L" and info["roles"]["pelvis"] == "Hips"
    assert info["roles"]["right_wrist"] == "Hand_R" and info["roles_guessed"] == []
    legs = [f"{s}_{p}" for s in ("left", "right") for p in ("hip", "knee", "ankle", "toe")]
    swapped = {**info["roles"], **{r: info["roles"][r.replace("left", "x").replace("right", "left").replace("x", "right")]
                                   for r in legs}}  # the whole legs swapped: a map the chains accept
    (tmp_path / "map.json").write_text(json.dumps(swapped))
    assert main(["info", "--joint-map", str(tmp_path / "map.json"), path]) == 0
    out = capsys.readouterr().out
    assert "hip=UpperLeg_R*" in out and "from the joint map" in out
    scrambled = tmp_path / "scrambled.bvh"
    text = clip_path(mocap, BANDAI_WALK).read_text()
    names = re.findall(r"(?:ROOT|JOINT) (\w+)", text)
    for i, n in enumerate(names):
        text = re.sub(rf"\b(ROOT|JOINT) {n}\b", rf"\g<1> bone{i}", text)
    scrambled.write_text(text)
    assert main(["info", str(scrambled)]) == 0
    assert "guessed from the skeleton's shape" in capsys.readouterr().out


SNAKE = """HIERARCHY
ROOT a
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT b
  {
    OFFSET 0 0 10
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT c
    {
      OFFSET 0 0 10
      CHANNELS 3 Zrotation Xrotation Yrotation
      End Site
      {
        OFFSET 0 0 10
      }
    }
  }
}
MOTION
Frames: 40
Frame Time: 0.0333333
"""


def test_a_clip_without_legs_gets_one_clear_error(tmp_path, capsys):
    rows = [" ".join(f"{v:.3f}" for v in (i, 0, 0, 10 * np.sin(i / 3), 0, 0, 5 * np.cos(i / 4), 0, 0, 0, 3, 0))
            for i in range(40)]
    path = tmp_path / "snake.bvh"
    path.write_text(SNAKE + "\n".join(rows) + "\n")
    assert main(["transfer", str(path), str(path), "-o", str(tmp_path / "o.bvh")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "snake.bvh" in err and "'left_hip'" in err and "--joint-map" in err, err
    with pytest.raises(RteditError, match="role 'left_hip'.*knee flexion"):
        from rtedit.motion.kinematics import knee_flexion
        m = load(path)
        knee_flexion(m.skeleton, positions(m))


def test_the_editor_opens_a_scrambled_rig_with_a_joint_map(mocap, tmp_path, monkeypatch):
    """rtedit view --joint-map: the editor's session decomposes a rig whose names say nothing, and the
    map is in what it saves (a project replays with it)."""
    from rtedit.app.session import Session
    from rtedit.cli import main as cli_main
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    text = clip_path(mocap, BANDAI_WALK).read_text()
    names = re.findall(r"(?:ROOT|JOINT) (\w+)", text)
    for i, n in enumerate(names):
        text = re.sub(rf"\b(ROOT|JOINT) {n}\b", rf"\g<1> bone{i}", text)
    path = tmp_path / "scrambled.bvh"
    path.write_text(text)
    truth = {role: f"bone{names.index(joint)}" for role, joint in
             roles_of(load(clip_path(mocap, BANDAI_WALK)).skeleton).by_name().items()}
    flip = {f"{a}_{p}": f"{b}_{p}" for a, b in (("left", "right"), ("right", "left")) for p in ("hip", "knee", "ankle", "toe")}
    wrong = {**truth, **{r: truth[o] for r, o in flip.items()}}  # the legs swapped, chains intact
    s = Session(autosave=False)
    assert s.open([str(path)], wrong)
    s.wait()
    assert s.results.model is not None and not s.errors
    assert dict(s.settings.joint_map) == wrong
    assert roles_of(s.state.inputs[0].data.skeleton).by_name()["left_hip"] == truth["right_hip"]
    project = tmp_path / "p.json"
    s.save_project(str(project))
    s.close()
    assert cli_main(["apply", str(project), "-o", str(tmp_path / "out.bvh")]) == 0  # replayed with the map
    assert np.isfinite(load(tmp_path / "out.bvh").rotations).all()
