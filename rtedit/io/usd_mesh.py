"""Animated meshes (faces) as ``UsdGeomMesh``, and their components as UsdSkel blend shapes.

:func:`write_mesh_usd` writes the topology once and, per frame, the points
and normals (a mesh cache). With ``shapes`` the mesh is instead its rest
points with one ``UsdSkelBlendShape`` per component (the component's
per-vertex basis as offsets), bound to a one-joint skeleton whose animation
gives each shape its weight ``u_i(t)`` on every frame: in Blender these are
shape keys with their animation, which an animator keeps editing.

:func:`read_mesh` reads either form back as the mesh's vertices per frame.
"""

from __future__ import annotations

import numpy as np

from rtedit.errors import FileFormatError
from rtedit.io.usd_stage import (
    ROOT,
    pxr,
    stage_meters,
    stage_rate,
    stage_units,
    time_samples,
    to_rtedit,
    transformed,
    units_from_meters,
    write_stage,
)
from rtedit.motion.point_motion import PointMotion

FACE, MARKERS = f"{ROOT}/Face", f"{ROOT}/Markers"
RANGE_KEY = "rtedit:componentRange"  # a blend shape's (lo, hi): its component's values over the take


def write_mesh_usd(path, points: np.ndarray, faces: np.ndarray, *, fps: float, units: str,
                   normals: np.ndarray | None = None, shapes: np.ndarray | None = None,
                   weights: np.ndarray | None = None, shape_names=None, markers=None, force: bool = False,
                   inputs: tuple = ()) -> None:
    """Write an animated mesh, or a rest mesh with animated blend shapes.

    Parameters
    ----------
    points : ndarray of shape (n_frames, n_vertices, 3), or (n_vertices, 3) with ``shapes``
        The vertices per frame; with ``shapes``, the rest mesh the shapes are added to.
    faces : ndarray of shape (n_faces, k) of int
        Polygons, counter-clockwise seen from outside.
    normals : ndarray of shape (n_frames, n_vertices, 3), optional
        Per-frame vertex normals (without ``shapes``).
    shapes : ndarray of shape (n_shapes, n_vertices, 3), optional
        Per-vertex offsets of each blend shape (a component's basis).
    weights : ndarray of shape (n_frames, n_shapes), optional
        Each shape's weight per frame (the component values ``u_i(t)``).
    shape_names : sequence of str, optional
        Default ``C1, C2, ...``.
    markers : PointMotion, optional
        The markers that drive the mesh, written beside it as ``/Root/Markers``
        (:mod:`rtedit.io.usd_points`); :func:`rtedit.io.load` then reads them back.
    """
    points = np.asarray(points, dtype=np.float64)
    if shapes is not None:
        shapes, weights = np.asarray(shapes, dtype=np.float64), np.asarray(weights, dtype=np.float64)
        if points.ndim != 2 or shapes.shape[1:] != points.shape or weights.shape[1:] != shapes.shape[:1]:
            raise ValueError(f"blend shapes need points (V, 3), shapes (K, V, 3) and weights (F, K); got "
                             f"{points.shape}, {shapes.shape}, {weights.shape}")
        n_frames = weights.shape[0]
        points, shapes, weights, ranges = slider_weights(points, shapes, weights)
    else:
        ranges = None
        n_frames = points.shape[0]

    def fill(stage, root):
        _define_mesh(stage, points, faces, normals, shapes, weights, shape_names, ranges)
        if markers is not None:
            from rtedit.io.usd_points import define_points
            define_points(stage, MARKERS, markers)

    write_stage(path, fill, fps=fps, n_frames=n_frames, meters_per_unit=stage_units(units), force=force,
                inputs=inputs)


