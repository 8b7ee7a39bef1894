"""USD files: what :func:`rtedit.io.save` and :func:`rtedit.io.load` do with ``.usd``, ``.usda``, ``.usdc``.

One stage per file (:mod:`rtedit.io.usd_stage`): a skeletal motion is a
figure at ``/Root/Figure`` (:mod:`rtedit.io.usd_skeleton`), point data a
``Points`` prim at ``/Root/Particles`` or ``/Root/Markers``
(:mod:`rtedit.io.usd_points`), motions side by side (a model's components)
figures ``/Root/C1``, ``/Root/C2``... Reading takes the first skeleton of
the stage, else its first ``Points``, else its first animated mesh
(:mod:`rtedit.io.usd_mesh`).
"""

from __future__ import annotations

import numpy as np

from rtedit.errors import FileFormatError, MotionError
from rtedit.io.usd_stage import ROOT, open_stage, pxr, reading, stage_units, write_stage
from rtedit.motion.kinematics import body_height, forward_kinematics, positions
from rtedit.motion.motion import Motion

FIGURE = f"{ROOT}/Figure"
SPACING = 0.8  # of the body height between figures side by side


def save_usd(obj, path, *, force: bool = False, inputs: tuple = ()) -> None:
    """Write a Motion (UsdSkel figure) or PointMotion (``Points``) as a USD stage."""
    from rtedit.io.usd_points import define_points
    if isinstance(obj, Motion):
        h = figure_height(obj)
        write_stage(path, lambda stage, root: _figure(stage, FIGURE, obj, h), fps=obj.fps, n_frames=obj.n_frames,
                    meters_per_unit=stage_units(obj.units, h), force=force, inputs=inputs)
        return
    where = f"{ROOT}/{'Particles' if obj.kind == 'particles' else 'Markers'}"
    write_stage(path, lambda stage, root: define_points(stage, where, obj), fps=obj.fps, n_frames=obj.n_frames,
                meters_per_unit=stage_units(obj.units), force=force, inputs=inputs)


def save_usd_side_by_side(items: list, path, *, names=None, force: bool = False, inputs: tuple = ()) -> None:
    """Write motions (a result and its component motions) side by side on one stage.

    Each is its own prim ``/Root/<name>`` (default ``M1, M2, ...``): a
    skeletal motion a figure (a SkelRoot), point data a ``Points`` prim;
    they stand along X, :data:`SPACING` of the first one's size apart beyond
    the first one's range along X, so another tool shows the component grid
    as a scene.
    """
    from rtedit.io.usd_points import define_points
    Gf, _, _, UsdGeom, _, _ = pxr(path)
    from pxr import Tf
    if not items:
        raise MotionError("nothing to write")
    names = list(names) if names is not None else [f"M{i + 1}" for i in range(len(items))]
    first = items[0]
    skeletal = isinstance(first, Motion)
    if any(isinstance(m, Motion) != skeletal for m in items):
        raise MotionError("motions side by side must all be skeletal or all point data")
    if any(abs(m.fps - first.fps) > 1e-6 * first.fps for m in items):
        raise MotionError("motions side by side must share the frame rate")
    points = positions(first) if skeletal else first.positions
    size = figure_height(first) if skeletal else float(np.nanmax(np.nanmax(points, axis=(0, 1)) -
                                                                   np.nanmin(points, axis=(0, 1))))
    step = SPACING * size + float(np.nanmax(points[..., 0]) - np.nanmin(points[..., 0]))

    def fill(stage, root):
        for k, (m, name) in enumerate(zip(items, names)):
            where, offset = f"{ROOT}/{Tf.MakeValidIdentifier(name)}", (k * step, 0.0, 0.0)
            if skeletal:
                _figure(stage, where, m, figure_height(m), offset=offset)
            else:
                define_points(stage, where, m)
                UsdGeom.XformCommonAPI(stage.GetPrimAtPath(where)).SetTranslate(Gf.Vec3d(*offset))

    write_stage(path, fill, fps=first.fps, n_frames=max(m.n_frames for m in items),
                meters_per_unit=stage_units(first.units, size if skeletal else None), force=force, inputs=inputs)


def _figure(stage, path: str, motion: Motion, h: float, offset=(0.0, 0.0, 0.0)) -> None:
    from rtedit.io.usd_skeleton import define_figure
    define_figure(stage, path, motion, h, offset=offset)


def figure_height(motion: Motion, frames: int = 240) -> float:
    """The body height (:func:`~rtedit.motion.kinematics.body_height`) on at most ``frames`` frames spread
    over the motion: what sizes the capsules and guesses unknown units, without the kinematics of every
    frame of a long clip."""
    step = max(1, motion.n_frames // frames)
    return body_height(motion.skeleton, forward_kinematics(motion.skeleton, motion.rotations[::step],
                                                           motion.translations[::step])[1])


def load_usd(path: str):
    """A USD stage's first skeleton as a Motion, else its first point cloud or animated mesh as a PointMotion."""
    _, _, _, UsdGeom, _, _ = pxr(path)
    stage = open_stage(path)
    with reading(path):
        return _read(stage, path, UsdGeom)


def _read(stage, path: str, UsdGeom):
    from rtedit.io.usd_mesh import read_mesh
    from rtedit.io.usd_points import read_points
    from rtedit.io.usd_skeleton import read_skeleton
    try:
        motion = read_skeleton(stage, path)
        if motion is not None and not _only_drives_blend_shapes(motion):
            return motion
        prims = list(stage.Traverse())
        clouds = [p for p in prims if p.IsA(UsdGeom.Points)]
        points = next((p for p in clouds if _animated(p)), clouds[0] if clouds else None)
        if points is not None:
            return read_points(stage, points, path)
        mesh = next((p for p in prims if p.IsA(UsdGeom.Mesh) and _animated(p)), None)
        mesh = mesh or next((p for p in prims if p.IsA(UsdGeom.Mesh)), None)
        if mesh is not None:
            return read_mesh(stage, mesh, path)
    except MotionError as e:
        raise FileFormatError(str(e), path) from None
    raise FileFormatError("holds no skeleton, point cloud or mesh rtedit reads", path)


def _only_drives_blend_shapes(motion: Motion) -> bool:
    """A one-joint skeleton that holds still: the rig of a blend-shape mesh, not a motion."""
    return motion.skeleton.n_joints == 1 and np.ptp(motion.translations, axis=0).max(initial=0.0) == 0.0


def _animated(prim) -> bool:
    from pxr import UsdGeom
    return UsdGeom.PointBased(prim).GetPointsAttr().GetNumTimeSamples() > 1
