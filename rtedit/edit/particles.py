"""Editing explosions (the paper's 7.3): the ground rule, and transfer between corresponding explosions.

**The ground.** An edit of a particle motion puts no particle below the
ground: the lowest height any particle of the input reaches (y = 0 for the
built-in explosion, whose ground is a wall). A particle an edit would put
lower is held at that height, its horizontal position kept (the
smallest change that keeps it out of the ground; a particle lying on the
ground stays on it). :func:`above_ground` applies it and counts what it
moved.

**Transfer.** Two explosions of the same particles (the same emitter and
seed, other parameters: :func:`rtedit.decompose.particles.join_particles`)
are decomposed together. Their particles correspond and both start at their
first frame, so the two can be compared frame by frame: each component's
share of the difference between them is
``|m_i|^2 sum_t (u_i^B(t) - u_i^A(t))^2`` over the sum of these
(:func:`difference_shares`; a gait's style score, the difference of mean
levels, picks on the built-in pair a component holding 4 % of the variance
that moves the top 0.4 % of the way). The component(s) with the largest
share (``auto``: the largest and every one within 60 % of it) are the
difference, and explosion A gets B's:
``u_c'(t) = u_c^A(t) + lambda (u_c^B(t) - u_c^A(t))``, frame by frame in
time (both explosions start at their first frame: no time warp; a shorter
B holds its last frame). A keeps its other components and its residual,
so its own wind and details stay.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from rtedit.analysis.plume import UP, plume_signals
from rtedit.decompose.ica import MotionICA
from rtedit.decompose.particles import ParticleData
from rtedit.decompose.style_scores import style_scores
from rtedit.edit.operations import EditError, window
from rtedit.edit.transfer import TransferSpec, pick_components, summary_of
from rtedit.motion.point_motion import PointMotion


def difference_shares(sources: np.ndarray, mixing: np.ndarray, frame_ranges) -> np.ndarray:
    """Each component's share of the frame-by-frame difference between the first two joined explosions.

    ``|m_i|^2 sum_t (u_i^B(t) - u_i^A(t))^2``, normalised to sum to 1 (over
    A's frames; a shorter B holds its last frame).
    """
    (a0, a1), (b0, b1) = frame_ranges[0], frame_ranges[1]
    at = b0 + np.minimum(np.arange(a1 - a0), b1 - b0 - 1)
    du = sources[at] - sources[a0:a1]
    e = np.einsum("dk,dk->k", mixing, mixing) * np.einsum("tk,tk->k", du, du)
    return e / e.sum() if e.sum() > 0 else e


def ground_of(motion: PointMotion) -> float:
    """The lowest height a particle of ``motion`` reaches (where it exists)."""
    heights = motion.positions[..., UP]
    if motion.alive is not None and motion.alive.any():
        heights = heights[motion.alive]
    return float(heights.min())


@dataclass(frozen=True)
class Grounded:
    """What :func:`above_ground` did: samples (particle x frame) moved and the deepest one's depth."""

    motion: PointMotion
    clamped: int
    depth: float

    def figures(self) -> dict:
        return {"clamped": self.clamped, "clamped_share": self.clamped / max(self.motion.positions[..., 0].size, 1),
                "deepest_below_ground": self.depth}


def above_ground(motion: PointMotion, ground: float) -> Grounded:
    """``motion`` with every particle below ``ground`` held at that height, horizontal position kept."""
    heights = motion.positions[..., UP]
    low = heights < ground
    count = int(low.sum())
    if not count:
        return Grounded(motion, 0, 0.0)
    depth = float(ground - heights[low].min())
    pos = np.array(motion.positions)
    pos[..., UP] = np.maximum(pos[..., UP], ground)
    return Grounded(replace(motion, positions=pos), count, depth)


def particle_clip(fd: ParticleData, rows: np.ndarray, clip: int) -> PointMotion:
    """Edited rows of joined clip ``clip`` as that particle motion, kept out of its ground."""
    return above_ground(fd.clip_motion(rows, clip), ground_of(fd.motions[clip])).motion


@dataclass(frozen=True, eq=False)
class ParticleTransfer:
    """Explosion A with B's component(s), and what was measured.

    Attributes
    ----------
    motion : PointMotion
        What is written: A's particles (ids, alive, other attributes) with
        the moved components, kept out of A's ground.
    model : MotionICA
    components : tuple of int
        0-based.
    scores : ndarray of shape (k,)
        :func:`difference_shares`.
    style_scores : ndarray of shape (k,)
        The gaits' style score (difference of mean levels), for comparison.
    sources : ndarray of shape (n_frames of A, k)
        ``u'``.
    figures : dict
        The plume's top (``height``, the 98th percentile of particle
        height) at the first and the last frame of A, B and the result; the
        rise share (``moved_share``: how far the result's top at the last
        frame went from A's toward B's); the horizontal drift; the samples
        the ground rule moved (``clamped``, ``deepest_below_ground``);
        ``amount``.
    """

    motion: PointMotion
    model: MotionICA
    components: tuple
    scores: np.ndarray
    style_scores: np.ndarray
    sources: np.ndarray
    figures: dict

    def summary(self) -> dict:
        return {**summary_of(self.model, self.components, self.style_scores),
                "difference_shares": [float(s) for s in self.scores], **self.figures}


def _plume(motion: PointMotion) -> dict:
    s = plume_signals(motion.positions, motion.alive)
    return {"top_first": float(s.height[0]), "top_last": float(s.height[-1]), "rise": s.rise(),
            "drift": s.horizontal_drift(), "radius_last": float(s.radius[-1])}


def transfer_particles(model: MotionICA, spec: TransferSpec = TransferSpec(), edited=None, *,
                       pure: bool = False) -> ParticleTransfer:
    """Give explosion A (the first joined motion) the differing component(s) of B (the second).

    Parameters
    ----------
    model : MotionICA
        Fitted on :class:`~rtedit.decompose.particles.ParticleData` of two
        or more explosions of the same particles.
    spec : TransferSpec
        ``components`` (``auto``: the best style score and every component
        within 60 % of it), ``frames`` and ``fade`` (of A), ``amount``
        (lambda). The timing is A's.
    edited : EditResult, optional
        Sources and features after an edit stack; default the model's own.
    """
    fd = model.data_
    if not isinstance(fd, ParticleData) or len(fd.frame_ranges) < 2:
        raise EditError("a transfer between explosions needs a model of two or more joined particle motions")
    if spec.learned:
        raise EditError("a style learned from a neutral (--style-neutral, --style-model) is for skeletons; for "
                        "explosions join the two (rtedit transfer A B)")
    if spec.timing != "base":
        raise EditError("explosions keep A's timing (both start at their first frame): --timing style is for "
                        "skeletons and faces")
    (a0, a1), (b0, b1) = fd.frame_ranges[0], fd.frame_ranges[1]
    u = model.sources_ if edited is None else edited.sources
    x = fd.x if edited is None else edited.x
    scores = difference_shares(u, model.mixing_, fd.frame_ranges)
    comps = list(pick_components(spec.components, scores))
    ua, ub, xa = u[a0:a1], u[b0:b1], x[a0:a1]
    n = ua.shape[0]
    at = np.minimum(np.arange(n), ub.shape[0] - 1)
    frames = None
    if spec.frames is not None:
        frames = tuple(spec.frames)
        if not 0 <= frames[0] < frames[1] <= n:
            raise EditError(f"frame range {frames[0]}:{frames[1]} is outside explosion A's frames 0:{n}")
    w = spec.amount * window(n, frames, int(round(spec.fade * fd.fps)))
    u_new = ua.copy()
    u_new[:, comps] += w[:, None] * (ub[at][:, comps] - ua[:, comps])
    x_new = model.inverse_transform(u_new) if pure else xa + (u_new - ua) @ model.mixing_.T
    moved = fd.clip_motion(x_new, 0)
    ground = ground_of(fd.motions[0])
    grounded = above_ground(moved, ground)
    a, b, r = _plume(fd.motions[0]), _plume(fd.motions[1]), _plume(grounded.motion)
    gap = b["top_last"] - a["top_last"]
    figures = {"base": a, "style": b, "result": r, "amount": float(spec.amount),
               "moved_share": float((r["top_last"] - a["top_last"]) / gap) if abs(gap) > 1e-9 else None,
               "ground": ground, **grounded.figures(), "units": fd.motions[0].units}
    return ParticleTransfer(grounded.motion, model, tuple(comps), scores, style_scores(u, fd.frame_ranges), u_new,
                            figures)
