"""Ready-made views: motions side by side, and the component grid (Fig. 4)."""

from __future__ import annotations

import numpy as np

from rtedit.motion.motion import Motion
from rtedit.render.camera import Camera, fit
from rtedit.render.compose import View, arrange_in_lanes, camera_angles, frame_view, grid_viewports
from rtedit.render.layers import PALETTE
from rtedit.render.particle_tracks import ParticleModelTrack, ParticlePointsTrack, is_particle_model
from rtedit.render.tracks import ModelTrack, MotionTrack, PointsTrack

COLOURS = [PALETTE["base"], PALETTE["style"], PALETTE["result"], PALETTE["interpolated"]]
GRID_PARTICLES = 8000  # particles a cell of the component grid draws at most (thumbnails)


def track_for(ctx, data, *, label: str = "", color=None, up: str = "y"):
    """A CPU-path track for a Motion or PointMotion (particles as sprites)."""
    if isinstance(data, Motion):
        return MotionTrack(ctx, data, label=label, color=color, up=up)
    if data.kind == "particles":
        return ParticlePointsTrack(ctx, data, label=label, up=up)
    return PointsTrack(ctx, data, label=label, up=up)


def model_track(ctx, model, **kwargs):
    """A GPU-path track of ``model`` (:class:`~rtedit.render.tracks.ModelTrack`'s arguments); particles as sprites."""
    return (ParticleModelTrack if is_particle_model(model) else ModelTrack)(ctx, model, **kwargs)


def motions_view(ctx, items: list, size: tuple[int, int], *, labels=None, camera: dict | None = None,
                 up: str = "y", ground: bool = True, follow: bool = True, overlay: bool = False,
                 trails: bool = False) -> list[View]:
    """One view of one or more motions, labelled: each in its own lane, or overlaid where they are.

    The lanes (:func:`~rtedit.render.compose.lane_offsets`) run left to right
    as the camera sees them: A, B, then a result, in their colours
    (``COLOURS``: base, style, result). ``trails``: particles' trajectories
    and their plume's top (:mod:`~rtedit.render.particle_trails`).
    """
    labels = labels or [""] * len(items)
    tracks = [track_for(ctx, d, label=l, color=COLOURS[i % len(COLOURS)], up=up)
              for i, (d, l) in enumerate(zip(items, labels))]
    for tr in tracks:
        if isinstance(tr, ParticlePointsTrack):
            tr.layer.show_trails = trails
    camera = camera or {}
    if not overlay:
        arrange_in_lanes(tracks, camera_angles(camera.get("preset", "three-quarter"), camera.get("yaw"))[0])
    cam = frame_view(tracks, size, follow=follow, **camera)
    return [View(tracks, cam, (0, 0) + tuple(size), follow=follow, ground=ground)]


def component_grid(ctx, model, size: tuple[int, int], *, camera: dict | None = None, up: str = "y",
                   ground: bool = True, sources=None, weights=None, offsets=None, groups=None) -> list[View]:
    """One cell per component motion (Eq. 3: ``E{x} + P A u_i e_i``), the reconstruction last.

    ``groups`` (:class:`~rtedit.edit.operations.Groups`, after merges) shows
    merged components as one cell, the motion of their sum (Eq. 8). All cells
    share one camera framing, so the components compare at a glance; a
    particle model's are framed each on its own and draw at most
    :data:`GRID_PARTICLES` of its particles, with wider sprites.
    """
    members = groups.components if groups is not None else [[i] for i in range(model.n_components_)]
    cells = grid_viewports(len(members) + 1, size)
    thumbnails = {}
    if is_particle_model(model):
        thumbnails = {"every": max(1, model.data_.reference.n_points // GRID_PARTICLES)}
    tracks = [model_track(ctx, model, components=m, up=up, sources=sources, weights=weights, offsets=offsets,
                          **thumbnails) for m in members]
    tracks.append(model_track(ctx, model, up=up, sources=sources, weights=weights, offsets=offsets,
                              color=PALETTE["result"], **thumbnails))
    titles = component_titles(model, members)
    if is_particle_model(model):  # a component's particles can go far from the plume: each cell framed on its own
        cams = [particle_camera(tr, cells[0][2:], camera) for tr in tracks]
        return [View([tr], cam, cell, title=title, ground=ground, follow=False)
                for tr, cam, cell, title in zip(tracks, cams, cells, titles + ["reconstruction"])]
    cam = frame_view([tracks[-1]], cells[0][2:], **(camera or {}))
    return [View([tr], cam, cell, title=title, ground=ground)
            for tr, cell, title in zip(tracks, cells, titles + ["reconstruction"])]


def particle_camera(track, size: tuple[int, int], camera: dict | None = None, frames: int = 12,
                    particles: int = 5000) -> Camera:
    """A fixed camera that shows a particle track over its clip, measured on some of its particles and frames."""
    camera = camera or {}
    yaw, pitch = camera_angles(camera.get("preset", "three-quarter"), camera.get("yaw"), camera.get("pitch"))
    step = max(1, track.layer.recon.n_points // particles)
    points = [track.positions_of(t, step) for t in np.linspace(0, track.n_frames - 1, frames)]
    return fit(np.concatenate(points), yaw=yaw, pitch=pitch, aspect=size[0] / size[1],
               fill=0.65).zoom(1.0 / camera.get("zoom", 1.0))


def component_titles(model, members) -> list[str]:
    """``component 2 (31 %)``; for joined clips with the style score, the style components marked."""
    fd = model.data_
    scores, style = None, ()
    if len(fd.frame_ranges) >= 2:
        from rtedit.decompose.style_scores import auto_components, style_scores
        scores = style_scores(model.sources_, fd.frame_ranges)
        style = auto_components(scores)
    titles = []
    for m in members:
        text = f"component {group_name(m)} ({100 * model.explained_variance_[m].sum():.0f} %"
        if scores is not None:
            text += f", style score {max(scores[i] for i in m):.2f}"
        titles.append(text + ")" + (" STYLE" if any(i in style for i in m) else ""))
    return titles


def group_name(members) -> str:
    """``2`` for component 2, ``2+3`` for components 2 and 3 merged (numbered from 1)."""
    return "+".join(str(int(i) + 1) for i in members)
