"""Results as USD scenes: faces as the mesh the renderer draws, and component motions side by side.

- Markers that drive a face rtedit knows (its marker layout, OpenFace's 68
  landmarks: :func:`rtedit.render.face_views.rig_for`) are written as that
  face, a ``UsdGeomMesh`` with the topology once and points and normals per
  frame (the closed head the editor draws, :func:`rtedit.render.face_mesh.face_geometry`),
  with the markers beside it as ``UsdGeomPoints`` (what rtedit reads back);
  other data go to :func:`rtedit.io.save`.
- ``--components`` on a face model: the mesh ``C`` (the mean) with one
  ``UsdSkelBlendShape`` per component, its per-vertex basis ``G_i = W (P A)_i``
  (:func:`rtedit.render.face_mesh.face_basis`), weighted by ``u_i(t)`` on every
  frame, rescaled so that every weight runs over 0..1 (:func:`rtedit.io.usd_mesh.slider_weights`):
  shape keys in Blender.
- ``--components`` on any other model: Eq. 3 / 8 (``E{x} + P A u`` masked to
  the component, or to a merged group), from the sources after the edits,
  written beside the result by :func:`rtedit.io.usd_files.save_usd_side_by_side`
  as ``/Root/Result``, ``/Root/C1``, ``/Root/C2``... (a merged group
  ``/Root/C1_3``): the component grid as a scene another tool can open.

The face geometry used here (:mod:`rtedit.render.face_mesh`, :mod:`rtedit.render.face_views`)
is numpy only (no GL); the command line (``-o x.usd``, ``--components``) and the editor's Export
both write through this module.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rtedit.errors import RteditError
from rtedit.io import USD


def save_result(result, path, *, rig=None, force: bool = False, inputs: tuple = ()) -> None:
    """:func:`rtedit.io.save`, except that markers of a face go to USD as that face's mesh: ``rig``'s
    (a :class:`~rtedit.face.rig.FaceRig`), else the rig the markers' names say."""
    from rtedit.io import save
    if Path(path).suffix.lower() not in USD:
        rig = None
    elif rig is None:
        rig = _face_rig(result)
    if rig is None:
        save(result, path, force=force, inputs=inputs)
        return
    from rtedit.io.usd_mesh import write_mesh_usd
    from rtedit.render.face_mesh import face_geometry
    geometry = face_geometry(rig)
    vertices = geometry.extend(rig.deform(result))
    write_mesh_usd(path, vertices, geometry.triangles, fps=result.fps, units=result.units,
                   normals=np.stack([geometry.normals(v) for v in vertices]), markers=result, force=force,
                   inputs=inputs)


def save_model_scene(model, path, *, components: bool, force: bool = False, inputs: tuple = ()) -> None:
    """A model as a USD scene: its reconstruction (:func:`save_result`), with ``components`` every
    component beside it (:func:`write_components`)."""
    result = model.data_.decode(model.reconstruction())
    if components:
        write_components(result, model, model.sources_, [[i] for i in range(model.n_components_)], path,
                         force=force, inputs=inputs)
    else:
        save_result(result, path, force=force, inputs=inputs)


def _face_rig(data):
    """The face rig markers drive, or ``None`` (not markers, or markers of no face rtedit has)."""
    from rtedit.motion.point_motion import PointMotion
    from rtedit.render.face_views import rig_for
    if not isinstance(data, PointMotion) or data.kind != "markers":
        return None
    try:
        return rig_for(data.names, data.n_points)
    except RteditError:  # MediaPipe's landmarks: its face is not shipped
        return None


def write_components(result, model, sources, groups, path, *, force: bool = False, inputs: tuple = ()) -> None:
    """The result and every component (group) motion of ``model`` at ``sources`` side by side; for a
    face model, its mean face with the components as blend shapes weighted by ``sources``.

    Parameters
    ----------
    sources : ndarray of shape (n_frames, k)
        The component values (after the edits).
    groups : list of list of int
        0-based components shown together (merges); one prim each.
    """
    from rtedit.io.usd_files import save_usd_side_by_side
    rig = _face_rig(model.data_.reference) if model.data_.representation == "markers" else None
    if rig is not None:
        _write_blend_shapes(model, sources, rig, path, force=force, inputs=inputs)
        return
    motions = [model.data_.decode(model.component_matrix(g, sources)) for g in groups]
    names = ["Result"] + ["C" + "_".join(str(i + 1) for i in g) for g in groups]
    save_usd_side_by_side([result, *motions], path, names=names, force=force, inputs=inputs)


def _write_blend_shapes(model, sources, rig, path, *, force: bool, inputs: tuple) -> None:
    from rtedit.io.usd_mesh import write_mesh_usd
    from rtedit.render.face_mesh import face_basis, face_geometry
    geometry, mean, basis = face_basis(model, rig, face_geometry(rig))
    ref = model.data_.reference
    write_mesh_usd(path, mean, geometry.triangles, fps=ref.fps, units=ref.units,
                   shapes=np.moveaxis(basis, -1, 0), weights=sources,
                   shape_names=[f"C{i + 1}" for i in range(model.n_components_)], force=force, inputs=inputs)
