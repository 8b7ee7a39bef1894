"""A style learned once and given to any base: the "style library" (the paper's 6.7).

Learning joins a neutral clip and a styled clip of the same content (a
normal walk and an old walk), so that what differs between them is the
style; the joined motion is decomposed and, since the two clips share their
content, every component is a style component unless the user picks some
(the style scores still say which carry most of it). Applying projects a base
of any content, and through joint roles any skeleton, into that model
(5.1.5: components are motion data) and adds to each style component the
style's difference from the neutral, read at the base's gait phase:

    u_s'(t) = u_s(t) + lambda w(t) (f_style(phi(t)) - f_neutral(phi(t)))

``u`` are the base's projected sources, ``w`` the frame-range window (as a
transfer's), ``phi(t)`` the base's gait phase (cycles since its left foot's
last contact began) and ``f_c`` clip ``c``'s style components over its own
gait phase: a Fourier series of :data:`PHASE_ORDER` harmonics fitted by
least squares, whose constant term is the component's mean. Where a clip
has no whole gait cycle (fewer than two starts of a left-foot contact) the
difference is the constant mean difference. A neutral equal to the style
gives no difference at all, so the base comes back as an identity edit
leaves it (post-processed). Features are edited as any edit is,
``x' = x + P A (u' - u)``, except that a game rig's ground root keeps the
base's path; on a base of another skeleton the change is carried over
through joint roles: the projected base and the stylised one are both
retargeted onto the base skeleton and their difference in joint positions
is added to the base.

Measured on Bandai-Namco's set (base the normal run tiled to four cycles,
style learned from the normal and the styled walk, truth the styled run):
reading the difference at the gait phase does a little better than the
constant mean difference and than time-warping the two walks onto the base
by DTW, and much better than replacing the base's components by the style
clip's (the paper's 6.8, which puts the walk's content into a run); every
component does better than those a transfer's ``auto`` picks, above all
per phase of the gait cycle.

A learned style is saved as an NPZ (``format = rtedit-style/1``) and read
back without pickle, every array and field checked.
"""

from __future__ import annotations

import copy
import json
from dataclasses import dataclass

import numpy as np

from rtedit.decompose.features import FeatureData
from rtedit.decompose.ica import MotionICA
from rtedit.decompose.model_file import _clip as prepared_clip
from rtedit.decompose.model_file import _meta as model_meta
from rtedit.decompose.prepare import PreparedClip, prepare_clip
from rtedit.decompose.style_scores import style_scores
from rtedit.edit.operations import EditError, window
from rtedit.edit.postprocess import PostOptions, finish, to_file_frame
from rtedit.edit.transfer import TransferResult, TransferSpec, pick_components, posture
from rtedit.errors import FileFormatError, MotionError
from rtedit.io.bvh_reader import MAX_POSITION
from rtedit.io.npz_motion import pack, read_npz
from rtedit.io.safe_write import write_npz
from rtedit.motion import representations
from rtedit.motion.contacts import foot_contacts
from rtedit.motion.kinematics import positions
from rtedit.motion.motion import Motion, concatenate
from rtedit.motion.retarget import retarget_by_roles

STYLE_FORMAT = "rtedit-style/1"
PHASE_ORDER = 2
"""Harmonics of the gait-phase curves (0 gives the constant mean difference)."""


class StyleFileError(FileFormatError):
    """A style file is malformed or not a style file."""


@dataclass(frozen=True, eq=False)
class StyleModel:
    """A decomposition of a neutral and a styled clip of one content, and its style components.

    Attributes
    ----------
    model : MotionICA
        Fitted on the joined neutral (first) and style clips; ``model.data_``
        holds both prepared clips.
    components : tuple of int
        0-based style components.
    """

    model: MotionICA
    components: tuple

    @property
    def scores(self) -> np.ndarray:
        """Style score per component, shape (k,)."""
        return style_scores(self.model.sources_, self.model.data_.frame_ranges)

    @property
    def names(self) -> tuple:
        """The neutral's and the style's names."""
        return tuple(self.model.data_.names[:2])

    @classmethod
    def from_model(cls, model: MotionICA, components="auto") -> StyleModel:
        """The style of a model fitted on ``join([neutral, style])``.

        Parameters
        ----------
        components : "auto" or sequence of int
            ``auto`` takes every component: the two clips have one content,
            so whatever differs between them, in any component, is the
            style (a transfer's ``auto`` must leave out the components in
            which two contents differ; here that would drop the style's
            smaller parts). Components the two clips hold alike get no
            difference anyway.

        Raises
        ------
        EditError
            When the model does not join two skeletal clips, or a component does not exist.
        """
        fd = model.data_
        if len(fd.clips) != 2 or fd.representation not in representations.REPRESENTATIONS:
            raise EditError("a style is learned from a model of two joined skeletal motions (neutral, style)")
        if components in (None, "auto"):
            return cls(model, tuple(range(model.n_components_)))
        return cls(model, pick_components(components, style_scores(model.sources_, fd.frame_ranges)))

    def with_components(self, components) -> StyleModel:
        """The same style with other components (``auto``: those it was learned with)."""
        if components in (None, "auto"):
            return self
        return StyleModel(self.model, pick_components(components, self.scores))


