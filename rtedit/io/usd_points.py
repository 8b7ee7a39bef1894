"""Point data as ``UsdGeomPoints``: particles (ids, widths, temperature, colour) and markers.

A frame's time sample holds the points that exist in it, as a PLY frame
does (:mod:`rtedit.io.ply_files`): particles alive then, markers that are
not gaps, each with its ``ids`` entry, so a point cache importer sees the
count change where particles are born and die. Every per-point attribute
(``temperature``, ``age``) is a ``vertex`` primvar of the same name;
``displayColor`` is the renderer's temperature ramp
(:mod:`rtedit.motion.temperature_ramp`) over the whole sequence's range,
``widths`` a constant :data:`WIDTH` of the data's size.

Read back, the ids seen in any frame are the points, in the order of their
first appearance; a point's frames without it are filled as the particles
issue says (:func:`rtedit.motion.point_motion.fill_absent`).
"""

from __future__ import annotations

import json

import numpy as np

from rtedit.errors import FileFormatError
from rtedit.io.usd_stage import pxr, stage_meters, stage_rate, to_rtedit, transformed, units_from_meters
from rtedit.motion.point_motion import PointMotion, fill_absent_in_place
from rtedit.motion.temperature_ramp import temperature_colours, temperature_range

WIDTH = 0.004  # of the data's size (the largest extent over the sequence)
NAMES_ATTR, REGIONS_ATTR, KIND_ATTR = "rtedit:names", "rtedit:regions", "rtedit:kind"


def define_points(stage, path: str, points: PointMotion) -> None:
    """A ``Points`` prim at ``path`` with one time sample per frame."""
    Gf, Sdf, _, UsdGeom, _, Vt = pxr()
    prim = UsdGeom.Points.Define(stage, path)
    present = points.alive_mask & np.isfinite(points.positions).all(axis=-1)
    pos = np.asarray(points.positions, dtype=np.float32)
    size = _size(points.positions, present)
    every = bool(present.all())
    ids_all = np.asarray(points.ids, dtype=np.int64)
    colours = None
    if "temperature" in points.attributes:
        cold, hot = temperature_range(points.attributes["temperature"], present)
        colours = temperature_colours(points.attributes["temperature"], hot=hot, cold=cold)[..., :3]
        colours = np.ascontiguousarray(colours, dtype=np.float32)
    pts_attr, ids_attr, widths_attr = prim.CreatePointsAttr(), prim.CreateIdsAttr(), prim.CreateWidthsAttr()
    prim.SetWidthsInterpolation(UsdGeom.Tokens.constant)
    widths_attr.Set(Vt.FloatArray([float(WIDTH * size)]))
    api = UsdGeom.PrimvarsAPI(prim)
    primvars = {name: api.CreatePrimvar(name, Sdf.ValueTypeNames.FloatArray, UsdGeom.Tokens.vertex)
                for name in points.attributes}
    colour_var = prim.CreateDisplayColorPrimvar(UsdGeom.Tokens.vertex) if colours is not None else None
    extent_attr = prim.CreateExtentAttr()
    for f in range(points.n_frames):
        keep = slice(None) if every else present[f]
        p = np.ascontiguousarray(pos[f][keep])
        pts_attr.Set(Vt.Vec3fArray.FromNumpy(p), f)
        ids_attr.Set(Vt.Int64Array.FromNumpy(ids_all[keep]), f)
        for name, var in primvars.items():
            var.Set(Vt.FloatArray.FromNumpy(np.ascontiguousarray(points.attributes[name][f][keep])), f)
        if colour_var is not None:
            colour_var.Set(Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(colours[f][keep])), f)
        lo, hi = (p.min(0), p.max(0)) if len(p) else (np.zeros(3), np.zeros(3))
        half = 0.5 * WIDTH * size
        extent_attr.Set(Vt.Vec3fArray([Gf.Vec3f(*map(float, lo - half)), Gf.Vec3f(*map(float, hi + half))]), f)
    raw = prim.GetPrim()
    raw.CreateAttribute(KIND_ATTR, Sdf.ValueTypeNames.String, custom=True).Set(points.kind)
    if points.kind == "markers":
        raw.CreateAttribute(NAMES_ATTR, Sdf.ValueTypeNames.StringArray, custom=True).Set(list(points.names))
        regions = json.dumps({k: list(v) for k, v in points.regions.items()})
        raw.CreateAttribute(REGIONS_ATTR, Sdf.ValueTypeNames.String, custom=True).Set(regions)


