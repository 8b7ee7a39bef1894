"""Ready-made face views: one face, faces side by side (the paper's Fig. 5 and 6), the grid of component faces.

Faces are framed on their markers (the face, not the back of the head or
the neck), from a little to the side (:data:`FACE_CAMERA`), with no ground.
"""

from __future__ import annotations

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


def _camera(tracks, size, camera: dict | None):
    settings = dict(FACE_CAMERA)
    settings.update(camera or {})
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
    return [View([track], _camera([track], size, camera), (0, 0) + tuple(size), follow=False, ground=False)]


def faces_side_by_side(ctx, tracks: list, size: tuple[int, int], *, titles=None, camera: dict | None = None) -> list[View]:
    """Face tracks in cells of their own, left to right, through one shared framing (Fig. 5 and 6)."""
    cells = face_cells(len(tracks), size)
    cam = _camera(tracks[:1], cells[0][2:], camera)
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
    common = dict(take=take, weights=weights, offsets=offsets, sources=sources, head=head)
    tracks = [FaceModelTrack(ctx, model, rig, components=m, **common) for m in members]
    tracks.append(FaceModelTrack(ctx, model, rig, color=None, **common))
    if heat:
        for tr, m in zip(tracks, members):
            tr.layer.set_heat(sum(tr.influence(i) for i in m) / len(m))
    titles = face_titles(model, members) + ["all"]
    return faces_side_by_side(ctx, tracks, size, titles=titles, camera=camera)


def marker_face_view(ctx, items: list, rig, size: tuple[int, int], *, labels=None, camera: dict | None = None,
                     markers: bool = False, gpu: bool = True) -> list[View]:
    """Marker takes (files) drawn as faces on ``rig``, each in a cell of its own."""
    labels = labels or [""] * len(items)
    tracks = [FaceMarkerTrack(ctx, points, rig, label="", gpu=gpu) for points in items]
    for tr in tracks:
        tr.layer.show_markers = markers
    return faces_side_by_side(ctx, tracks, size, titles=[str(l) for l in labels], camera=camera)

