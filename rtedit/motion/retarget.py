"""Retargeting a motion onto another skeleton through joint roles.

Rest poses differ between rigs (CMU's stands upright with its arms out; a
game rig such as Bandai-Namco's lays every bone along its joint's X axis),
so local rotations cannot be copied. Instead each base joint that drives a
role bone gets the world rotation that points its bone where the source's
bone points on that frame, and local rotations follow from the world ones:

- The role bones: hip -> knee, knee -> ankle, ankle -> toe,
  clavicle -> shoulder, shoulder -> elbow, elbow -> wrist, neck -> head, and
  the spine from the pelvis up to the neck as a curve (rigs count their spine
  joints differently: with as many non-zero spine bones on both sides they
  pair one to one, otherwise each base spine joint takes the point of the
  source's spine at the same share of its length; the whole chain is then
  turned so that pelvis -> neck points exactly as the source's).
- The direction of each bone is matched exactly; its twist comes from a
  secondary axis. For limbs and the neck, that axis is fixed in the joint's
  own frame: the average over each clip of the limb's bend normal (the
  knee's, elbow's or ankle's hinge) or, where the limb hardly bends, of the
  body's left-right axis. Pairing the two clips' averaged axes is the common
  reference pose of the two rigs; per frame the source's joint rotation
  carries its axis, so twist follows the source's. Spine joints take the
  left-right axis blended from the hips' (at the pelvis) to the shoulders' (at
  the neck).
- The pelvis is turned by its hips (left hip - right hip) and the first
  spine bone (or, when that bone has no length, as on CMU skeletons, the
  trunk's axis carried by the source's pelvis).
- Head, wrists and toes (no role bone below them) keep their rotation
  relative to their parent role joint as the source has it, seen through
  the parent's reference pose.
- Joints without a counterpart (CMU's LHipJoint and Neck1, fingers, a game
  rig's ground root, a spine joint whose bone has no length) keep the base
  clip's mean rotation.

The body's path, the pelvis's world position, is the source's scaled by the
ratio of leg lengths (base / source), put on whichever joint carries the
base's translation. A source standing along another axis than the base (a
Z-up file against a Y-up one) is turned onto the base's up axis first.
Frame rates are left alone (resample first).
"""

from __future__ import annotations

from itertools import pairwise

import numpy as np

from rtedit.errors import MotionError, RetargetError
from rtedit.motion import quaternion as quat
from rtedit.motion.contacts import leg_length
from rtedit.motion.kinematics import forward_kinematics
from rtedit.motion.motion import Motion
from rtedit.motion.roles import SIDES, Roles, roles_of
from rtedit.motion.skeleton import Skeleton

REQUIRED_ROLES = ("pelvis", "neck", "head") + tuple(
    f"{s}_{p}" for s in SIDES for p in ("hip", "knee", "ankle", "shoulder", "elbow", "wrist"))


def _limb_bones() -> tuple:
    """(joint role, child role, secondary axes best first) of every limb bone and the neck.

    A secondary axis is ``("bend", a, b, c)``, the normal of the bones
    a -> b -> c (a hinge), or one of the body's axes: ``("lateral",)`` (left
    hip - right hip), ``("chest",)`` (left shoulder - right shoulder),
    ``("up",)`` (pelvis -> neck) or ``("forward",)`` (lateral x up).
    """
    out = []
    for s in SIDES:
        knee = ("bend", f"{s}_hip", f"{s}_knee", f"{s}_ankle")
        ankle = ("bend", f"{s}_knee", f"{s}_ankle", f"{s}_toe")
        elbow = ("bend", f"{s}_shoulder", f"{s}_elbow", f"{s}_wrist")
        out += [(f"{s}_hip", f"{s}_knee", (knee, ("lateral",))),
                (f"{s}_knee", f"{s}_ankle", (knee, ("lateral",))),
                (f"{s}_ankle", f"{s}_toe", (ankle, ("lateral",))),
                (f"{s}_clavicle", f"{s}_shoulder", (("up",), ("forward",))),
                (f"{s}_shoulder", f"{s}_elbow", (elbow, ("forward",), ("lateral",))),
                (f"{s}_elbow", f"{s}_wrist", (elbow, ("forward",), ("lateral",)))]
    return tuple(out) + (("neck", "head", (("chest",), ("lateral",))),)


