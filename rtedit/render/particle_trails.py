"""Trajectories of particles and the path of the plume's top (the paper's Fig. 12).

A few particles of the plume are followed (:func:`followed_particles`) and
drawn as lines from their birth to the frame shown, fading with age; the
plume's top, the mean of the particles highest in each frame of the
original (:func:`top_sets`), is drawn as a bold line. Both are linear in a
model's coefficients, so an edited explosion's trails follow its live
weights: the track recomputes them (a few hundred points over the clip)
only when its weights or offsets change, and a frame uploads nothing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FOLLOWED = 48        # particles whose trajectories are drawn
TOP_SHARE = 0.01     # the plume's top: the mean of this share of the particles, the highest in each frame
TRAIL_COLOR = (0.55, 0.80, 1.0, 0.45)   # light blue: no temperature's colour
TOP_COLOR = (0.35, 1.0, 0.55, 1.0)      # green
TRAIL_WIDTH, TOP_WIDTH = 1.0, 3.0  # pixels


def followed_particles(positions: np.ndarray, alive: np.ndarray | None, count: int = FOLLOWED) -> np.ndarray:
    """Indices of ``count`` particles that rise with the plume, spread evenly over them.

    Parameters
    ----------
    positions : ndarray of shape (n_frames, n, 3)
    alive : ndarray of shape (n_frames, n) of bool, or None

    Returns
    -------
    ndarray of int, shape (min(count, n),)
        Among the particles alive at the end that rose more than the median
        (the fireball's, not the dust left on the ground), every so many.
    """
    rise = positions[-1, :, 1] - positions[0, :, 1]
    candidates = np.flatnonzero(rise >= np.median(rise))
    if alive is not None:
        candidates = candidates[alive[-1, candidates]]
    if candidates.size == 0:
        candidates = np.arange(positions.shape[1])
    pick = np.linspace(0, candidates.size - 1, min(count, candidates.size)).round().astype(int)
    return candidates[np.unique(pick)]


def top_sets(positions: np.ndarray, alive: np.ndarray | None, share: float = TOP_SHARE) -> np.ndarray:
    """The highest particles of each frame, shape (n_frames, m): their mean is the plume's top."""
    heights = np.array(positions[..., 1], dtype=np.float64)
    if alive is not None:
        heights[~alive] = -np.inf
    m = max(1, int(round(share * positions.shape[1])))
    return np.argpartition(-heights, m - 1, axis=1)[:, :m]


@dataclass(eq=False)
class Trails:
    """Trajectories to draw with a particle layer, unplaced (the layer's world matrix places them).

    Attributes
    ----------
    paths : ndarray of shape (n_frames, m, 3)
        The followed particles, frame by frame.
    top : ndarray of shape (n_frames, 3)
        The plume's top, frame by frame.
    births : ndarray of shape (m,)
        The frame each followed particle is born (its line starts there).
    version : int
        Changes whenever ``paths`` or ``top`` do (the GPU copy is remade).
    """

    paths: np.ndarray
    top: np.ndarray
    births: np.ndarray
    version: int = 0

    def vertices(self) -> np.ndarray:
        """Line segments, one row a vertex ``(x, y, z, frame, kind)``, kind 0 a particle's, 1 the top's.

        Returns
        -------
        ndarray of shape (2 * n_segments, 5), float32
            The particles' segments from their birth on, then the top's.
        """
        f, m = self.paths.shape[:2]
        frames = np.arange(f, dtype=np.float64)
        rows = []
        for j in range(m):
            start = int(max(0, min(self.births[j], f - 1)))
            rows.append(_segments(self.paths[start:, j], frames[start:], 0.0))
        rows.append(_segments(self.top, frames, 1.0))
        return np.concatenate(rows).astype("f4")


def _segments(points: np.ndarray, frames: np.ndarray, kind: float) -> np.ndarray:
    """Segment vertices of one polyline: (2 (len - 1), 5)."""
    v = np.concatenate([points, frames[:, None], np.full((len(points), 1), kind)], axis=1)
    if len(v) < 2:
        return np.zeros((0, 5))
    return np.stack([v[:-1], v[1:]], axis=1).reshape(-1, 5)


def draw(renderer, trails: Trails, owner, world, vp: bytes, frame: float) -> None:
    """Draw ``trails`` up to ``frame`` (the particles' lines faded with age, the top's bold)."""
    ctx, mgl = renderer.ctx, renderer.moderngl
    prog = renderer.shaders.program("particle_trail.vert", "particle_trail.frag")

    def make():
        buffer = ctx.buffer(trails.vertices().tobytes())
        return buffer, ctx.vertex_array(prog, [(buffer, "3f f f", "in_position", "in_frame", "in_kind")])
    vao = renderer._gpu.get(owner, "trails", make, version=trails.version)[1]
    prog["view_projection"].write(vp)
    prog["world"].write(np.asarray(world, dtype="f4"))
    prog["frame"].value = float(frame)
    prog["n_frames"].value = float(trails.paths.shape[0])
    ctx.enable(mgl.BLEND)
    ctx.blend_func = mgl.SRC_ALPHA, mgl.ONE_MINUS_SRC_ALPHA, mgl.ONE, mgl.ONE_MINUS_SRC_ALPHA
    for kind, color, width in ((0.0, TRAIL_COLOR, TRAIL_WIDTH), (1.0, TOP_COLOR, TOP_WIDTH)):
        prog["kind"].value = kind
        prog["color"].value = color
        ctx.line_width = width
        vao.render(mgl.LINES)
    ctx.line_width = 1.0
    ctx.disable(mgl.BLEND)
