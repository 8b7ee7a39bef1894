"""What each joint is for: the one place that finds the pelvis, the spine, the
head and each side's leg and arm joints of a skeleton.

Every feature that needs a particular joint (facing, trunk lean, knee
flexion, foot contacts, foot IK, the time-warp signal, the analysis regions)
asks :func:`roles_of` for a role instead of a joint name. Roles are found

1. from a user's joint map (``--joint-map map.json``), which overrides both
   of the following;
2. by name: a table of the naming conventions of CMU and Xia
   (``LeftUpLeg``), CMU's 3ds Max conversion (``LeftHip``), Mixamo
   (``mixamorig:LeftUpLeg``), 3ds Max Biped (``Bip01 L Thigh``),
   Bandai-Namco (``UpperLeg_L``), SMPL (``L_Hip``, ``left_hip``), Unreal
   (``thigh_l``, ``calf_l``, ``ball_l``), Rokoko (``LeftThigh``,
   ``LeftShin``), compared case-insensitively with separators, namespaces and
   rig prefixes ignored;
3. by topology where names say nothing: the legs are the lowest leaf's chain
   and its mirror chain (same joints and length below their fork); hip, knee and ankle are the ends of their two
   longest bones; left and right come from the side of the body relative to
   its facing (where the toes point and the knees bend; +Z when neither
   shows it). The head is the highest leaf without a mirror leaf.

Role names: ``pelvis``, ``spine_1`` ... ``spine_n`` (bottom up), ``neck``,
``head`` and, for each side, ``left_hip`` (the upper leg), ``left_knee``,
``left_ankle``, ``left_toe``, ``left_clavicle``, ``left_shoulder`` (the upper
arm), ``left_elbow``, ``left_wrist``. Roles are cached per skeleton object.
"""

from __future__ import annotations

import json
import re
import weakref
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rtedit.errors import MotionError
from rtedit.motion.skeleton import Skeleton

SIDES = ("left", "right")
LIMB_PARTS = ("hip", "knee", "ankle", "toe", "clavicle", "shoulder", "elbow", "wrist")
CENTRE_ROLES = ("pelvis", "neck", "head")
SIDE_ROLES = tuple(f"{s}_{p}" for s in SIDES for p in LIMB_PARTS)
UP = np.array([0.0, 1.0, 0.0])

# Name keys (tokens joined, lower case, side and rig prefix removed) of each
# part, best first. "shoulder" is the clavicle in CMU / Mixamo / Rokoko and
# the upper arm in SMPL and CMU's 3ds Max names: it goes to the upper arm
# only when the side has no better upper-arm name. SMPL's "L_Foot" is the toe
# (its ankle is "L_Ankle") and its "L_Hand" lies beyond "L_Wrist".
PART_KEYS = {
    "hip": ("upleg", "upperleg", "thigh", "femur", "uleg", "legupper", "hip"),
    "knee": ("leg", "lowerleg", "calf", "knee", "shin", "shank", "lowleg", "loleg", "leglower", "tibia"),
    "ankle": ("ankle", "foot"),
    "toe": ("toebase", "toe", "toes", "ball", "foot"),
    "shoulder": ("upperarm", "uparm", "arm", "humerus", "armupper", "shoulder"),
    "clavicle": ("clavicle", "collar", "collarbone", "shoulder"),
    "elbow": ("forearm", "lowerarm", "elbow", "loarm", "lowarm", "armlower"),
    "wrist": ("wrist", "hand"),
}
CENTRE_KEYS = {"pelvis": ("pelvis", "hips", "hip"), "neck": ("neck",), "head": ("head",)}
LEFT_TOKENS = {"l", "left", "lft"}
RIGHT_TOKENS = {"r", "right", "rt", "rgt"}
PREFIX_TOKENS = {"bip", "biped", "mixamorig", "joint", "jnt", "bn", "def", "cc", "base", "rig", "b"}
_TOKEN = re.compile(r"[A-Z]+(?![a-z])|[A-Z]?[a-z]+|\d+")


class RoleError(MotionError):
    """A role a feature needs could not be found in a skeleton (or a joint map is wrong)."""


