"""Ready-made views: motions side by side, and the component grid (Fig. 4)."""

from __future__ import annotations

from rtedit.motion.motion import Motion
from rtedit.render.compose import View, arrange_side_by_side, frame_view, grid_viewports
from rtedit.render.layers import PALETTE
from rtedit.render.tracks import ModelTrack, MotionTrack, PointsTrack

COLOURS = [PALETTE["base"], PALETTE["style"], PALETTE["result"], PALETTE["interpolated"]]


def track_for(ctx, data, *, label: str = "", color=None, up: str = "y"):
    """A CPU-path track for a Motion or PointMotion."""
    if isinstance(data, Motion):
        return MotionTrack(ctx, data, label=label, color=color, up=up)
    return PointsTrack(ctx, data, label=label, up=up)


def motions_view(ctx, items: list, size: tuple[int, int], *, labels=None, camera: dict | None = None,
                 up: str = "y", ground: bool = True, follow: bool = True, overlay: bool = False) -> list[View]:
    """One view of one or more motions, labelled: side by side, or overlaid where they are."""
    labels = labels or [""] * len(items)
    tracks = [track_for(ctx, d, label=l, color=COLOURS[i % len(COLOURS)], up=up)
              for i, (d, l) in enumerate(zip(items, labels))]
    if not overlay:
        arrange_side_by_side(tracks)
    cam = frame_view(tracks, size, **(camera or {}))
    return [View(tracks, cam, (0, 0) + tuple(size), follow=follow, ground=ground)]


def component_grid(ctx, model, size: tuple[int, int], *, camera: dict | None = None, up: str = "y",
                   ground: bool = True, sources=None, weights=None, offsets=None) -> list[View]:
    """One cell per component motion (Eq. 3: ``E{x} + P A u_i e_i``), the reconstruction last.

    All cells share one camera framing, so the components compare at a glance.
    """
    k = model.n_components_
    cells = grid_viewports(k + 1, size)
    tracks = [ModelTrack(ctx, model, components=[i], up=up, sources=sources, weights=weights, offsets=offsets)
              for i in range(k)]
    tracks.append(ModelTrack(ctx, model, up=up, sources=sources, weights=weights, offsets=offsets,
                             color=PALETTE["result"]))
    cam = frame_view([tracks[-1]], cells[0][2:], **(camera or {}))
    views = []
    for i, (tr, cell) in enumerate(zip(tracks, cells)):
        title = (f"component {i + 1} ({100 * model.explained_variance_[i]:.0f} %)" if i < k
                 else "reconstruction")
        views.append(View([tr], cam, cell, title=title, ground=ground))
    return views
