"""Skeletal motions as UsdSkel: a SkelRoot with a Skeleton, its SkelAnimation and the capsule figure.

Written: ``Skeleton`` joint paths from the hierarchy (each joint's name made
a valid identifier, unique), rest transforms the offsets, bind transforms
the rest pose (every rotation the identity); ``SkelAnimation`` with per-frame
local rotations of every joint (End Sites carry the identity, as rtedit's
kinematics treat them) and their translations. When only the root's
translation changes (BVH), the translations are written once and the root's
path is the SkelRoot's time-sampled ``xformOp:translate`` (one vector a frame
instead of one array: half the samples; UsdSkel's world-space kinematics and
Blender's importer both follow it, and the figure moves as one); otherwise
every joint's translation is sampled per frame. ``Capsules``, the figure the renderer draws (:func:`rtedit.motion.capsule_mesh.capsule_mesh`)
as a mesh skinned rigidly to the joints. The rtedit skeleton (names, channel
layout, End Sites) is kept on the Skeleton prim as ``rtedit:skeleton`` so a
round trip gives it back as it was.

Read: the first Skeleton of a stage and the animation bound to it, sampled
at every time code it holds, as a :class:`~rtedit.motion.Motion` (a skeleton
another tool wrote: every joint rotates, the root translates too).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from rtedit.errors import FileFormatError
from rtedit.io.usd_stage import pxr, stage_meters, stage_rate, time_samples, to_rtedit, units_from_meters
from rtedit.motion.capsule_mesh import capsule_mesh
from rtedit.motion.motion import Motion
from rtedit.motion.roles import rest_points
from rtedit.motion.skeleton import POSITION_CHANNELS, Skeleton

SKELETON_ATTR = "rtedit:skeleton"


def joint_paths(skeleton: Skeleton) -> list:
    """UsdSkel joint paths (``Hips/Spine/...``), one per joint, each name a valid and unique identifier."""
    from pxr import Tf
    names, used = [], set()
    for name in skeleton.names:
        base = Tf.MakeValidIdentifier(name)
        token, k = base, 1
        while token in used:
            k += 1
            token = f"{base}_{k}"
        used.add(token)
        names.append(token)
    paths = []
    for j, p in enumerate(skeleton.parents):
        paths.append(names[j] if p < 0 else f"{paths[p]}/{names[j]}")
    return paths


def define_figure(stage, path: str, motion: Motion, height: float, *, offset=(0.0, 0.0, 0.0)) -> None:
    """A SkelRoot at ``path`` holding the skeleton, its animation and the capsule figure.

    Parameters
    ----------
    height : float
        Body height in the motion's units (sizes the capsules).
    offset : sequence of 3 float
        Where the figure stands (a translation of the SkelRoot, with the root's path; the component grid's cells).
    """
    from rtedit.io.npz_motion import skeleton_to_json
    _, Sdf, _, _, UsdSkel, Vt = pxr()
    sk = motion.skeleton
    root = UsdSkel.Root.Define(stage, path)
    skel = UsdSkel.Skeleton.Define(stage, f"{path}/Skeleton")
    joints = Vt.TokenArray(joint_paths(sk))
    skel.CreateJointsAttr(joints)
    skel.CreateJointNamesAttr(Vt.TokenArray(list(sk.names)))
    skel.CreateRestTransformsAttr(_translations(sk.offsets))
    skel.CreateBindTransformsAttr(_translations(rest_points(sk)))
    skel.GetPrim().CreateAttribute(SKELETON_ATTR, Sdf.ValueTypeNames.String, custom=True).Set(skeleton_to_json(sk))
    anim = UsdSkel.Animation.Define(stage, f"{path}/Skeleton/Animation")
    anim.CreateJointsAttr(joints)
    _animate(stage, root, anim, motion, np.asarray(offset, dtype=np.float64))
    UsdSkel.BindingAPI.Apply(skel.GetPrim()).CreateAnimationSourceRel().SetTargets([anim.GetPath()])
    _capsules(stage, f"{path}/Capsules", skel, motion, height)


def _animate(stage, root, anim, motion: Motion, place: np.ndarray) -> None:
    """The animation's samples: every joint's rotation per frame; every joint's translation per frame when
    a joint below the root translates, else once, the root's path then on the SkelRoot with ``place``."""
    Gf, _, _, UsdGeom, _, Vt = pxr()
    sk = motion.skeleton
    rotations = np.array(motion.rotations, dtype=np.float32)[..., [1, 2, 3, 0]]  # USD's quaternions: i, j, k, real
    rotations[:, np.asarray(sk.end_sites, dtype=bool)] = (0.0, 0.0, 0.0, 1.0)
    anim.CreateScalesAttr(Vt.Vec3hArray(sk.n_joints, Gf.Vec3h(1, 1, 1)))
    samples = [(anim.CreateRotationsAttr().GetPath(), (Vt.QuatfArray.FromNumpy(r) for r in rotations))]
    translations = anim.CreateTranslationsAttr()
    moving = np.ptp(motion.translations, axis=0).max(axis=1, initial=0.0) > 0
    root_alone = moving[0] and not moving[1:].any()  # BVH: a vector a frame on the SkelRoot, not an array
    if root_alone or place.any():
        op = UsdGeom.Xformable(root).AddTranslateOp()
        if root_alone:
            samples.append((op.GetAttr().GetPath(), Vt.Vec3dArray.FromNumpy(motion.translations[:, 0] + place)))
        else:
            op.Set(Gf.Vec3d(*map(float, place)))
    if moving[1:].any():
        samples.append((translations.GetPath(),
                        (Vt.Vec3fArray.FromNumpy(t) for t in np.asarray(motion.translations, dtype=np.float32))))
    else:
        first = np.asarray(motion.translations[0], dtype=np.float32).copy()
        if root_alone:
            first[0] = 0.0
        translations.Set(Vt.Vec3fArray.FromNumpy(first))
    with time_samples(stage) as put:
        for attribute, values in samples:
            for f, value in enumerate(values):
                put(attribute, f, value)


