"""Ready-made face views: one face, faces side by side (the paper's Fig. 5 and 6), the grid of component faces.

Faces are framed on their markers (the face, not the back of the head or
the neck), from a little to the side (:data:`FACE_CAMERA`), with no ground.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from rtedit.render.compose import View, frame_view
from rtedit.render.face_layer import FaceMarkerTrack, FaceModelTrack

FACE_CAMERA = {"preset": "front", "yaw": 22.0, "pitch": 4.0}
FACE_FILL = 0.78  # of the view's height: the markers (forehead to chin)
CELL_ASPECT = 0.9  # a face's cell, width over height, as near as the image allows


def face_cells(n: int, size: tuple[int, int]) -> list[tuple[int, int, int, int]]:
    """Cells for ``n`` faces, row by row: the column count whose cells come nearest :data:`CELL_ASPECT`."""
    width, height = size
    best = min(range(1, n + 1), key=lambda c: abs(np.log((width / c) / (height / -(-n // c)) / CELL_ASPECT)))
    rows = -(-n // best)
    w, h = width // best, height // rows
    return [((i % best) * w, (i // best) * h, w, h) for i in range(n)]


def face_titles(model, members) -> list[str]:
    """Short titles for face cells: ``2: 31 %``, ``2+3: 40 %``, with ``style`` on joined takes' style components."""
    from rtedit.render.views import group_name
    fd = model.data_
    style = ()
    if len(fd.frame_ranges) >= 2:
        from rtedit.decompose.style_scores import auto_components, style_scores
        style = auto_components(style_scores(model.sources_, fd.frame_ranges))
    return [f"{group_name(m)}: {100 * model.explained_variance_[m].sum():.0f} %"
            + (" style" if any(i in style for i in m) else "") for m in members]


def face_camera(tracks, size, camera: dict | None):
    """The faces' framing: :data:`FACE_CAMERA` unless a preset is asked for, the asked angles and zoom on top."""
    camera = dict(camera or {})
    settings = {} if "preset" in camera else dict(FACE_CAMERA)
    settings.update(camera)
    return frame_view(tracks, size, fill=FACE_FILL, follow=False, **settings)


def face_view(ctx, model, size: tuple[int, int], *, rig=None, take: int | None = None, camera: dict | None = None,
              weights=None, offsets=None, sources=None, head: bool = True, gpu: bool = True, label: str = "",
              markers: bool = False, heat: int | None = None) -> list[View]:
    """One face: a marker model on a rig (default the built-in face), one take's rows or all.

    ``heat``: paint this component's influence (``|G_i|``) on it; ``markers``: show the markers.
    """
    track = FaceModelTrack(ctx, model, rig, take=take, weights=weights, offsets=offsets, sources=sources, head=head,
                           gpu=gpu, label=label)
    track.layer.show_markers = markers
    if heat is not None:
        track.show_influence(heat)
    return [View([track], face_camera([track], size, camera), (0, 0) + tuple(size), follow=False, ground=False)]


def faces_side_by_side(ctx, tracks: list, size: tuple[int, int], *, titles=None, camera: dict | None = None) -> list[View]:
    """Face tracks in cells of their own, left to right, through one shared framing (Fig. 5 and 6)."""
    cells = face_cells(len(tracks), size)
    cam = face_camera(tracks[:1], cells[0][2:], camera)
    titles = list(titles or [""] * len(tracks))
    return [View([tr], cam, cell, title=title, follow=False, ground=False)
            for tr, cell, title in zip(tracks, cells, titles)]


def face_grid(ctx, model, size: tuple[int, int], *, rig=None, take: int | None = None, camera: dict | None = None,
              weights=None, offsets=None, sources=None, groups=None, heat: bool = False,
              head: bool = False) -> list[View]:
    """One face per component (``C + G_i u_i(t)``, merged groups as one), the reconstruction last.

    With ``heat`` each component's face carries its own influence map.
    The head is held still by default, so the faces compare at a glance.
    """
    members = groups.components if groups is not None else [[i] for i in range(model.n_components_)]
    common = {"take": take, "weights": weights, "offsets": offsets, "sources": sources, "head": head}
    tracks = [FaceModelTrack(ctx, model, rig, components=m, **common) for m in members]
    tracks.append(FaceModelTrack(ctx, model, rig, color=None, **common))
    if heat:
        for tr, m in zip(tracks, members):
            tr.layer.set_heat(sum(tr.influence(i) for i in m) / len(m))
    titles = face_titles(model, members) + ["all"]
    return faces_side_by_side(ctx, tracks, size, titles=titles, camera=camera)