def _size(positions: np.ndarray, present: np.ndarray) -> float:
    p = np.asarray(positions)[present]
    return float(np.ptp(p, axis=0).max()) if len(p) else 1.0


def read_points(stage, prim, path: str) -> PointMotion:
    """A ``Points`` prim (or any point-based prim: a mesh cache) as a PointMotion over its time samples."""
    _, _, _, UsdGeom, _, _ = pxr()
    geom = UsdGeom.PointBased(prim)
    pts_attr = geom.GetPointsAttr()
    times = list(pts_attr.GetTimeSamples()) or [stage.GetStartTimeCode()]
    ids_attr = UsdGeom.Points(prim).GetIdsAttr() if prim.IsA(UsdGeom.Points) else None
    has_ids = bool(ids_attr) and ids_attr.HasValue()
    frames, frame_ids = [], []
    for t in times:
        value = pts_attr.Get(t)
        p = np.zeros((0, 3)) if value is None else np.array(value, dtype=np.float64).reshape(-1, 3)
        p = transformed(p, to_rtedit(stage, prim, t))
        ids = np.array(ids_attr.Get(t), dtype=np.int64) if has_ids else np.arange(len(p))
        if len(ids) != len(p):
            raise FileFormatError(f"{prim.GetPath()} at time {t:g}: {len(p)} points but {len(ids)} ids", path)
        frames.append(p)
        frame_ids.append(ids)
    order = _first_seen(frame_ids)
    column = {int(i): k for k, i in enumerate(order)}
    n_frames, n_points = len(times), len(order)
    positions = np.full((n_frames, n_points, 3), np.nan)
    alive = np.zeros((n_frames, n_points), dtype=bool)
    cols = [np.array([column[int(i)] for i in ids], dtype=int) for ids in frame_ids]
    for f, (p, c) in enumerate(zip(frames, cols)):
        positions[f, c] = p
        alive[f, c] = True
    attributes = {}
    for var in UsdGeom.PrimvarsAPI(prim).GetPrimvars():
        name = var.GetPrimvarName()
        if name == "displayColor" or var.GetInterpolation() not in (UsdGeom.Tokens.vertex, UsdGeom.Tokens.varying):
            continue
        values = np.zeros((n_frames, n_points))
        ok = True
        for f, t in enumerate(times):
            v = var.Get(t)
            v = None if v is None else np.array(v, dtype=np.float64)
            if v is None or v.shape != (len(cols[f]),):
                ok = False
                break
            values[f, cols[f]] = v
        if ok:
            attributes[str(name)] = values
    raw_kind = prim.GetAttribute(KIND_ATTR)
    changing = len({len(p) for p in frames}) > 1  # a point cache whose count changes: particles born and dying
    kind = raw_kind.Get() if raw_kind and raw_kind.HasValue() else ("particles" if has_ids or changing else "markers")
    names, regions = _names(prim, n_points)
    if kind == "markers":
        return PointMotion(positions, stage_rate(stage), names, regions, units_from_meters(stage_meters(stage)),
                           "markers")
    fill_absent_in_place([positions, *[a[..., None] for a in attributes.values()]], alive)
    return PointMotion(positions, stage_rate(stage), None, {}, units_from_meters(stage_meters(stage)), "particles",
                       attributes=attributes, ids=order, alive=alive)


def _first_seen(frame_ids: list) -> np.ndarray:
    """Every id that occurs, in the order of its first appearance."""
    if not frame_ids:
        return np.zeros(0, dtype=np.int64)
    flat = np.concatenate(frame_ids)
    _, first = np.unique(flat, return_index=True)
    return flat[np.sort(first)]


def _names(prim, n_points: int) -> tuple:
    names_attr, regions_attr = prim.GetAttribute(NAMES_ATTR), prim.GetAttribute(REGIONS_ATTR)
    names = tuple(names_attr.Get()) if names_attr and names_attr.HasValue() else None
    if names is not None and len(names) != n_points:
        names = None
    regions = json.loads(regions_attr.Get()) if names and regions_attr and regions_attr.HasValue() else {}
    return names, regions
