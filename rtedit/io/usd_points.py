"""Point data as ``UsdGeomPoints``: particles (ids, widths, temperature, colour) and markers.

A frame's time sample holds the points that exist in it, as a PLY frame
does (:mod:`rtedit.io.ply_files`): particles alive then, markers that are
not gaps, each with its ``ids`` entry, so a point cache importer sees the
count change where particles are born and die. ``ids`` are sampled only on
the frames where the set of points changes (USD holds an array's last
sample until the next). Every per-point attribute
(``temperature``, ``age``) is a ``vertex`` primvar of the same name;
``displayColor`` is the renderer's temperature ramp
(:mod:`rtedit.motion.temperature_ramp`) over the whole sequence's range, as
an indexed primvar: the ramp's table of :data:`RAMP_SIZE` colours once and
per point, per frame, the entry nearest its temperature (the renderer looks
the same table up as a texture); ``widths`` a constant :data:`WIDTH` of the
data's size.

Read back, the ids seen in any frame are the points, in the order of their
first appearance; a point's frames without it are filled as the particles
issue says (:func:`rtedit.motion.point_motion.fill_absent`).
"""

from __future__ import annotations

import json

import numpy as np

from rtedit.errors import FileFormatError
from rtedit.io.usd_stage import pxr, stage_meters, stage_rate, time_samples, to_rtedit, transformed, units_from_meters
from rtedit.motion.point_motion import PointMotion, fill_absent_in_place
from rtedit.motion.temperature_ramp import ramp_position, ramp_table, temperature_range

WIDTH = 0.004  # of the data's size (the largest extent over the sequence)
RAMP_SIZE = 256  # entries of the colour table, as many as the renderer's ramp texture
NAMES_ATTR, REGIONS_ATTR, KIND_ATTR = "rtedit:names", "rtedit:regions", "rtedit:kind"


def define_points(stage, path: str, points: PointMotion) -> None:
    """A ``Points`` prim at ``path`` with one time sample per frame."""
    Gf, Sdf, _, UsdGeom, _, Vt = pxr()
    prim = UsdGeom.Points.Define(stage, path)
    positions = points.positions
    finite = bool(np.isfinite(positions).all())
    present = points.alive_mask if finite else points.alive_mask & np.isfinite(positions).all(axis=-1)
    every = bool(present.all())
    whole = present.all(axis=1)  # frames in which every point is written: no selection to make
    # per frame the bounds of every point: the absent ones sit where they were born or died (fill_absent),
    # inside the cloud's range, so these bound the living ones
    lo, hi = _bounds(positions, finite)
    size = float(np.max(hi.max(axis=0) - lo.min(axis=0), initial=0.0)) or 1.0
    half = 0.5 * WIDTH * size
    ids_all = np.asarray(points.ids, dtype=np.int64)
    temperature = points.attributes.get("temperature")
    ramp = temperature_range(temperature, None if every else present) if temperature is not None else None
    pts_attr, ids_attr, widths_attr = prim.CreatePointsAttr(), prim.CreateIdsAttr(), prim.CreateWidthsAttr()
    prim.SetWidthsInterpolation(UsdGeom.Tokens.constant)
    widths_attr.Set(Vt.FloatArray([float(WIDTH * size)]))
    api = UsdGeom.PrimvarsAPI(prim)
    primvars = {name: api.CreatePrimvar(name, Sdf.ValueTypeNames.FloatArray, UsdGeom.Tokens.vertex)
                for name in points.attributes}
    colour_var = None
    if ramp is not None:  # indexed: the ramp's table once, per point its entry
        colour_var = prim.CreateDisplayColorPrimvar(UsdGeom.Tokens.vertex)
        colour_var.Set(Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(ramp_table(RAMP_SIZE)[:, :3])))
    pos32 = positions.astype(np.float32)
    extent_attr = prim.CreateExtentAttr()
    colour_index = colour_var.CreateIndicesAttr() if colour_var is not None else None
    values = {var.GetAttr().GetPath(): np.asarray(points.attributes[name]) for name, var in primvars.items()}
    pts_path, ids_path, extent_path = pts_attr.GetPath(), ids_attr.GetPath(), extent_attr.GetPath()
    colour_path = colour_index.GetPath() if colour_index is not None else None
    with time_samples(stage) as put:
        for f in range(points.n_frames):
            keep = slice(None) if whole[f] else present[f]
            put(pts_path, f, Vt.Vec3fArray.FromNumpy(pos32[f][keep]))
            if f == 0 or not np.array_equal(present[f], present[f - 1]):  # else the last sample holds
                put(ids_path, f, Vt.Int64Array.FromNumpy(ids_all[keep]))
            for attribute, value in values.items():
                put(attribute, f, Vt.FloatArray.FromNumpy(np.ascontiguousarray(value[f][keep])))
            if colour_path is not None:
                entry = ramp_position(temperature[f][keep], hot=ramp[1], cold=ramp[0]) * (RAMP_SIZE - 1) + 0.5
                put(colour_path, f, Vt.IntArray.FromNumpy(entry.astype(np.int32)))
            box = (lo[f] - half, hi[f] + half)
            put(extent_path, f, Vt.Vec3fArray([Gf.Vec3f(*map(float, corner)) for corner in box]))
    raw = prim.GetPrim()
    raw.CreateAttribute(KIND_ATTR, Sdf.ValueTypeNames.String, custom=True).Set(points.kind)
    if points.kind == "markers":
        raw.CreateAttribute(NAMES_ATTR, Sdf.ValueTypeNames.StringArray, custom=True).Set(list(points.names))
        regions = json.dumps({k: list(v) for k, v in points.regions.items()})
        raw.CreateAttribute(REGIONS_ATTR, Sdf.ValueTypeNames.String, custom=True).Set(regions)


def _bounds(positions: np.ndarray, finite: bool) -> tuple:
    """Per frame the lowest and highest coordinate, each of shape (n_frames, 3), gaps left out (one
    axis at a time: a reduction over the points of a (frames, points, 3) array is several times slower)."""
    lo, hi = (np.min, np.max) if finite else (np.nanmin, np.nanmax)
    return tuple(np.nan_to_num(np.stack([fn(positions[:, :, c], axis=1) for c in range(3)], axis=-1))
                 for fn in (lo, hi))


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
        if len(np.unique(ids)) != len(ids):
            raise FileFormatError(f"{prim.GetPath()} at time {t:g}: an id is given to two points (ids name one "
                                  "particle each)", path)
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
    fps, units = stage_rate(stage, times), units_from_meters(stage_meters(stage))
    if kind == "markers":
        return PointMotion(positions, fps, names, regions, units, "markers")
    broken = alive & ~np.isfinite(positions).all(axis=-1)
    if broken.any():
        f, k = (int(i[0]) for i in np.nonzero(broken))
        raise FileFormatError(f"{prim.GetPath()} at time {times[f]:g}: point {int(order[k])} is not finite", path)
    fill_absent_in_place([positions, *[a[..., None] for a in attributes.values()]], alive)
    return PointMotion(positions, fps, None, {}, units, "particles",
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