def _capsules(stage, path: str, skel, motion: Motion, height: float) -> None:
    """The capsule figure in the rest pose, each point bound to one joint with weight one."""
    Gf, _, _, UsdGeom, UsdSkel, Vt = pxr()
    points, faces, joints = capsule_mesh(motion.skeleton, height)
    mesh = UsdGeom.Mesh.Define(stage, path)
    mesh.CreatePointsAttr(Vt.Vec3fArray.FromNumpy(points.astype(np.float32)))
    corners = np.ones(faces.shape, dtype=bool)
    corners[:, 3] = faces[:, 2] != faces[:, 3]  # a triangle repeats its last index
    counts = corners.sum(axis=1)
    indices = faces[corners]
    mesh.CreateFaceVertexCountsAttr(Vt.IntArray.FromNumpy(counts.astype(np.int32)))
    mesh.CreateFaceVertexIndicesAttr(Vt.IntArray.FromNumpy(indices.astype(np.int32)))
    mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
    mesh.CreateExtentAttr(Vt.Vec3fArray([Gf.Vec3f(*map(float, points.min(0))), Gf.Vec3f(*map(float, points.max(0)))]))
    mesh.CreateDisplayColorPrimvar().Set(Vt.Vec3fArray([Gf.Vec3f(0.62, 0.66, 0.72)]))
    binding = UsdSkel.BindingAPI.Apply(mesh.GetPrim())
    binding.CreateSkeletonRel().SetTargets([skel.GetPath()])
    binding.CreateJointIndicesPrimvar(False, 1).Set(Vt.IntArray.FromNumpy(joints.astype(np.int32)))
    binding.CreateJointWeightsPrimvar(False, 1).Set(Vt.FloatArray.FromNumpy(np.ones(len(joints), np.float32)))
    binding.CreateGeomBindTransformAttr(Gf.Matrix4d(1.0))


def _translations(offsets: np.ndarray):
    _, _, _, _, _, Vt = pxr()
    m = np.tile(np.eye(4), (len(offsets), 1, 1))
    m[:, 3, :3] = offsets  # USD matrices act on row vectors: the translation is the last row
    return Vt.Matrix4dArray.FromNumpy(m)