@dataclass(frozen=True, eq=False)
class Roles:
    """The joint of each role found in one skeleton.

    Attributes
    ----------
    joints : dict of str to int
        Role name to joint index, in a fixed order (centre, spine, sides).
    guessed : frozenset of str
        Roles found from the skeleton's shape, not from names.
    mapped : frozenset of str
        Roles given by the user's joint map.
    names : tuple of str
        The skeleton's joint names.
    source : str or None
        The file the skeleton was read from, when known (for messages).
    """

    joints: dict
    guessed: frozenset = frozenset()
    mapped: frozenset = frozenset()
    names: tuple = ()
    source: str | None = None

    def get(self, role: str) -> int | None:
        return self.joints.get(role)

    def __getitem__(self, role: str) -> int:
        return self.require(role)[0]

    def require(self, *roles: str, purpose: str = "") -> list[int]:
        """The joints of ``roles``; a :class:`RoleError` naming the first missing one."""
        missing = [r for r in roles if r not in self.joints]
        if missing:
            where = f"{self.source}: " if self.source else ""
            why = f" (needed {purpose})" if purpose else ""
            raise RoleError(
                f"{where}cannot find the joint for role {missing[0]!r}{why}: neither the joint names nor the "
                f"skeleton's shape show it; name it in a joint map, --joint-map map.json with "
                f'{{"{missing[0]}": "<joint name>"}} (rtedit info --json lists the roles found)')
        return [self.joints[r] for r in roles]

    @property
    def spine(self) -> list[int]:
        """The spine chain between pelvis and neck, bottom first."""
        out, i = [], 1
        while f"spine_{i}" in self.joints:
            out.append(self.joints[f"spine_{i}"])
            i += 1
        return out

    def leg(self, side: str) -> list[int]:
        """Hip, knee and ankle of ``side`` ("left" / "right"), or an error naming the missing role."""
        return self.require(*(f"{side}_{p}" for p in ("hip", "knee", "ankle")), purpose=f"for the {side} leg")

    def by_name(self) -> dict:
        """Role name to joint name (JSON-ready; a valid joint map)."""
        return {r: self.names[j] for r, j in self.joints.items()}


# ---------------------------------------------------------------------------
# Names

def tokens(name: str) -> list[str]:
    """Lower-case words of a joint name: namespace dropped, split at separators and case changes."""
    name = re.split(r"[:|]", name)[-1]
    return [t.lower() for part in re.split(r"[\s_\-.]+", name) for t in _TOKEN.findall(part)]


def name_key(name: str) -> tuple[str | None, str]:
    """``(side, key)`` of a joint name: ``"Bip01 L Thigh"`` -> ``("left", "thigh")``."""
    words = tokens(name)
    while words and (words[0] in PREFIX_TOKENS or words[0].isdigit()) and len(words) > 1:
        words = words[1:]
    left = any(w in LEFT_TOKENS for w in words)
    right = any(w in RIGHT_TOKENS for w in words)
    side = None if left == right else ("left" if left else "right")
    key = "".join(w for w in words if w not in LEFT_TOKENS | RIGHT_TOKENS)
    return side, key


def _ancestors(skeleton: Skeleton, j: int) -> list[int]:
    out = []
    while j >= 0:
        out.append(j)
        j = int(skeleton.parents[j])
    return out


def _is_below(skeleton: Skeleton, j: int, top: int) -> bool:
    return j != top and top in _ancestors(skeleton, j)


def _pick(skeleton: Skeleton, candidates: dict, keys, used: set, below: int | None) -> int | None:
    """The best-keyed candidate not yet used (below ``below`` when given), the one nearest the root."""
    for key in keys:
        found = [j for j in candidates.get(key, ()) if j not in used
                 and (below is None or _is_below(skeleton, j, below))]
        if found:
            return min(found, key=lambda j: len(_ancestors(skeleton, j)))
    return None


def _from_names(skeleton: Skeleton) -> dict:
    body = [j for j in range(skeleton.n_joints) if not skeleton.end_sites[j]]
    side_keys: dict = {s: {} for s in SIDES}
    centre: dict = {}
    for j in body:
        side, key = name_key(skeleton.names[j])
        for k in {key, key.rstrip("0123456789")}:
            if side:
                side_keys[side].setdefault(k, []).append(j)
            else:
                centre.setdefault(k, []).append(j)
    found: dict = {}
    used: set = set()
    for role, keys in CENTRE_KEYS.items():
        j = _pick(skeleton, centre, keys, used, None)
        if j is not None:
            found[role] = j
            used.add(j)
    for side in SIDES:
        c = side_keys[side]
        chain = {}
        prev = None
        for part in ("hip", "knee", "ankle", "toe"):
            j = _pick(skeleton, c, PART_KEYS[part], used, prev)
            if j is None:
                break
            chain[part] = prev = j
            used.add(j)
        shoulder = _pick(skeleton, c, PART_KEYS["shoulder"], used, None)
        if shoulder is not None:
            used.add(shoulder)
            clav = _pick(skeleton, c, PART_KEYS["clavicle"], used, None)
            if clav is not None and _is_below(skeleton, shoulder, clav):
                chain["clavicle"] = clav
                used.add(clav)
            chain["shoulder"] = prev = shoulder
            for part in ("elbow", "wrist"):
                j = _pick(skeleton, c, PART_KEYS[part], used, prev)
                if j is None:
                    break
                chain[part] = prev = j
                used.add(j)
        for part, j in chain.items():
            found[f"{side}_{part}"] = j
    return found