def marker_face_view(ctx, items: list, rig, size: tuple[int, int], *, labels=None, camera: dict | None = None,
                     markers: bool = False, gpu: bool = True, up: str = "y") -> list[View]:
    """Marker takes (files) drawn as faces on ``rig``, each in a cell of its own."""
    labels = labels or [""] * len(items)
    tracks = [FaceMarkerTrack(ctx, points, rig, gpu=gpu, up=up) for points in items]
    for tr in tracks:
        tr.layer.show_markers = markers
    return faces_side_by_side(ctx, tracks, size, titles=[str(l) for l in labels], camera=camera)


# --------------------------------------------------------------------------- which face for which markers

def rig_for(names, n_points: int, *, mesh=None, marker_map=None, rest=None):
    """The face rig that marker data drive, or ``None`` when the markers are not a face this knows.

    - ``mesh`` (an OBJ) with ``marker_map`` (JSON, marker name -> vertex):
      that mesh and map (:meth:`FaceRig.from_obj`);
    - ``mesh`` with 468 markers and 468 vertices: MediaPipe's canonical
      face, cut open at mouth and eyes (:meth:`FaceRig.mediapipe`);
    - ``mesh`` alone: the markers' ``rest`` positions (a frame) snapped onto it;
    - no mesh: rtedit's layout by name (all 109: the built-in rig; some
      of them: the built-in face with those), the 68 OpenFace landmarks
      (:meth:`FaceRig.landmarks68`).

    Raises
    ------
    RteditError
        ``marker_map`` without ``mesh``; 468 landmarks without a mesh
        (MediaPipe's face is not shipped).
    """
    from rtedit.errors import RteditError
    from rtedit.face.rig import MEDIAPIPE_LANDMARKS, FaceRig
    names = tuple(str(n) for n in names)
    if mesh is not None:
        if marker_map is not None:
            return FaceRig.from_obj(mesh, marker_map)
        if n_points == MEDIAPIPE_LANDMARKS:
            from rtedit.io.obj import read_obj
            if read_obj(mesh).n_vertices == MEDIAPIPE_LANDMARKS:
                return FaceRig.mediapipe(mesh)
        if rest is None:
            raise RteditError("--mesh without --markers needs marker positions to snap onto the mesh")
        return FaceRig.from_obj(mesh, rest_markers=np.asarray(rest, dtype=np.float64))
    if marker_map is not None:
        raise RteditError("--markers (a marker map) names vertices of a mesh: give the mesh with --mesh")
    from rtedit.face.layout import default_layout
    from rtedit.io.openface import LANDMARK_NAMES
    layout = default_layout()
    if names and set(names) <= set(layout.names):
        if set(names) == set(layout.names):
            return FaceRig.default()
        return _layout_subset_rig(tuple(n for n in layout.names if n in set(names)))
    if set(names) >= set(LANDMARK_NAMES):
        return FaceRig.landmarks68()
    if n_points == MEDIAPIPE_LANDMARKS:
        raise RteditError(f"{MEDIAPIPE_LANDMARKS} markers are MediaPipe's face landmarks: give its canonical face "
                          "with --mesh mediapipe_canonical_face.obj (or --markers-only to draw the points)")
    return None


@lru_cache(maxsize=2)
def _layout_subset_rig(names: tuple):
    from rtedit.face.ict import load_default_face
    from rtedit.face.layout import default_layout
    from rtedit.face.rig import FaceRig
    face, layout = load_default_face(), default_layout()
    return FaceRig(face.vertices, face.quads, [int(layout.vertices[layout.names.index(n)]) for n in names],
                   marker_names=names)


RETARGET_SCALE = 0.05  # a take off the rig's scale by more than this share is retargeted
RETARGET_RMS = 0.02    # or whose first frame, rigidly aligned, is off the rest markers by this share of the face


def on_rig(points, rig) -> tuple:
    """(the markers as the rig reads them, whether they were retargeted).

    Markers recorded on the rig's face, in its unit, are used as they are
    (head motion and all); markers from another face or in another unit or
    pose (their first frame, aligned by a similarity, is off the rig's
    scale by more than :data:`RETARGET_SCALE` or off its rest markers by
    more than :data:`RETARGET_RMS` of the face) go through
    :meth:`FaceRig.retarget`, the first frame taken as the neutral face.
    """
    from dataclasses import replace

    from rtedit.decompose.features import fill_gaps
    from rtedit.face.rbf import similarity_procrustes
    x = fill_gaps(rig._reorder(points))
    rest = rig.rest_markers
    scale = similarity_procrustes(x[0], rest)[0]
    rigid = similarity_procrustes(x[0], rest, scaling=False)
    aligned = x[0] @ rigid[1].T + rigid[2]
    size = float(np.ptp(rig.vertices, axis=0).max())
    rms = float(np.sqrt(np.mean(np.sum((aligned - rest) ** 2, axis=1))))
    if abs(scale - 1.0) <= RETARGET_SCALE and rms <= RETARGET_RMS * size:
        return replace(points, positions=x, names=rig.marker_names, regions={}), False
    return replace(points, positions=rig.retarget(x), names=rig.marker_names, regions={}), True