LIMB_BONES = _limb_bones()
# Role joints with no role bone below them, and the role whose reference pose they turn in.
LEAVES = {"head": "neck", **{f"{s}_{p}": f"{s}_{q}" for s in SIDES for p, q in (("wrist", "elbow"),
                                                                                   ("toe", "ankle"))}}
MIN_AXIS_STRENGTH = 0.05  # a secondary axis whose clip average is shorter (a limb that never bends) is skipped
UPRIGHT_SHARE = 0.9  # a clip stands along an axis when its mean head-over-feet direction is this close to it


class _Clip:
    """A motion's world pose, roles and role-chain geometry (source or base)."""

    def __init__(self, motion: Motion, turn: np.ndarray | None = None):
        self.motion = motion
        self.skeleton = motion.skeleton
        g_rot, g_pos = forward_kinematics(motion.skeleton, motion.rotations, motion.translations)
        if turn is not None:
            g_rot = quat.mul(turn, g_rot)
            g_pos = quat.rotate(turn, g_pos)
        self.rot, self.pos = g_rot, g_pos
        self.roles = roles_of(motion.skeleton, g_pos[0])

    def j(self, role: str) -> int:
        return self.roles.joints[role]

    def vector(self, a: str, b: str) -> np.ndarray:
        """World vectors from role ``a`` to role ``b``, shape (n_frames, 3)."""
        return self.pos[:, self.j(b)] - self.pos[:, self.j(a)]

    def axis(self, kind: tuple) -> np.ndarray:
        """A secondary axis in world space per frame, shape (n_frames, 3) (bend normals keep their sine as length)."""
        if kind[0] == "bend":
            u, v = _unit(self.vector(kind[1], kind[2])), _unit(self.vector(kind[2], kind[3]))
            return np.cross(u, v)
        lateral = _unit(self.vector("right_hip", "left_hip"))
        if kind[0] == "lateral":
            return lateral
        if kind[0] == "chest":
            return _unit(self.vector("right_shoulder", "left_shoulder"))
        up = _unit(self.vector("pelvis", "neck"))
        if kind[0] == "up":
            return up
        return _unit(np.cross(lateral, up))

    def local_mean(self, joint: int, world: np.ndarray) -> np.ndarray:
        """The clip's mean of ``world`` vectors (n_frames, 3) seen in ``joint``'s frame, shape (3,)."""
        return quat.rotate(quat.conjugate(self.rot[:, joint]), world).mean(axis=0)


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 1e-12, n, 1.0)