def read_skeleton(stage, path: str) -> Motion | None:
    """The stage's first skeleton and its animation as a Motion, or ``None`` when it has no Skeleton."""
    from rtedit.io.npz_motion import skeleton_from_json
    _, _, Usd, _, UsdSkel, _ = pxr()
    skel_prim = next((p for p in stage.Traverse() if p.IsA(UsdSkel.Skeleton)), None)
    if skel_prim is None:
        return None
    cache = UsdSkel.Cache()
    query = cache.GetSkelQuery(UsdSkel.Skeleton(skel_prim))
    if not query:
        raise FileFormatError(f"skeleton {skel_prim.GetPath()} is not one USD can pose (its joints must name "
                              "parents before children, its transforms one per joint)", path)
    topology = query.GetTopology()
    n = len(query.GetJointOrder())
    if n == 0:
        raise FileFormatError(f"skeleton {skel_prim.GetPath()} has no joints", path)
    stored = skel_prim.GetAttribute(SKELETON_ATTR)
    if stored and stored.HasValue():
        skeleton = skeleton_from_json(stored.Get(), f"{skel_prim.GetPath()}.{SKELETON_ATTR}")
    else:
        skeleton = _foreign_skeleton(skel_prim, query, topology, path)
    anim = query.GetAnimQuery()
    times = [Usd.TimeCode.Default()] if not anim else _anim_times(anim, stage)
    rot = np.empty((len(times), n, 4))
    tr = np.empty((len(times), n, 3))
    rest_local = _rest_local(skel_prim, n)
    for f, t in enumerate(times):
        if anim:
            xf = anim.ComputeJointLocalTransformComponents(t)
            if not xf:
                raise FileFormatError(f"animation of {skel_prim.GetPath()} does not cover its joints", path)
            translations, rotations, _ = xf
            tr[f] = np.array(translations)
            rot[f] = np.array(rotations)[:, [3, 0, 1, 2]]  # USD's i, j, k, real
        else:
            tr[f] = rest_local[:, 3, :3]
            rot[f] = (1.0, 0.0, 0.0, 0.0)
    bad = ~(np.isfinite(rot).all(axis=-1) & np.isfinite(tr).all(axis=-1))
    if bad.any():
        f, j = (int(i[0]) for i in np.nonzero(bad))
        raise FileFormatError(f"{skel_prim.GetPath()}: joint {skeleton.names[j]!r} is not finite at time code "
                              f"{times[f]}", path)
    rot /= np.linalg.norm(rot, axis=-1, keepdims=True)
    codes = [0.0 if t == Usd.TimeCode.Default() else float(t) for t in times]
    skeleton = _placed(stage, skel_prim, codes, rot, tr, skeleton)
    return Motion(skeleton, rot, tr, stage_rate(stage, codes), None, units_from_meters(stage_meters(stage)))


def _placed(stage, skel_prim, times, rot: np.ndarray, tr: np.ndarray, skeleton: Skeleton) -> Skeleton:
    """Put the skeleton prim's own transform (another tool's scale, axes, placement; rtedit's root path on
    the SkelRoot) into the joints: rotations and translations in place (the root rotated and moved, lengths
    scaled); the skeleton with its offsets scaled by the first frame's scale is returned. Frames are then
    in rtedit's Y-up world."""
    from rtedit.motion.quaternion import from_matrix, mul
    m = np.stack([to_rtedit(stage, skel_prim, t) for t in times])  # (n_frames, 4, 4)
    scale = np.cbrt(np.linalg.det(m[:, :3, :3]))
    moved = ~np.isclose(m, np.eye(4)).all(axis=(1, 2))
    if moved.any():
        m, s = m[moved], scale[moved, None, None]
        tr[moved, 1:] *= s
        tr[moved, 0] = np.einsum("fij,fj->fi", m[:, :3, :3], tr[moved, 0]) + m[:, :3, 3]
        rot[moved, 0] = mul(from_matrix(m[:, :3, :3] / s), rot[moved, 0])
    if abs(scale[0] - 1.0) < 1e-12:
        return skeleton
    return dataclasses.replace(skeleton, offsets=skeleton.offsets * scale[0])


def _anim_times(anim, stage) -> list:
    times = anim.GetJointTransformTimeSamples()
    return times or [stage.GetStartTimeCode()]


def _rest_local(skel_prim, n: int) -> np.ndarray:
    from pxr import UsdSkel
    rest = UsdSkel.Skeleton(skel_prim).GetRestTransformsAttr().Get()
    return np.array(rest) if rest is not None and len(rest) == n else np.tile(np.eye(4), (n, 1, 1))


def _foreign_skeleton(skel_prim, query, topology, path: str) -> Skeleton:
    """A skeleton another tool wrote: joints named by their last path element, rest offsets from
    the rest transforms, the root translating and rotating, the others rotating."""
    order = list(query.GetJointOrder())
    n = len(order)
    parents = np.array([topology.GetParent(j) for j in range(n)])
    if parents[0] != -1 or np.any(parents[1:] < 0) or np.any(parents[1:] >= np.arange(1, n)):
        raise FileFormatError(f"skeleton {skel_prim.GetPath()} needs one root and parents before children", path)
    names = [str(p).rsplit("/", 1)[-1] for p in order]
    offsets = _rest_local(skel_prim, n)[:, 3, :3]
    rot = ("Zrotation", "Yrotation", "Xrotation")
    channels = [POSITION_CHANNELS + rot] + [rot] * (n - 1)
    return Skeleton(names, parents, offsets, tuple(channels), tuple([False] * n))