# ---------------------------------------------------------------------------
# Topology

def rest_points(skeleton: Skeleton) -> np.ndarray:
    """Joint positions with every rotation the identity: offsets summed down the tree."""
    p = np.array(skeleton.offsets, dtype=np.float64)
    for j in range(1, skeleton.n_joints):
        p[j] += p[skeleton.parents[j]]
    return p


def _leaves(skeleton: Skeleton) -> list[int]:
    has_child = np.zeros(skeleton.n_joints, dtype=bool)
    has_child[skeleton.parents[1:]] = True
    return [j for j in range(skeleton.n_joints) if not has_child[j]]


def _chain(skeleton: Skeleton, top: int, leaf: int) -> list[int]:
    """Joints from below ``top`` down to ``leaf``."""
    out = []
    for j in _ancestors(skeleton, leaf):
        if j == top:
            return out[::-1]
        out.append(j)
    return []


def _limb(skeleton: Skeleton, pose: np.ndarray, top: int, leaf: int, arm: bool = False) -> tuple | None:
    """(upper joint, middle joint, end joint, next joint or None) of a chain below ``top``.

    A leg's thigh and shin are the two adjacent bones of the largest summed
    length; an arm's upper arm is its longest bone (a clavicle can be longer
    than the forearm) and the forearm the bone after it.
    """
    chain = [j for j in _chain(skeleton, top, leaf) if not skeleton.end_sites[j]]
    if len(chain) < 3:
        return None
    length = {j: float(np.linalg.norm(pose[j] - pose[skeleton.parents[j]])) for j in chain}
    if arm:
        i = max(range(1, len(chain) - 1), key=lambda i: length[chain[i]])
    else:
        i = max(range(1, len(chain) - 1), key=lambda i: length[chain[i]] + length[chain[i + 1]])
    a, b = chain[i], chain[i + 1]
    if length[a] <= 0 or length[b] <= 0:
        return None
    upper = int(skeleton.parents[a])
    after = chain[chain.index(b) + 1] if chain.index(b) + 1 < len(chain) else None
    return upper, a, b, after


def _side_of(left_dir: np.ndarray, points: list[np.ndarray], centre: np.ndarray) -> list[str]:
    """"left" / "right" of each of two points about ``centre``."""
    d = [float(np.dot(p - centre, left_dir)) for p in points]
    return ["left", "right"] if d[0] >= d[1] else ["right", "left"]