def _orthogonal(v: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """``v`` without its component along unit ``axis``."""
    return v - np.sum(v * axis, axis=-1, keepdims=True) * axis


def _basis(primary: np.ndarray, secondary: np.ndarray) -> np.ndarray:
    """Orthonormal frames (columns: primary, secondary made orthogonal, their cross), shape (..., 3, 3).

    Where the secondary is parallel to the primary, any axis perpendicular to it serves.
    """
    e1 = _unit(primary)
    e2 = _orthogonal(secondary, e1)
    weak = np.linalg.norm(e2, axis=-1) < 1e-6
    if np.any(weak):
        helper = np.where(np.abs(e1[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
        e2 = np.where(weak[..., None], _orthogonal(helper, e1), e2)
    e2 = _unit(e2)
    return np.stack([e1, e2, np.cross(e1, e2)], axis=-1)


def _turn_between(local: np.ndarray, world: np.ndarray) -> np.ndarray:
    """Rotations taking the frames ``local`` onto the frames ``world`` (both (..., 3, 3)), as quaternions."""
    return quat.from_matrix(world @ np.swapaxes(local, -1, -2))


def _mean_rotations(rotations: np.ndarray) -> np.ndarray:
    """Per-joint mean of unit quaternions (n_frames, n_joints, 4) -> (n_joints, 4), signs aligned first."""
    q = np.asarray(rotations, dtype=np.float64)
    signs = np.where(np.sum(q * q[:1], axis=-1, keepdims=True) < 0, -1.0, 1.0)
    return quat.normalize((q * signs).mean(axis=0))


def _static_vector(skeleton: Skeleton, top: int, joint: int, rot: np.ndarray, tr: np.ndarray) -> np.ndarray:
    """Position of ``joint`` in the frame of its ancestor ``top`` with the joints between held at ``rot``/``tr``."""
    chain = []
    k = joint
    while k != top:
        chain.append(k)
        k = int(skeleton.parents[k])
        if k < 0:
            raise ValueError(f"joint {joint} is not below joint {top}")
    r, v = quat.identity(), np.zeros(3)
    for k in reversed(chain):
        v = v + quat.rotate(r, tr[k])
        r = quat.mul(r, rot[k])
    return v


def missing_roles(source: Roles, base: Roles) -> tuple[list[str], list[str]]:
    """The roles retargeting needs that the source, and the base, lack (in role order)."""
    return ([r for r in REQUIRED_ROLES if r not in source.joints],
            [r for r in REQUIRED_ROLES if r not in base.joints])


def check_roles(source: Roles, base: Roles) -> None:
    """Refuse a pair of skeletons that share too few roles to retarget one onto the other.

    Raises
    ------
    RetargetError
        Naming the roles missing in each file.
    """
    in_source, in_base = missing_roles(source, base)
    if not in_source and not in_base:
        return
    src = source.source or "the clip"
    dst = base.source or "the base clip"
    parts = [f"missing in {name}: {', '.join(m)}" for m, name in ((in_source, src), (in_base, dst)) if m]
    raise RetargetError(
        f"{src}: cannot retarget onto the skeleton of {dst}: they share too few joint roles ({'; '.join(parts)}); "
        f"name the joints in a joint map (--joint-map map.json; rtedit info --json lists the roles found)")


def up_axis(motion: Motion) -> np.ndarray | None:
    """The world axis a clip stands along, a signed unit vector of shape (3,), or ``None`` when unclear.

    The axis nearest the mean head-over-feet direction, when that direction is
    within :data:`UPRIGHT_SHARE` of it and the pelvis travels along it by less
    than a leg length (a clip that crawls along an axis does not stand on it).
    """
    clip = _Clip(motion)
    if any(r not in clip.roles.joints for r in ("pelvis", "head", "left_ankle", "right_ankle")):
        return None
    feet = 0.5 * (clip.pos[:, clip.j("left_ankle")] + clip.pos[:, clip.j("right_ankle")])
    mean = _unit(clip.pos[:, clip.j("head")] - feet).mean(axis=0)
    k = int(np.argmax(np.abs(mean)))
    if abs(mean[k]) < UPRIGHT_SHARE * max(np.linalg.norm(mean), 1e-12) or np.linalg.norm(mean) < 0.5:
        return None
    travel = float(np.ptp(clip.pos[:, clip.j("pelvis"), k]))
    try:
        leg = leg_length(motion.skeleton)
    except MotionError:
        leg = np.inf
    if travel > leg:
        return None
    axis = np.zeros(3)
    axis[k] = np.sign(mean[k])
    return axis


def _secondary_pair(src: _Clip, base: _Clip, joint: str, p_src: np.ndarray, p_base: np.ndarray,
                    kinds: tuple) -> tuple[np.ndarray, np.ndarray]:
    """The first secondary axis that both clips show in ``joint``'s frame: (source axis, base axis), each (3,)."""
    best = None
    for kind in kinds:
        if not all(r in src.roles.joints and r in base.roles.joints for r in kind[1:]):
            continue
        pair = []
        for clip, p in ((src, p_src), (base, p_base)):
            pair.append(_orthogonal(clip.local_mean(clip.j(joint), clip.axis(kind)), _unit(p)))
        strength = min(np.linalg.norm(a) for a in pair)
        if strength >= MIN_AXIS_STRENGTH:
            return pair[0], pair[1]
        if best is None or strength > best[0]:
            best = (strength, pair)
    return best[1][0], best[1][1]


def _spine(src: _Clip, base: _Clip, rest_rot: np.ndarray, rest_tr: np.ndarray) -> dict:
    """World targets of the base's pelvis and spine joints: {joint: (primary (F, 3), secondary (F, 3),
    local primary (3,), local secondary (3,))}, secondary axes as left-right axes blended up the spine."""
    sk = base.skeleton
    chain_s = [src.j("pelvis")] + src.roles.spine + [src.j("neck")]
    chain_b = [base.j("pelvis")] + base.roles.spine + [base.j("neck")]
    q = src.pos[:, chain_s]
    len_s = np.median(np.linalg.norm(np.diff(q, axis=1), axis=-1), axis=0)
    vec_b = [_static_vector(sk, a, b, rest_rot, rest_tr) for a, b in pairwise(chain_b)]
    len_b = np.array([np.linalg.norm(v) for v in vec_b])
    tol_s, tol_b = 1e-6 * max(len_s.sum(), 1e-12), 1e-6 * max(len_b.sum(), 1e-12)
    nz_s = [k for k in range(len(len_s)) if len_s[k] > tol_s]
    nz_b = [k for k in range(len(len_b)) if len_b[k] > tol_b]
    if not nz_s or not nz_b:
        raise RetargetError("cannot retarget: the spine from the pelvis to the neck has no length")
    points = q[:, [0] + [k + 1 for k in nz_s]]
    tau_s = np.concatenate([[0.0], np.cumsum(len_s[nz_s])]) / len_s[nz_s].sum()
    tau_b = np.concatenate([[0.0], np.cumsum(len_b[nz_b])]) / len_b[nz_b].sum()
    if len(nz_s) == len(nz_b):
        targets = points
    else:
        seg = np.clip(np.searchsorted(tau_s, tau_b, side="right") - 1, 0, len(nz_s) - 1)
        w = ((tau_b - tau_s[seg]) / (tau_s[seg + 1] - tau_s[seg]))[None, :, None]
        targets = points[:, seg] * (1 - w) + points[:, seg + 1] * w
    dirs = _unit(np.diff(targets, axis=1))
    reach = np.einsum("k,fkd->fd", len_b[nz_b], dirs)
    dirs = quat.rotate(quat.between_vectors(reach, points[:, -1] - points[:, 0])[:, None], dirs)
    lat_low, lat_high = src.axis(("lateral",)), src.axis(("chest",))
    base_low, base_high = base.axis(("lateral",)), base.axis(("chest",))
    pelvis = chain_b[0]
    hips_loc = (_static_vector(sk, pelvis, base.j("left_hip"), rest_rot, rest_tr)
                - _static_vector(sk, pelvis, base.j("right_hip"), rest_rot, rest_tr))
    out = {}
    if nz_b[0] == 0 and len(nz_b) == 1:
        # One trunk bone from the pelvis to the neck: it points as the source's trunk, the hips give the twist.
        out[pelvis] = (dirs[:, 0], lat_low, vec_b[0], _orthogonal(base.local_mean(pelvis, base_low), _unit(vec_b[0])))
        return out
    # The pelvis is turned by its hips; its tilt is the first spine bone's (a game rig's Hips -> Spine),
    # or, where the pelvis drives no spine bone (CMU's LowerBack sits on the hips), the trunk's axis as
    # the source's pelvis carries it.
    if nz_b[0] == 0:
        up_world, up_loc = dirs[:, 0], vec_b[0]
    else:
        up_s, up_loc = _secondary_pair(src, base, "pelvis", src.local_mean(src.j("pelvis"), lat_low), hips_loc,
                                       (("up",), ("forward",)))
        up_world = quat.rotate(src.rot[:, src.j("pelvis")], up_s)
    out[pelvis] = (lat_low, up_world, hips_loc, up_loc)
    if nz_b[0] == 0:
        # The first spine bone follows the pelvis; the bones above it turn so that the chain still ends on
        # the source's pelvis -> neck line.
        pelvis_rot = _turn_between(_basis(hips_loc, up_loc), _basis(lat_low, up_world))
        first = quat.rotate(pelvis_rot, vec_b[0])
        above = np.einsum("k,fkd->fd", len_b[nz_b[1:]], dirs[:, 1:])
        line = _unit(points[:, -1] - points[:, 0])
        along = np.sum(line * first, axis=-1)
        disc = along ** 2 - np.sum(first * first, axis=-1) + np.sum(above * above, axis=-1)
        end = (along + np.sqrt(np.maximum(disc, 0.0)))[:, None] * line
        dirs[:, 1:] = quat.rotate(quat.between_vectors(above, end - first)[:, None], dirs[:, 1:])
    for i, k in enumerate(nz_b):
        if k == 0:
            continue
        joint, t = chain_b[k], tau_b[i]
        p_loc = vec_b[k]
        s_loc = _orthogonal(base.local_mean(joint, (1 - t) * base_low + t * base_high), _unit(p_loc))
        out[joint] = (dirs[:, i], (1 - t) * lat_low + t * lat_high, p_loc, s_loc)
    return out


def rest_direction_gap(a: Skeleton, b: Skeleton) -> float:
    """Largest angle in degrees between the rest directions of the same bone in two skeletons of one topology.

    Two CMU subjects share names and tree, but their rest bones point up to
    12 degrees apart (a clavicle): copying local rotations between them turns
    those bones by as much.
    """
    la, lb = np.linalg.norm(a.offsets, axis=-1), np.linalg.norm(b.offsets, axis=-1)
    ok = (la > 1e-9) & (lb > 1e-9)
    ok[0] = False
    cos = np.sum(a.offsets[ok] * b.offsets[ok], axis=-1) / (la[ok] * lb[ok])
    return float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))).max()) if ok.any() else 0.0