# ------------------------------------------------------------------------------------- numeric core

def gait_phase(onsets: np.ndarray, n_frames: int) -> np.ndarray | None:
    """Gait phase per frame from the frames one foot's contacts start on.

    The phase grows linearly by one cycle from one onset to the next; before
    the first and after the last it goes on at the nearest cycle's rate.

    Parameters
    ----------
    onsets : ndarray of shape (n_onsets,)
        Increasing frame numbers.
    n_frames : int

    Returns
    -------
    ndarray of shape (n_frames,) or None
        Cycles since the first onset, wrapped to [0, 1); ``None`` with fewer
        than two onsets (no whole cycle).
    """
    onsets = np.asarray(onsets, dtype=np.float64)
    if onsets.size < 2:
        return None
    t = np.arange(n_frames, dtype=np.float64)
    cycles = np.interp(t, onsets, np.arange(onsets.size, dtype=np.float64))
    cycles = np.where(t < onsets[0], (t - onsets[0]) / (onsets[1] - onsets[0]), cycles)
    cycles = np.where(t > onsets[-1], onsets.size - 1 + (t - onsets[-1]) / (onsets[-1] - onsets[-2]), cycles)
    return np.mod(cycles, 1.0)


def _harmonics(phase: np.ndarray, order: int) -> np.ndarray:
    """``[1, cos 2 pi h phi ..., sin 2 pi h phi ...]``, shape (n_frames, 2 order + 1)."""
    a = 2 * np.pi * np.asarray(phase, dtype=np.float64)[:, None] * np.arange(1, order + 1)[None]
    return np.concatenate([np.ones((a.shape[0], 1)), np.cos(a), np.sin(a)], axis=1)


def phase_curve(phase: np.ndarray | None, values: np.ndarray, order: int = PHASE_ORDER) -> np.ndarray:
    """Fourier coefficients of ``values`` over the gait phase, by least squares.

    Parameters
    ----------
    phase : ndarray of shape (n_frames,) or None
        ``None`` (or ``order`` 0) fits the constant term alone: the mean.
    values : ndarray of shape (n_frames, m)

    Returns
    -------
    ndarray of shape (2 order + 1, m)
        The constant term, then the cosines, then the sines.
    """
    values = np.asarray(values, dtype=np.float64)
    coef = np.zeros((2 * order + 1, values.shape[1]))
    if phase is None or order == 0:
        coef[0] = values.mean(axis=0)
        return coef
    coef[:] = np.linalg.lstsq(_harmonics(phase, order), values, rcond=None)[0]
    return coef