def _from_topology(skeleton: Skeleton, pose: np.ndarray, known: dict) -> dict:
    """Roles from the shape of the skeleton in ``pose`` (global positions, Y up)."""
    found: dict = {}
    leaves = [j for j in _leaves(skeleton) if j > 0]
    if len(leaves) < 2:
        return found
    rest_len = np.linalg.norm(skeleton.offsets, axis=-1)
    size = max(float(np.ptp(pose, axis=0).max()), 1e-9)

    def reach(top: int, leaf: int) -> tuple[int, float]:
        chain = _chain(skeleton, top, leaf)
        return len(chain), float(sum(rest_len[j] for j in chain))

    # The legs: the lowest leaf and the lowest other leaf whose chain below their fork has the same
    # joints and length (the other foot may be lifted higher than the hands hang), each >= 3 joints.
    by_height = sorted(leaves, key=lambda j: pose[j, 1])
    legs = None
    for a in by_height[:4]:
        for b in by_height:
            if b == a:
                continue
            fork = next(j for j in _ancestors(skeleton, a) if j in _ancestors(skeleton, b))
            if fork in (a, b):
                continue
            (na, la_len), (nb, lb_len) = reach(fork, a), reach(fork, b)
            if na != nb or abs(la_len - lb_len) > 0.1 * max(la_len, lb_len, 1e-9):
                continue
            la, lb = _limb(skeleton, pose, fork, a), _limb(skeleton, pose, fork, b)
            if la and lb:
                legs = fork, (a, la), (b, lb)
                break
        if legs:
            break
    if legs is None:
        return found
    pelvis, (leaf_a, limb_a), (leaf_b, limb_b) = legs
    found["pelvis"] = known.get("pelvis", pelvis)
    toes = [lm[3] for lm in (limb_a, limb_b) if lm[3] is not None]
    # Forward: where the toes point and the knees bend (a foot kicked back points its toes backwards).
    forward = np.zeros(3)
    for lm in (limb_a, limb_b):
        forward += pose[lm[1]] - 0.5 * (pose[lm[0]] + pose[lm[2]])
        if lm[3] is not None:
            forward += pose[lm[3]] - pose[lm[2]]
    forward[1] = 0.0
    if np.linalg.norm(forward) < 1e-3 * size or (len(toes) < 2 and np.linalg.norm(forward) < 0.02 * size):
        forward = np.array([0.0, 0.0, 1.0])
    forward /= np.linalg.norm(forward)
    left_dir = np.cross(UP, forward)
    sides = _side_of(left_dir, [pose[limb_a[0]], pose[limb_b[0]]], pose[pelvis])
    for side, lm in zip(sides, (limb_a, limb_b)):
        for part, j in zip(("hip", "knee", "ankle", "toe"), lm):
            if j is not None:
                found[f"{side}_{part}"] = j
    # The head: the highest leaf not in the legs; the arms: the two leaves reaching farthest sideways.
    in_legs = set(skeleton.descendants(limb_a[0])) | set(skeleton.descendants(limb_b[0])) | {limb_a[0], limb_b[0]}
    upper = [j for j in leaves if j not in in_legs and pelvis in _ancestors(skeleton, j)]
    if not upper:
        return found

    def paired(j: int) -> bool:
        """A leaf with a mirror leaf (same depth below the pelvis, same chain length): a hand or finger."""
        n, length = reach(pelvis, j)
        return any(o != j and reach(pelvis, o)[0] == n and abs(reach(pelvis, o)[1] - length) <= 0.03 * length
                   for o in upper)

    unpaired = [j for j in upper if not paired(j)]
    top = max(unpaired or upper, key=lambda j: pose[j, 1])
    head = top if not skeleton.end_sites[top] else int(skeleton.parents[top])
    if head != pelvis:
        found["head"] = head
    head_path = set(_ancestors(skeleton, head))
    arms = []
    for j in sorted(upper, key=lambda j: -abs(float(np.dot(pose[j] - pose[pelvis], left_dir)))):
        if j in head_path or j == top:
            continue
        fork = next(k for k in _ancestors(skeleton, j) if k in head_path)
        if any(f == fork and _chain(skeleton, fork, j)[:1] == _chain(skeleton, fork, o)[:1] for f, o, _ in arms):
            continue  # another leaf of an arm already taken (a finger of the same hand)
        limb = _limb(skeleton, pose, fork, j, arm=True)
        if limb:
            arms.append((fork, j, limb))
        if len(arms) == 2:
            break
    if len(arms) == 2:
        sides = _side_of(left_dir, [pose[arms[0][2][1]], pose[arms[1][2][1]]], pose[pelvis])
        for side, (fork, _, (shoulder, elbow, wrist, _next)) in zip(sides, arms):
            found[f"{side}_shoulder"], found[f"{side}_elbow"], found[f"{side}_wrist"] = shoulder, elbow, wrist
            parent = int(skeleton.parents[shoulder])
            if parent != fork and parent not in head_path:
                found[f"{side}_clavicle"] = parent
        forks = {a[0] for a in arms}
        neck = [j for j in _ancestors(skeleton, head) if j not in forks and any(f in _ancestors(skeleton, j)
                                                                           for f in forks)]
        if neck and neck[-1] != head:
            found["neck"] = neck[-1]
    return found


# ---------------------------------------------------------------------------
# The cache and the user's joint map

@dataclass
class _Entry:
    joint_map: dict = field(default_factory=dict)
    source: str | None = None
    roles: Roles | None = None


_CACHE: "weakref.WeakKeyDictionary[Skeleton, _Entry]" = weakref.WeakKeyDictionary()
ALL_ROLES = CENTRE_ROLES + SIDE_ROLES