def slider_weights(rest: np.ndarray, shapes: np.ndarray, weights: np.ndarray) -> tuple:
    """The same vertices ``rest + sum_i weights_i shapes_i`` with every weight in 0..1 over the frames.

    Parameters
    ----------
    rest : ndarray of shape (n_vertices, 3)
    shapes : ndarray of shape (n_shapes, n_vertices, 3)
    weights : ndarray of shape (n_frames, n_shapes)

    Returns
    -------
    rest : ndarray of shape (n_vertices, 3)
        ``rest + sum_i lo_i shapes_i``.
    shapes : ndarray of shape (n_shapes, n_vertices, 3)
        ``shapes_i (hi_i - lo_i)`` (unscaled for a weight that holds still).
    weights : ndarray of shape (n_frames, n_shapes)
        ``(weights_i - lo_i) / (hi_i - lo_i)``, 0 where ``hi_i == lo_i``.
    ranges : ndarray of shape (n_shapes, 2)
        ``(lo_i, hi_i)``, the range of each weight over the frames.
    """
    lo, hi = (weights.min(axis=0), weights.max(axis=0)) if len(weights) else np.zeros((2, weights.shape[1]))
    span = np.where(hi > lo, hi - lo, 1.0)
    return (rest + np.einsum("k,kvc->vc", lo, shapes), shapes * span[:, None, None], (weights - lo) / span,
            np.stack([lo, hi], axis=1))


def _define_mesh(stage, points, faces, normals, shapes, weights, shape_names, ranges) -> None:
    Gf, _, _, UsdGeom, UsdSkel, Vt = pxr()
    faces = np.asarray(faces, dtype=np.int32)
    counts = np.full(len(faces), faces.shape[1], dtype=np.int32)
    if shapes is not None:
        UsdSkel.Root.Define(stage, ROOT)  # the default prim becomes the SkelRoot the shapes need
    mesh = UsdGeom.Mesh.Define(stage, FACE)
    mesh.CreateFaceVertexCountsAttr(Vt.IntArray.FromNumpy(counts))
    mesh.CreateFaceVertexIndicesAttr(Vt.IntArray.FromNumpy(np.ascontiguousarray(faces.reshape(-1))))
    mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
    mesh.CreateDisplayColorPrimvar().Set(Vt.Vec3fArray([Gf.Vec3f(0.86, 0.70, 0.62)]))
    pts, ext = mesh.CreatePointsAttr(), mesh.CreateExtentAttr()
    if shapes is None:
        nrm = mesh.CreateNormalsAttr().GetPath()
        mesh.SetNormalsInterpolation(UsdGeom.Tokens.vertex)
        p32 = np.ascontiguousarray(points, dtype=np.float32)
        n32 = None if normals is None else np.ascontiguousarray(normals, dtype=np.float32)
        pts_path, ext_path = pts.GetPath(), ext.GetPath()
        with time_samples(stage) as put:
            for f in range(len(p32)):
                put(pts_path, f, Vt.Vec3fArray.FromNumpy(p32[f]))
                put(ext_path, f, _extent(p32[f]))
                if n32 is not None:
                    put(nrm, f, Vt.Vec3fArray.FromNumpy(n32[f]))
        return
    pts.Set(Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(points, dtype=np.float32)))
    reach = np.abs(shapes).max(axis=1).sum(axis=0) * np.abs(weights).max(initial=0.0)
    ext.Set(Vt.Vec3fArray([Gf.Vec3f(*map(float, points.min(0) - reach)), Gf.Vec3f(*map(float, points.max(0) + reach))]))
    names = list(shape_names) if shape_names is not None else [f"C{i + 1}" for i in range(len(shapes))]
    targets = []
    for name, offsets, (lo, hi) in zip(names, shapes, ranges):
        shape = UsdSkel.BlendShape.Define(stage, f"{FACE}/{name}")
        shape.CreateOffsetsAttr(Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(offsets, dtype=np.float32)))
        shape.GetPrim().SetCustomDataByKey(RANGE_KEY, Gf.Vec2d(float(lo), float(hi)))
        targets.append(shape.GetPath())
    skel = UsdSkel.Skeleton.Define(stage, f"{ROOT}/Skeleton")
    skel.CreateJointsAttr(Vt.TokenArray(["Head"]))
    skel.CreateBindTransformsAttr(Vt.Matrix4dArray([Gf.Matrix4d(1.0)]))
    skel.CreateRestTransformsAttr(Vt.Matrix4dArray([Gf.Matrix4d(1.0)]))
    anim = UsdSkel.Animation.Define(stage, f"{ROOT}/Skeleton/Animation")
    anim.CreateJointsAttr(Vt.TokenArray(["Head"]))
    anim.CreateTranslationsAttr(Vt.Vec3fArray([Gf.Vec3f(0, 0, 0)]))
    anim.CreateRotationsAttr(Vt.QuatfArray([Gf.Quatf(1, 0, 0, 0)]))
    anim.CreateScalesAttr(Vt.Vec3hArray([Gf.Vec3h(1, 1, 1)]))
    anim.CreateBlendShapesAttr(Vt.TokenArray(names))
    w_path = anim.CreateBlendShapeWeightsAttr().GetPath()
    w32 = np.ascontiguousarray(weights, dtype=np.float32)
    with time_samples(stage) as put:
        for f in range(len(w32)):
            put(w_path, f, Vt.FloatArray.FromNumpy(w32[f]))
    UsdSkel.BindingAPI.Apply(skel.GetPrim()).CreateAnimationSourceRel().SetTargets([anim.GetPath()])
    binding = UsdSkel.BindingAPI.Apply(mesh.GetPrim())
    binding.CreateSkeletonRel().SetTargets([skel.GetPath()])
    binding.CreateBlendShapesAttr(Vt.TokenArray(names))
    binding.CreateBlendShapeTargetsRel().SetTargets(targets)
    binding.CreateJointIndicesPrimvar(True, 1).Set(Vt.IntArray([0]))
    binding.CreateJointWeightsPrimvar(True, 1).Set(Vt.FloatArray([1.0]))
    binding.CreateGeomBindTransformAttr(Gf.Matrix4d(1.0))