def retarget_by_roles(motion: Motion, base: Motion, *, keep_source_rotations: bool = False) -> Motion:
    """``motion`` on ``base``'s skeleton, bone directions matched through joint roles.

    Parameters
    ----------
    motion : Motion
        The clip to retarget (any skeleton with the :data:`REQUIRED_ROLES`).
    base : Motion
        A clip on the target skeleton: its skeleton, its mean rotations for
        joints without a counterpart and its axes for the reference pose.
    keep_source_rotations : bool
        For two skeletons of the same topology: joints below every matched
        role joint (fingers, thumbs, toe ends) take the source's own local
        rotations instead of the base's mean.

    Returns
    -------
    Motion
        On ``base.skeleton``, with ``motion``'s frames and frame rate.

    Raises
    ------
    RetargetError
        When the skeletons share too few roles (the message lists them).
    """
    src_roles = roles_of(motion.skeleton, forward_kinematics(motion.skeleton, motion.rotations[:1],
                                                             motion.translations[:1])[1][0])
    base_roles = roles_of(base.skeleton, forward_kinematics(base.skeleton, base.rotations[:1],
                                                            base.translations[:1])[1][0])
    check_roles(src_roles, base_roles)
    up_s, up_b = up_axis(motion), up_axis(base)
    turn = None
    if up_s is not None and up_b is not None and not np.allclose(up_s, up_b):
        turn = quat.between_vectors(up_s, up_b)
    src, dst = _Clip(motion, turn), _Clip(base)
    sk = base.skeleton
    n, n_joints = motion.n_frames, sk.n_joints
    rest_rot = _mean_rotations(base.rotations)
    rest_tr = base.translations.mean(axis=0)

    # World targets of the joints whose bones are matched: {joint: (primary, secondary, local ones)}.
    targets = _spine(src, dst, rest_rot, rest_tr)
    frames_ref = {}  # role -> (source reference frame, base reference frame), for the leaves below it
    for role, child, kinds in LIMB_BONES:
        if not all(r in src.roles.joints and r in dst.roles.joints for r in (role, child)):
            continue
        js, jb = src.j(role), dst.j(role)
        p_loc = _static_vector(sk, jb, dst.j(child), rest_rot, rest_tr)
        p_world = src.vector(role, child)
        p_src = src.local_mean(js, _unit(p_world))
        if np.linalg.norm(p_loc) < 1e-9 or np.linalg.norm(p_src) < 1e-9:
            continue
        s_src, s_loc = _secondary_pair(src, dst, role, p_src, p_loc, kinds)
        targets[jb] = (p_world, quat.rotate(src.rot[:, js], s_src), p_loc, s_loc)
        frames_ref[role] = (_basis(p_src, s_src), _basis(p_loc, s_loc))

    world = {j: _turn_between(_basis(pl, sl), _basis(pw, sw)) for j, (pw, sw, pl, sl) in targets.items()}
    leaves = {}
    for leaf, parent in LEAVES.items():
        if parent in frames_ref and leaf in src.roles.joints and leaf in dst.roles.joints:
            ref_s, ref_b = frames_ref[parent]
            m = quat.from_matrix(ref_s @ ref_b.T)  # the base's frame of the parent -> the source's
            rel = quat.mul(quat.conjugate(src.rot[:, src.j(parent)]), src.rot[:, src.j(leaf)])
            leaves[dst.j(leaf)] = (dst.j(parent), quat.mul(quat.mul(quat.conjugate(m), rel), m))

    # Joints between two role joints hold the reference pose the role bones were matched through;
    # only those below every role joint (fingers, toe and head ends) may keep the source's own rotations.
    matched = set(world) | set(leaves)
    own = np.zeros(n_joints, dtype=bool)
    if keep_source_rotations:
        own = np.array([not any(d in matched for d in sk.descendants(j)) for j in range(n_joints)])
    g = np.empty((n, n_joints, 4))
    rot = np.empty((n, n_joints, 4))
    for j in range(n_joints):
        par = int(sk.parents[j])
        parent_rot = quat.identity((n,)) if par < 0 else g[:, par]
        if sk.end_sites[j]:
            g[:, j], rot[:, j] = parent_rot, rest_rot[j]
            continue
        if j in world:
            g[:, j] = world[j]
        elif j in leaves:
            g[:, j] = quat.mul(g[:, leaves[j][0]], leaves[j][1])
        else:
            g[:, j] = quat.mul(parent_rot, motion.rotations[:, j] if own[j] else rest_rot[j])
        rot[:, j] = quat.mul(quat.conjugate(parent_rot), g[:, j])
    rot = quat.make_continuous(quat.normalize(rot))

    # The body's path: the pelvis where the source's is, scaled by leg length, on the joint that carries it.
    tr = np.broadcast_to(rest_tr, (n, n_joints, 3)).copy()
    pelvis = dst.j("pelvis")
    carrier = pelvis
    while carrier >= 0 and not sk.has_position[carrier]:
        carrier = int(sk.parents[carrier])
    if carrier >= 0:
        scale = leg_length(sk) / leg_length(motion.skeleton)
        path = scale * src.pos[:, src.j("pelvis")]
        g_rot, g_pos = forward_kinematics(sk, rot, tr)
        shift = path - g_pos[:, pelvis]
        par = int(sk.parents[carrier])
        tr[:, carrier] += shift if par < 0 else quat.rotate(quat.conjugate(g_rot[:, par]), shift)
    return motion.replace(skeleton=sk, rotations=rot, translations=tr)