def _known_role(role: str) -> bool:
    return role in ALL_ROLES or bool(re.fullmatch(r"spine_[1-9]\d?", role))


def check_joint_map(joint_map, where: str = "joint map") -> dict:
    """A joint map as ``{role: joint name}``, each role checked (a :class:`RoleError` otherwise)."""
    if not isinstance(joint_map, dict):
        raise RoleError(f"{where}: a joint map is a JSON object from role to joint name, "
                        f"not {type(joint_map).__name__}")
    for role, joint in joint_map.items():
        if not _known_role(role):
            raise RoleError(f"{where}: unknown role {role!r} (roles: {', '.join(ALL_ROLES)}, spine_1, spine_2, ...)")
        if not isinstance(joint, str):
            raise RoleError(f"{where}: role {role!r} must name a joint (a string), not {joint!r}")
    return dict(joint_map)


def read_joint_map(path) -> dict:
    """A joint map file: a JSON object from role name to joint name (each role once)."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as e:
        raise RoleError(f"{path}: cannot read the joint map: {e.strerror or e}") from None

    def once(pairs):
        seen = {}
        for key, value in pairs:
            if key in seen:
                line, col = _key_position(text, key, 2)
                raise RoleError(f"{path}:{line}:{col}: role {key!r} is given twice in the joint map")
            seen[key] = value
        return seen

    try:
        data = json.loads(text, object_pairs_hook=once)
    except json.JSONDecodeError as e:
        raise RoleError(f"{path}:{e.lineno}:{e.colno}: the joint map is not valid JSON: {e.msg}") from None
    try:
        return check_joint_map(data, str(path))
    except RoleError as e:
        role = next((r for r in (data if isinstance(data, dict) else {}) if repr(r) in str(e)), None)
        if role is None:
            raise
        line, col = _key_position(text, role)
        raise RoleError(str(e).replace(f"{path}: ", f"{path}:{line}:{col}: ", 1)) from None


def _key_position(text: str, key: str, nth: int = 1) -> tuple[int, int]:
    """Line and column (1-based) of the ``nth`` occurrence of ``"key":`` in a JSON text (1, 1 if absent)."""
    found = [m.start() for m in re.finditer(re.escape(json.dumps(key)) + r"\s*:", text)]
    if len(found) < nth:
        return 1, 1
    at = found[nth - 1]
    return text.count("\n", 0, at) + 1, at - (text.rfind("\n", 0, at) + 1) + 1


def bind(skeleton: Skeleton, joint_map: dict | None = None, source: str | None = None) -> bool:
    """Attach a user's joint map and the file name to a skeleton (clears its cached roles).

    A map none of whose joints the skeleton has is for another rig (a
    command's other input) and is not applied.

    Returns
    -------
    bool
        Whether the map applies to this skeleton.

    Raises
    ------
    RoleError
        When the map names some of the skeleton's joints and others it does not have.
    """
    joint_map = check_joint_map(dict(joint_map or {}))
    missing = {r: j for r, j in joint_map.items() if j not in skeleton.names}
    applies = bool(joint_map) and len(missing) < len(joint_map)
    entry = _CACHE.get(skeleton)
    if applies and missing:
        source = source or (entry.source if entry else None)
        where = f"{source}: " if source else ""
        listed = ", ".join(f"{r!r} as {j!r}" for r, j in missing.items())
        raise RoleError(f"{where}the joint map gives {listed}, which this skeleton does not have "
                        "(its other joints are this skeleton's: a misspelt name?)")
    joint_map = joint_map if applies else {}
    if entry is not None and entry.joint_map == joint_map and (source is None or entry.source == source):
        return applies
    _CACHE[skeleton] = _Entry(joint_map, source if source is not None else (entry.source if entry else None))
    return applies


def roles_source(skeleton: Skeleton) -> str | None:
    """The file a skeleton was read from, when :func:`bind` was told."""
    entry = _CACHE.get(skeleton)
    return entry.source if entry else None


def detect(skeleton: Skeleton, pose: np.ndarray | None = None, joint_map: dict | None = None,
           source: str | None = None) -> Roles:
    """Find the roles of a skeleton (no cache).

    Parameters
    ----------
    pose : ndarray of shape (n_joints, 3), optional
        Global joint positions (a first frame) for the topology step;
        default the rest pose.
    """
    pose = rest_points(skeleton) if pose is None else np.asarray(pose, dtype=np.float64)
    joint_map = joint_map or {}
    mapped = {r: skeleton.names.index(j) for r, j in joint_map.items() if j in skeleton.names}
    named = _from_names(skeleton)
    known = {**named, **mapped}
    guessed = set()
    needs = ("pelvis", "head") + tuple(f"{s}_{p}" for s in SIDES for p in ("hip", "knee", "ankle", "shoulder",
                                                                           "elbow", "wrist"))
    if any(r not in known for r in needs):
        topo = _from_topology(skeleton, pose, known)
        taken = set(known.values())
        for role, j in topo.items():
            if role not in known and j not in taken:
                known[role] = j
                taken.add(j)
                guessed.add(role)
    if "pelvis" not in known:
        hips = [known[f"{s}_hip"] for s in SIDES if f"{s}_hip" in known]
        if len(hips) == 2:
            known["pelvis"] = next(j for j in _ancestors(skeleton, hips[0]) if j in _ancestors(skeleton, hips[1]))
            guessed.add("pelvis")
    if not any(r.startswith("spine_") for r in mapped) and "pelvis" in known:
        top = known.get("neck", known.get("head"))
        if top is not None and _is_below(skeleton, top, known["pelvis"]):
            chain = [j for j in _chain(skeleton, known["pelvis"], top) if j != top]
            ends_guessed = "pelvis" in guessed or ("neck" if "neck" in known else "head") in guessed
            for i, j in enumerate(chain):
                known[f"spine_{i + 1}"] = j
                if ends_guessed:  # the chain between guessed ends is a guess too
                    guessed.add(f"spine_{i + 1}")
    order = ["pelvis"] + sorted((r for r in known if r.startswith("spine_")), key=lambda r: int(r[6:])) + [
        "neck", "head"] + list(SIDE_ROLES)
    joints = {r: int(known[r]) for r in order if r in known}
    if mapped:
        _check_mapped(skeleton, joints, set(mapped), source)
    return Roles(joints, frozenset(guessed & set(joints)), frozenset(mapped), skeleton.names, source)


CHAINS = (("pelvis", "neck"), ("neck", "head"), *((f"{s}_{a}", f"{s}_{b}") for s in SIDES for a, b in (
    ("hip", "knee"), ("knee", "ankle"), ("ankle", "toe"), ("clavicle", "shoulder"), ("shoulder", "elbow"),
    ("elbow", "wrist"))), *(("pelvis", f"{s}_hip") for s in SIDES))
"""Pairs of roles where the second hangs below the first."""


def _check_mapped(skeleton: Skeleton, joints: dict, mapped: set, source: str | None) -> None:
    """Refuse a joint map that makes no body: one joint in two roles, a limb out of its chain, a pelvis
    above the joint the legs hang from (a game rig's ground root)."""
    where = f"{source}: " if source else ""
    names = skeleton.names
    by_joint: dict = {}
    for role, j in joints.items():
        by_joint.setdefault(j, []).append(role)
    for j, rs in by_joint.items():
        if len(rs) > 1 and set(rs) & mapped:
            raise RoleError(f"{where}the joint map makes {names[j]!r} both {' and '.join(rs)}: one joint, one role")
    for top, low in CHAINS:
        if top in joints and low in joints and {top, low} & mapped and not _is_below(skeleton, joints[low],
                                                                                       joints[top]):
            raise RoleError(f"{where}the joint map's {low} ({names[joints[low]]!r}) does not hang below its "
                            f"{top} ({names[joints[top]]!r})")
    hips = [joints.get(f"{s}_hip") for s in SIDES]
    if "pelvis" in mapped and None not in hips:
        both = next(j for j in _ancestors(skeleton, hips[0]) if j in _ancestors(skeleton, hips[1]))
        if joints["pelvis"] != both and not _is_below(skeleton, joints["pelvis"], both):
            raise RoleError(f"{where}the joint map's pelvis {names[joints['pelvis']]!r} is above {names[both]!r}, "
                            f"the joint both legs hang from (a ground root is not the pelvis)")


def roles_of(skeleton: Skeleton, pose: np.ndarray | None = None) -> Roles:
    """The roles of a skeleton, cached per skeleton object (the joint map bound to it applies).

    ``pose`` (global positions of one frame, shape (n_joints, 3)) is used for
    the topology step the first time; later calls reuse the cached roles.
    """
    entry = _CACHE.get(skeleton)
    if entry is None:
        entry = _CACHE[skeleton] = _Entry()
    if entry.roles is None:
        entry.roles = detect(skeleton, pose, entry.joint_map, entry.source)
    return entry.roles
