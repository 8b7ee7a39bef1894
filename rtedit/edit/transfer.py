"""Style transfer, the paper's Section 6: join, decompose, pick the style component(s),
split, align by DTW, replace, post-process.

``x'(t) = x_a(t) + P A (u_s^b(w(t)) - u_s^a(t)) e_s`` inside the chosen frame
range (cross-faded at its ends), scaled by ``amount`` (the interpolation
continuum's lambda: 0 gives the base, 1 the stylised motion); the base's
PCA residual is kept unless ``pure``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from rtedit.decompose.ica import MotionICA
from rtedit.decompose.prepare import join
from rtedit.decompose.style_scores import auto_components, style_scores
from rtedit.edit.align import DEFAULT_DOF, dof_signal, sample_rows, warp
from rtedit.edit.operations import EditError, window
from rtedit.edit.postprocess import Finished, PostOptions, finish, to_file_frame
from rtedit.motion import facing as facing_mod
from rtedit.motion import representations
from rtedit.motion.kinematics import knee_flexion, positions, trunk_lean
from rtedit.motion.motion import Motion


@dataclass(frozen=True)
class TransferSpec:
    """Everything that decides a transfer once the decomposition is made (JSON-ready).

    Attributes
    ----------
    components : "auto" or tuple of int
        0-based style components; ``auto`` takes the best style score and
        every component within 60 % of it.
    align_dof : str
        ``JOINT:CHANNEL`` the time warp is computed on.
    timing : {"base", "style"}
        Whose timing the result keeps.
    frames : (start, stop) or None
        Frames of the base file (``timing="base"``) or of the style clip
        (``timing="style"``) the transfer holds in; default all.
    amount : float
        Lambda of the interpolation continuum.
    fade : float
        Cross-fade at the range's ends, seconds.
    band : int or None
        DTW window half-width in frames.
    neutral : bool
        A learned style (:mod:`rtedit.edit.style_model`): the third input
        is a neutral clip of the style clip's content; the style is learned
        from the two and given to the base (of any content) by projection.
    style_model : str or None
        A learned style read from this file (``rtedit-style/1``) and given
        to the base, the only input.

    Post-processing and the pure reconstruction are settings of every
    result, not of the transfer alone (:class:`rtedit.edit.settings.Settings`).
    """

    components: object = "auto"
    align_dof: str = DEFAULT_DOF
    timing: str = "base"
    frames: tuple | None = None
    amount: float = 1.0
    fade: float = 0.2
    band: int | None = None
    neutral: bool = False
    style_model: str | None = None

    @property
    def learned(self) -> bool:
        """The style is a learned one (from a neutral or a style file), given by projection."""
        return self.neutral or self.style_model is not None

    def to_dict(self) -> dict:
        d = asdict(self)
        d["components"] = self.components if self.components == "auto" else list(self.components)
        d["frames"] = None if self.frames is None else list(self.frames)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "TransferSpec":
        d = dict(d)
        if d.get("components") not in (None, "auto"):
            d["components"] = tuple(int(c) for c in d["components"])
        if d.get("frames") is not None:
            d["frames"] = tuple(d["frames"])
        return cls(**d)


@dataclass(frozen=True, eq=False)
class TransferResult:
    """The stylised motion and everything measured on the way."""

    motion: Motion
    model: MotionICA
    components: tuple
    scores: np.ndarray
    finished: Finished
    warp: np.ndarray
    figures: dict
    sources: np.ndarray = None

    def summary(self) -> dict:
        """JSON-ready figures (components 1-based, as the CLI prints them)."""
        return {**summary_of(self.model, self.components, self.scores), **self.finished.report, **self.figures}


def summary_of(model: MotionICA, components, style_scores) -> dict:
    """The JSON-ready head of every transfer's report: components (1-based), style scores, the model's fit."""
    return {"components": [c + 1 for c in components],
            "style_scores": [float(s) for s in style_scores],
            "explained_variance": [float(v) for v in model.explained_variance_],
            "converged": model.converged_, "n_iter": model.n_iter_}


def pick_components(components, scores: np.ndarray) -> tuple:
    """Resolve ``auto`` and check indices."""
    if components in (None, "auto"):
        return auto_components(scores)
    comps = tuple(int(c) for c in components)
    bad = [c + 1 for c in comps if not 0 <= c < scores.size]
    if bad:
        raise EditError(f"component {bad[0]} does not exist (there are {scores.size})")
    return comps


def _positions_of(rep_name: str, x: np.ndarray, reference: Motion) -> np.ndarray:
    if rep_name == "points":
        return representations.Points().global_positions(x, reference)
    return positions(representations.get(rep_name).decode(x, reference))


def posture(motion_or_points, skeleton=None) -> dict:
    """Mean trunk lean and knee flexion in degrees."""
    if isinstance(motion_or_points, Motion):
        skeleton, p = motion_or_points.skeleton, positions(motion_or_points)
    else:
        p = motion_or_points
    return {"trunk_lean": float(trunk_lean(skeleton, p).mean()), "knee_flexion": float(knee_flexion(skeleton, p).mean())}


@dataclass(frozen=True, eq=False)
class Transferred:
    """The transfer in feature space, before post-processing.

    Attributes
    ----------
    sources : ndarray of shape (n_frames, k)
        ``u'`` on the kept timeline: the base's sources with the style
        component(s) replaced (the editor plays these with live weights).
    x : ndarray of shape (n_frames, n_dims)
        The stylised features.
    reference : Motion
        The prepared base on the kept timeline.
    turned_by : ndarray of shape (n_frames,)
    components : tuple
    scores : ndarray of shape (k,)
    warp : ndarray of shape (n_frames,)
    """

    sources: np.ndarray
    x: np.ndarray
    reference: Motion
    turned_by: np.ndarray
    components: tuple
    scores: np.ndarray
    warp: np.ndarray


def amount_window(spec: TransferSpec, n: int, offset: int, fade: int, what: str) -> np.ndarray:
    """lambda over the frames the transfer holds in, cross-faded at the range's ends, shape (n,).

    ``spec.frames`` counts the frames of the clip whose timing is kept, which
    start at row ``offset`` of the joined data; a range outside them is an
    :class:`EditError` naming the ``what`` (motion, take) and its rows.
    """
    frames = None
    if spec.frames is not None:
        frames = (spec.frames[0] - offset, spec.frames[1] - offset)
        if not 0 <= frames[0] < frames[1] <= n:
            raise EditError(f"frame range {spec.frames[0]}:{spec.frames[1]} is outside the "
                            f"{'base' if spec.timing == 'base' else 'style'} {what}'s frames "
                            f"{offset}:{offset + n} as decomposed")
    return spec.amount * window(n, frames, fade)


def transferred(model: MotionICA, spec: TransferSpec, edited=None, *, pure: bool = False) -> Transferred:
    """Split, align and replace (6.8) on a fitted joined model; no post-processing.

    ``pure`` rebuilds from the components alone (the paper's reconstruction)
    instead of keeping the base's PCA residual.
    """
    fd = model.data_
    if len(fd.clips) < 2:
        raise EditError("style transfer needs a model of two joined motions")
    clip_a, clip_b = fd.clips[0], fd.clips[1]
    (a0, a1), (b0, b1) = fd.frame_ranges[0], fd.frame_ranges[1]
    u = model.sources_ if edited is None else edited.sources
    x = fd.x if edited is None else edited.x
    scores = style_scores(u, fd.frame_ranges)
    comps = list(pick_components(spec.components, scores))
    if spec.timing not in ("base", "style"):
        raise EditError(f"timing must be 'base' or 'style', not {spec.timing!r}")
    b_at_a, a_at_b = warp(dof_signal(clip_a.motion, spec.align_dof), dof_signal(clip_b.motion, spec.align_dof),
                          spec.band)
    mix = model.mixing_
    ua, ub, xa = u[a0:a1], u[b0:b1], x[a0:a1]
    fade = int(round(spec.fade * fd.fps))
    if spec.timing == "base":
        reference, turned_by, offset = clip_a.motion, clip_a.turned_by, clip_a.start
        style_part = sample_rows(ub[:, comps], b_at_a)
        warp_map = b_at_a
    else:
        reference = clip_a.motion.sample(a_at_b)
        turned_by = np.interp(a_at_b, np.arange(clip_a.turned_by.size), clip_a.turned_by)
        ua, xa = sample_rows(ua, a_at_b), sample_rows(xa, a_at_b)
        style_part, offset, warp_map = ub[:, comps], clip_b.start, a_at_b
    n = ua.shape[0]
    w = amount_window(spec, n, offset, fade, "motion")
    u_new = ua.copy()
    u_new[:, comps] += w[:, None] * (style_part - ua[:, comps])
    x_new = model.inverse_transform(u_new) if pure else xa + (u_new - ua) @ mix.T
    return Transferred(u_new, x_new, reference, turned_by, tuple(comps), scores, warp_map)


def stylise(model: MotionICA, spec: TransferSpec, edited=None, *, post: PostOptions = PostOptions(),
            pure: bool = False) -> TransferResult:
    """Transfer from the second joined clip onto the first of a fitted joined model, post-processed.

    Parameters
    ----------
    edited : EditResult, optional
        Sources and features after an edit stack; default the model's own.
    post : PostOptions
    pure : bool
        See :func:`transferred`.
    """
    fd = model.data_
    t = transferred(model, spec, edited, pure=pure)
    clip_a, clip_b = fd.clips[0], fd.clips[1]
    points = _positions_of(fd.representation, t.x, t.reference)
    fin = finish(points, t.reference, post)
    if spec.timing == "base":
        out = to_file_frame(fin.motion, clip_a)
    else:
        out = facing_mod.turn(fin.motion, -t.turned_by, pivot=t.reference.root_positions[0]).replace(
            skeleton=clip_a.original.skeleton)
    sk = t.reference.skeleton
    figures = {"base": posture(positions(clip_a.motion), sk), "style": posture(positions(clip_b.motion), sk),
               "result": posture(fin.points, sk)}
    for key in ("trunk_lean", "knee_flexion"):
        gap = figures["style"][key] - figures["base"][key]
        figures.setdefault("moved_share", {})[key] = (
            float((figures["result"][key] - figures["base"][key]) / gap) if abs(gap) > 1e-9 else 0.0)
    return TransferResult(out, model, t.components, t.scores, fin, t.warp, figures, t.sources)


def transfer(base: Motion, style: Motion, *, k: int = 5, seed: int = 0, spec: TransferSpec = TransferSpec(),
             post: PostOptions = PostOptions(), representation: str = "points", style_frames: tuple | None = None,
             facing: str = "auto", names: tuple = ("base", "style")) -> TransferResult:
    """The whole pipeline: join ``base`` and ``style``, decompose into ``k``, stylise."""
    fd = join([base, style], representation=representation, ranges=[None, style_frames], facing=facing,
              names=names)
    model = MotionICA(k, representation=representation, random_state=seed).fit(fd)
    return stylise(model, spec, post=post)


def interpolate(a: Motion, b: Motion, lam: float) -> Motion:
    """The continuum between two motions of one skeleton and frame count (7.2.4).

    Joint rotations by slerp, translations linearly; ``lam = 0`` gives ``a``
    and ``lam = 1`` gives ``b`` exactly.
    """
    from rtedit.motion import quaternion as quat
    if a.n_frames != b.n_frames or a.skeleton.same_topology(b.skeleton) is not None:
        raise EditError("interpolation needs two motions of the same skeleton and frame count")
    if lam == 0:
        return a
    if lam == 1:
        return b
    t = np.full(a.rotations.shape[:2], float(lam))
    rot = quat.slerp(a.rotations, b.rotations, t)
    tr = (1 - lam) * a.translations + lam * b.translations
    return a.replace(rotations=rot, translations=tr)