def _extent(p: np.ndarray):
    from pxr import Gf, Vt
    return Vt.Vec3fArray([Gf.Vec3f(*map(float, p.min(0))), Gf.Vec3f(*map(float, p.max(0)))])


def read_mesh(stage, prim, path: str) -> PointMotion:
    """A mesh's vertices per frame (its points' time samples, or its rest points plus its blend shapes
    at their animated weights) as markers, one point per vertex."""
    _, _, _, UsdGeom, UsdSkel, _ = pxr()
    binding = UsdSkel.BindingAPI(prim)
    shapes_attr = binding.GetBlendShapesAttr()
    if not (shapes_attr and shapes_attr.HasValue()):
        from rtedit.io.usd_points import read_points
        return read_points(stage, prim, path)
    rest = np.array(UsdGeom.Mesh(prim).GetPointsAttr().Get(), dtype=np.float64)
    names = list(shapes_attr.Get())
    targets = binding.GetBlendShapeTargetsRel().GetTargets()
    offsets = np.zeros((len(names), len(rest), 3))
    for k, target in enumerate(targets[:len(names)]):
        shape = UsdSkel.BlendShape(stage.GetPrimAtPath(target))
        idx = shape.GetPointIndicesAttr().Get()
        values = np.array(shape.GetOffsetsAttr().Get(), dtype=np.float64)
        if idx:
            offsets[k, np.array(idx)] = values
        else:
            offsets[k] = values
    skel_targets = binding.GetSkeletonRel().GetTargets()
    if not skel_targets:
        raise FileFormatError(f"{prim.GetPath()} has blend shapes but no skeleton animating them", path)
    query = UsdSkel.Cache().GetSkelQuery(UsdSkel.Skeleton(stage.GetPrimAtPath(skel_targets[0])))
    anim = UsdSkel.Animation(query.GetAnimQuery().GetPrim()) if query.GetAnimQuery() else None
    if anim is None:
        raise FileFormatError(f"{prim.GetPath()}: the skeleton of its blend shapes has no animation", path)
    anim_names = list(anim.GetBlendShapesAttr().Get() or [])
    w_attr = anim.GetBlendShapeWeightsAttr()
    times = list(w_attr.GetTimeSamples()) or [stage.GetStartTimeCode()]
    column = [anim_names.index(n) if n in anim_names else -1 for n in names]
    weights = np.zeros((len(times), len(names)))
    for f, t in enumerate(times):
        w = np.array(w_attr.Get(t), dtype=np.float64)
        weights[f] = [w[c] if 0 <= c < len(w) else 0.0 for c in column]
    vertices = rest + np.einsum("fk,kvc->fvc", weights, offsets)
    vertices = np.stack([transformed(v, to_rtedit(stage, prim, t)) for v, t in zip(vertices, times)])
    if not np.isfinite(vertices).all():
        raise FileFormatError(f"{prim.GetPath()}: its blend shapes give vertices that are not finite", path)
    return PointMotion(vertices, stage_rate(stage, times), None, {}, units_from_meters(stage_meters(stage)), "markers")