def phase_values(coef: np.ndarray, phase: np.ndarray | None, n_frames: int) -> np.ndarray:
    """A :func:`phase_curve` read at each frame's phase, shape (n_frames, m).

    Its constant term on every frame where ``phase`` is ``None``.
    """
    if phase is None:
        return np.repeat(coef[:1], n_frames, axis=0)
    return _harmonics(phase, (coef.shape[0] - 1) // 2) @ coef


def style_difference(neutral: np.ndarray, style: np.ndarray, phases: tuple, n_frames: int,
                     order: int = PHASE_ORDER) -> np.ndarray:
    """The style's difference from the neutral in the style components, at each base frame's gait phase.

    Parameters
    ----------
    neutral : ndarray of shape (n_neutral, m)
    style : ndarray of shape (n_style, m)
        The style components' sources on the neutral's and on the style's frames.
    phases : (phase_neutral, phase_style, phase_base)
        Each an ndarray over its clip's frames, or ``None``; any ``None``
        makes the difference the constant mean difference.
    n_frames : int
        Frames of the base.

    Returns
    -------
    ndarray of shape (n_frames, m)
        Zero where ``neutral`` and ``style`` are the same.
    """
    if any(p is None for p in phases):
        phases, order = (None, None, None), 0
    f_n = phase_curve(phases[0], neutral, order)
    f_s = phase_curve(phases[1], style, order)
    return phase_values(f_s - f_n, phases[2], n_frames)


# ------------------------------------------------------------------------------------- on motions

def contact_phase(motion: Motion) -> np.ndarray | None:
    """:func:`gait_phase` from the starts of the left foot's contacts (:func:`foot_contacts`).

    Returns
    -------
    ndarray of shape (n_frames,) or None
    """
    c = foot_contacts(motion.skeleton, positions(motion), motion.fps)["Left"]
    return gait_phase(np.flatnonzero(c[1:] & ~c[:-1]) + 1, motion.n_frames)


@dataclass(frozen=True, eq=False)
class Projected:
    """A base projected into a style's model.

    Attributes
    ----------
    model : MotionICA
        A copy of the style's model whose data are the base, prepared on the
        model's skeleton, and whose sources are ``(P A)^+ (x - E{x})``.
    clip : PreparedClip
        The base prepared on its own skeleton: what the result is made on.
    same_skeleton : bool
        The base has the model's topology, so feature columns correspond.
    """

    model: MotionICA
    clip: PreparedClip
    same_skeleton: bool


def project_base(style: StyleModel, base: Motion, *, facing: str = "auto", drop_rest_pose: bool = True,
                 frames: tuple | None = None) -> Projected:
    """Project ``base`` into the style's model (5.1.5), as :func:`rtedit.decompose.project_into.project_into` does.

    The base keeps its frame rate (sources are postures, and the gait phase
    is counted on the base's own frames) and is retargeted onto the
    neutral's skeleton for the projection.

    Raises
    ------
    RetargetError
        When the base shares too few joint roles with the neutral's skeleton.
    """
    fd = style.model.data_
    neutral = fd.clips[0].motion
    own = prepare_clip(base, None, frames=frames, drop_rest_pose=drop_rest_pose, facing=facing)
    on_model = prepare_clip(base, neutral, frames=frames, drop_rest_pose=drop_rest_pose, resample=False,
                            facing=facing)
    x = representations.get(fd.representation).encode(on_model.motion)
    projected = copy.copy(style.model)
    projected.data_ = FeatureData(x, fd.representation, on_model.motion, ((0, x.shape[0]),), ("base",), (on_model,))
    projected.sources_ = style.model.transform(x)
    return Projected(projected, own, neutral.skeleton.same_topology(base.skeleton) is None)


def difference(style: StyleModel, projected: Projected, order: int = PHASE_ORDER) -> np.ndarray:
    """What the base's style components get: :func:`style_difference` on the clips' contact phases.

    Returns
    -------
    ndarray of shape (n_base_frames, len(style.components))
    """
    fd = style.model.data_
    comps = list(style.components)
    (n0, n1), (s0, s1) = fd.frame_ranges[:2]
    base = projected.model.data_.clips[0].motion
    phases = (contact_phase(fd.clips[0].motion), contact_phase(fd.clips[1].motion), contact_phase(base))
    return style_difference(style.model.sources_[n0:n1, comps], style.model.sources_[s0:s1, comps], phases,
                            base.n_frames, order)


def give_style(style: StyleModel, projected: Projected, spec: TransferSpec = TransferSpec(), edited=None, *,
               post: PostOptions = PostOptions(), pure: bool = False) -> TransferResult:
    """The base with the learned style, post-processed as a transfer's result is.

    Parameters
    ----------
    spec : TransferSpec
        Components (``auto``: the style's own), lambda (``amount``), the
        base's frame range and the fade; the timing is always the base's.
    edited : EditResult, optional
        Sources and features of the projected base after an edit stack.
    post : PostOptions
    pure : bool
        Rebuild from the components alone (the paper's reconstruction);
        for a base of the model's content only.

    Returns
    -------
    TransferResult
        Figures as a transfer's, with ``neutral`` beside ``base``, ``style``
        and ``result``; ``moved_share`` is the result's change from the base
        over the style's change from the neutral.

    Raises
    ------
    EditError
        For ``timing="style"`` (the style clip is of another content), a
        component that does not exist, a frame range outside the base.
    """
    if spec.timing != "base":
        raise EditError("a learned style keeps the base's timing (timing 'base'): its style clip may be of "
                        "another content")
    style = style.with_components(spec.components)
    comps = list(style.components)
    pm, own = projected.model, projected.clip
    on_model = pm.data_.clips[0].motion
    u = pm.sources_ if edited is None else edited.sources
    x = pm.data_.x if edited is None else edited.x
    n = u.shape[0]
    frames = None
    if spec.frames is not None:
        frames = (spec.frames[0] - own.start, spec.frames[1] - own.start)
        if not 0 <= frames[0] < frames[1] <= n:
            raise EditError(f"frame range {spec.frames[0]}:{spec.frames[1]} is outside the base motion's frames "
                            f"{own.start}:{own.start + n} as decomposed")
    w = spec.amount * window(n, frames, int(round(spec.fade * own.motion.fps)))
    u_new = u.copy()
    u_new[:, comps] += w[:, None] * difference(style, projected)
    rep = representations.get(pm.data_.representation)
    x_new = pm.inverse_transform(u_new) if pure else x + (u_new - u) @ pm.mixing_.T
    reference = own.motion
    if projected.same_skeleton:
        own_x = rep.encode(reference)
        change = x_new - (own_x if pure else pm.data_.x)
        points = _points(rep, own_x + change, reference)
    else:
        after = positions(retarget_by_roles(rep.decode(x_new, on_model), reference))
        before = 0.0 if pure else positions(retarget_by_roles(rep.decode(pm.data_.x, on_model), reference))
        points = (0.0 if pure else positions(reference)) + (after - before)
    fin = finish(points, reference, post)
    fd = style.model.data_
    figures = {"base": posture(reference), "style": posture(fd.clips[1].motion),
               "neutral": posture(fd.clips[0].motion), "result": posture(fin.points, reference.skeleton)}
    for key in ("trunk_lean", "knee_flexion"):
        gap = figures["style"][key] - figures["neutral"][key]
        figures.setdefault("moved_share", {})[key] = (
            float((figures["result"][key] - figures["base"][key]) / gap) if abs(gap) > 1e-9 else 0.0)
    return TransferResult(to_file_frame(fin.motion, own), pm, tuple(comps), style.scores, fin,
                          np.arange(n, dtype=np.float64), figures, u_new)


def _points(rep, x: np.ndarray, reference: Motion) -> np.ndarray:
    if rep.name == "points":
        return rep.global_positions(x, reference)
    return positions(rep.decode(x, reference))


# ------------------------------------------------------------------------------------- the file

def style_arrays(style: StyleModel) -> dict:
    """Everything that restores ``style``: the fitted arrays, both clips (as read and as prepared), the components."""
    model, fd = style.model, style.model.data_
    meta = {"params": model.get_params(), "n_iter": model.n_iter_, "converged": model.converged_,
            "retries": list(model.retries_), "representation": fd.representation, "names": list(fd.names[:2]),
            "frame_ranges": [list(r) for r in fd.frame_ranges[:2]], "components": list(style.components),
            "clips": [{"start": c.start, "stop": c.stop, "per_frame_facing": c.per_frame_facing}
                      for c in fd.clips[:2]]}
    arrays = {"format": np.array(STYLE_FORMAT), "meta": np.array(json.dumps(meta)), "mean": model.mean_,
              "mixing": model.mixing_, "sources": model.sources_, "explained_variance": model.explained_variance_,
              "x": fd.x}
    for i, c in enumerate(fd.clips[:2]):
        arrays.update(pack(f"clip{i}_original_", c.original))
        arrays.update(pack(f"clip{i}_motion_", c.motion))
        arrays[f"clip{i}_turned_by"] = c.turned_by
    return arrays


def save_style(style: StyleModel, path, *, force: bool = False, inputs: tuple = ()) -> None:
    """Write a learned style (atomically; an existing file only with ``force``)."""
    write_npz(path, style_arrays(style), force=force, inputs=inputs)


def load_style(path) -> StyleModel:
    """Read a style written by :func:`save_style`.

    Raises
    ------
    StyleFileError
        ``path: what is wrong``: not an NPZ archive, another format (a
        model, a motion), a missing or malformed array or ``meta`` field,
        arrays whose shapes disagree, values that are not finite.
    """
    path = str(path)
    z = read_npz(path, StyleFileError)
    fmt = z.text("format") if "format" in z else None
    if fmt != STYLE_FORMAT:
        what = "there is no key 'format'" if fmt is None else f"key 'format' is {fmt[:40]!r}"
        raise StyleFileError(f"not an rtedit style: {what}, expected {STYLE_FORMAT!r} "
                             f"(a style is written by rtedit transfer --save-style)", path)
    z.read_as(STYLE_FORMAT)
    meta = _meta(z)
    x = z.floats("x", (None, None), "(frames, dims)", limit=MAX_POSITION)
    n, dims = x.shape
    mean = z.floats("mean", (dims,), f"({dims},) like the columns of key 'x'", limit=MAX_POSITION)
    mixing = z.floats("mixing", (dims, None), f"({dims}, components) like the columns of key 'x'", limit=MAX_POSITION)
    k = mixing.shape[1]
    if not 1 <= k <= min(n, dims):
        z.fail("mixing", f"has {k} components; a model of key 'x' {x.shape} has 1 to {min(n, dims)}")
    sources = z.floats("sources", (n, k), f"({n}, {k}): the rows of key 'x', the columns of key 'mixing'",
                       limit=MAX_POSITION)
    explained = z.floats("explained_variance", (k,), f"({k},) like the columns of key 'mixing'", limit=MAX_POSITION)
    ranges = tuple(tuple(r) for r in meta["frame_ranges"])
    if ranges[0][0] != 0 or ranges[0][1] != ranges[1][0] or ranges[1][1] != n:
        z.fail("meta", f"frame_ranges {[list(r) for r in ranges]} must split the {n} rows of key 'x' in two")
    bad = [c + 1 for c in meta["components"] if c >= k]
    if bad:
        z.fail("meta", f"components: component {bad[0]} does not exist (the model has {k})")
    clips = tuple(prepared_clip(z, i, c, ranges[i]) for i, c in enumerate(meta["clips"]))
    representation = meta["representation"]
    try:
        want = representations.get(representation).encode(clips[0].motion.frames(0, 1)).shape[1]
    except MotionError as e:
        z.fail("clip0_motion_skeleton", f"cannot be encoded as {representation}: {e}")
    if want != dims:
        z.fail("x", f"has {dims} columns, but the neutral's skeleton gives {want} {representation} columns")
    if clips[1].motion.skeleton.same_topology(clips[0].motion.skeleton) is not None:
        z.fail("clip1_motion_skeleton", "must be the neutral's skeleton (the style clip is retargeted onto it)")
    try:
        fd = FeatureData(x, representation, concatenate([c.motion for c in clips]), ranges, tuple(meta["names"]),
                         clips)
    except MotionError as e:
        z.fail("x", str(e))
    model = MotionICA(**meta["params"])
    model.mean_, model.mixing_, model.sources_, model.explained_variance_ = mean, mixing, sources, explained
    model.n_iter_, model.converged_, model.retries_ = meta["n_iter"], meta["converged"], list(meta["retries"])
    model.data_ = fd
    model._unmixing = None
    return StyleModel(model, tuple(meta["components"]))


def _meta(z) -> dict:
    """The ``meta`` entry: a model's fields (checked as a model file's), two clips and the components."""
    meta = model_meta(z)
    for field, what in (("frame_ranges", "[start, stop]"), ("names", "names"), ("clips", "objects")):
        if len(meta[field]) != 2:
            z.fail("meta", f"{field} must hold two {what} (neutral, style), not {len(meta[field])}")
    if meta["representation"] not in representations.REPRESENTATIONS:
        z.fail("meta", f"representation must be one of {', '.join(representations.REPRESENTATIONS)}, "
                       f"not {meta['representation'][:40]!r}")
    comps = meta.get("components")
    if not (isinstance(comps, list) and comps and all(isinstance(c, int) and not isinstance(c, bool) and c >= 0
                                                      for c in comps) and len(set(comps)) == len(comps)):
        z.fail("meta", f"components must be a list of distinct component numbers (from 0), not {str(comps)[:60]}")
    return meta
