"""Editing the apparent emotion of visual speech (the paper's 7.1, Figs. 5 and 6).

Two or more takes of one sentence in different emotions are joined and
decomposed (:func:`rtedit.decompose.marker_takes.join_takes`: the head's
rigid motion taken off first); the emotion component(s) are the ones whose
level differs most between the takes (the style score, as for gaits: the
best and, for faces, every component scoring at least
:data:`EMOTION_SHARE` of it; speech, blink and brow components score
near 0, and with three emotions joined one emotion's difference from
neutral can take two components). Then:

- **transfer / mix** (Fig. 5): the base take keeps its speech, blinks and
  head motion, and its emotion component(s) move toward the other take's,
  time-warped onto the base's timing by dynamic time warping on the jaw
  opening (:func:`rtedit.face.regions.mouth_signal`):
  ``u_e'(t) = u_e^a(t) + lambda (u_e^b(w(t)) - u_e^a(t))``. ``lambda`` is
  the paper's interpolation (``--amount``): a mix of neutral ``100 - p`` %
  and sad ``p`` % is ``lambda = p / 100``; 0 gives the base take exactly.
- **translation** (Fig. 6): the emotion component(s) of the base are moved
  by the difference of their mean levels in the two takes
  (:func:`translation`, Translate records, 5.1.3), so the base's own
  variation of them is kept and no time warp is needed.

Marker results are not low-pass filtered (the speech is the take's own;
the warped emotion components vary slowly) and have no bones or feet to
clean up.

Figures per face region (:func:`region_figures`), in the markers' units and
the head's frame: each motion's RMS distance from the base's mean pose
(``base``, ``style``, ``result``; Eq. 4 against a still face) and the share
of the way from base to style the result went (``moved_share``), and
Eq. 4's ``d_region`` between the result and each take.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from rtedit.decompose.ica import MotionICA
from rtedit.decompose.style_scores import auto_components, style_scores
from rtedit.edit.align import DERIVED_DOFS, sample_rows, warp
from rtedit.edit.operations import EditError, Translate
from rtedit.edit.transfer import TransferSpec, amount_window, pick_components, summary_of
from rtedit.face.head_motion import STABLE_REGION
from rtedit.face.regions import JAW, mouth_signal
from rtedit.motion.dtw import band as dtw_band
from rtedit.motion.point_motion import PointMotion

FACE_BAND_SHARE = 0.2
"""Default DTW half-width for takes: a fifth of the longer take (one sentence at tempi 10 % apart drifts
by more than the gait default, 10 %)."""

EMOTION_SHARE = 0.2
"""``auto`` takes the best style score and every component scoring at least this share of it."""

SHARE_MIN = 0.05
"""Below this RMS move (markers' units) of a region's mean pose from the base's to the style's, no share is given."""


def emotion_components(components, scores: np.ndarray) -> tuple:
    """``auto`` (:data:`EMOTION_SHARE`) or the given 0-based components, checked."""
    if components in (None, "auto"):
        return auto_components(scores, EMOTION_SHARE)
    return pick_components(components, scores)


def face_takes_of(model: MotionICA) -> tuple:
    """The prepared takes of a model fitted on joined marker takes (``()`` otherwise)."""
    return tuple(getattr(model.data_, "takes", ()) or ())


def _signal_spec(align_dof: str) -> str:
    """``jaw`` for the defaults (the skeletons' ``left_thigh`` means the jaw on a face), else ``MARKER:MARKER``."""
    return JAW if align_dof in (None, "", JAW, *DERIVED_DOFS) else align_dof


def align_takes(model: MotionICA, a: int = 0, b: int = 1, *, align_dof: str = JAW,
                band: int | None = None) -> tuple:
    """DTW between two joined takes on a mouth signal.

    Returns
    -------
    b_at_a : ndarray of shape (n_a,)
        For each frame of take ``a``, the matching (fractional) frame of take ``b``.
    a_at_b : ndarray of shape (n_b,)
    label : str
        The signal, e.g. ``jaw opening (Chin_C to NoseBone_C)``.
    """
    takes = face_takes_of(model)
    if len(takes) <= max(a, b):
        raise EditError(f"the model joins {len(takes)} marker take(s); take {max(a, b) + 1} is not among them")
    spec = _signal_spec(align_dof)
    sa, label = mouth_signal(takes[a].motion, spec)
    sb, _ = mouth_signal(takes[b].motion, spec)
    if band is None:
        band = max(dtw_band(sa.size, sb.size), int(FACE_BAND_SHARE * max(sa.size, sb.size)) + 1)
    b_at_a, a_at_b = warp(sa, sb, band)
    return b_at_a, a_at_b, label


def analysed_regions(points: PointMotion) -> dict:
    """The regions figures are given for: every region of the markers but the stable (reference) one."""
    return {k: np.asarray(v) for k, v in points.regions.items() if k != STABLE_REGION and len(v)}


def region_figures(base: np.ndarray, style: np.ndarray, result: np.ndarray, regions: dict) -> dict:
    """Per-region figures of a face edit, all three motions on one timeline.

    Parameters
    ----------
    base, style, result : ndarray of shape (n_frames, n_markers, 3)
        In the head's frame; ``style`` already time-warped onto the timeline.
    regions : dict of str to index array

    Returns
    -------
    dict
        ``base`` / ``style`` / ``result``: per region, the RMS distance of
        the region's markers from the base's mean pose; ``moved_share``: how
        far the region's mean pose went from the base's toward the style's
        (the result's move projected on the style's, as a share of it:
        ``lambda`` for a mix; ``None`` where the style's mean pose is under
        :data:`SHARE_MIN` from the base's); ``d_region``:
        per region, Eq. 4 between result and base, result and style, style
        and base.
    """
    from rtedit.analysis.metrics import d_region
    rest = base.mean(axis=0, keepdims=True)
    out = {"base": {}, "style": {}, "result": {}, "moved_share": {}, "d_region": {}}
    for region, idx in regions.items():
        for key, x in (("base", base), ("style", style), ("result", result)):
            out[key][region] = float(np.sqrt(np.mean(np.sum((x[:, idx] - rest[:, idx]) ** 2, axis=-1))))
        way = (style[:, idx].mean(axis=0) - rest[0, idx]).reshape(-1)
        went = (result[:, idx].mean(axis=0) - rest[0, idx]).reshape(-1)
        length = np.sqrt(np.mean(way ** 2) * 3)  # RMS over the region's markers of the mean pose's move
        out["moved_share"][region] = float(went @ way / (way @ way)) if length >= SHARE_MIN else None
        out["d_region"][region] = {"result_to_base": d_region(result, base, idx),
                                   "result_to_style": d_region(result, style, idx),
                                   "style_to_base": d_region(style, base, idx)}
    return out


def edit_figures(model: MotionICA, x: np.ndarray, *, clip: int = 0, other: int = 1, align_dof: str = JAW,
                 band: int | None = None) -> dict:
    """:func:`region_figures` of an edited take (e.g. translated by :func:`translation` and replayed).

    Parameters
    ----------
    x : ndarray of shape (n_frames, n_dims)
        The edited rows of joined take ``clip`` (head's frame).
    other : int
        The take compared with (time-warped onto ``clip``'s timing).
    """
    takes = face_takes_of(model)
    b_at_a, _, label = align_takes(model, clip, other, align_dof=align_dof, band=band)
    base = takes[clip].motion.positions
    style = sample_rows(takes[other].motion.positions, b_at_a)
    out = region_figures(base, style, np.asarray(x).reshape(base.shape), analysed_regions(takes[clip].motion))
    out.update(align_signal=label, units=takes[clip].motion.units)
    return out


@dataclass(frozen=True, eq=False)
class EmotionTransfer:
    """A face take with another take's emotion, and what was measured.

    Attributes
    ----------
    motion : PointMotion
        What is written: on the kept timing, the head motion put back (and,
        with the base's timing, frames outside a chosen range as loaded).
    stabilised : PointMotion
        The result in the head's frame (what the figures measure).
    model : MotionICA
    components : tuple of int
        The emotion component(s), 0-based.
    scores : ndarray of shape (k,)
    warp : ndarray
        For each frame of the result, the matching frame of the other take.
    sources : ndarray of shape (n_frames, k)
        ``u'`` on the kept timeline.
    step : ndarray of shape (n_frames, k)
        What lambda = 1 adds to the base's sources: the interpolation
        continuum's sources at lambda are ``sources + (lambda - amount) * step``
        (0 gives the base, 1 the other take's emotion).
    figures : dict
        :func:`region_figures` plus ``align_signal``, ``timing``, ``amount``,
        ``mix_percent``, ``units``.
    """

    motion: PointMotion
    stabilised: PointMotion
    model: MotionICA
    components: tuple
    scores: np.ndarray
    warp: np.ndarray
    sources: np.ndarray
    step: np.ndarray
    figures: dict

    def summary(self) -> dict:
        """JSON-ready figures (components 1-based, as the CLI prints them)."""
        return {**summary_of(self.model, self.components, self.scores), **self.figures}


def _sample_head(head, frames: np.ndarray):
    """A take's head motion at fractional frames (slerp, linear translation)."""
    from scipy.spatial.transform import Rotation, Slerp
    t = np.clip(np.asarray(frames, dtype=np.float64), 0, head.n_frames - 1)
    rot = Slerp(np.arange(head.n_frames), Rotation.from_matrix(head.rotations))(t).as_matrix()
    tr = sample_rows(head.translations, t)
    return replace(head, rotations=rot, translations=tr, residual=sample_rows(head.residual[:, None], t)[:, 0])


def transfer_emotion(model: MotionICA, spec: TransferSpec = TransferSpec(), edited=None, *,
                     pure: bool = False) -> EmotionTransfer:
    """The second joined take's emotion component(s) on the first take (Fig. 5's mix with ``spec.amount``).

    Parameters
    ----------
    model : MotionICA
        Fitted on joined marker takes (base first, the emotion's take second).
    spec : TransferSpec
        ``components`` (``auto``: :func:`emotion_components`), ``align_dof`` (``jaw``, or ``MARKER:MARKER``;
        the skeletons' default means ``jaw``), ``timing``, ``frames``,
        ``amount`` (lambda), ``fade``, ``band``.
    edited : EditResult, optional
        Sources and features after an edit stack; default the model's own.
    pure : bool
        Rebuild from the components alone instead of keeping the base's
        PCA residual.
    """
    fd = model.data_
    takes = face_takes_of(model)
    if len(takes) < 2:
        raise EditError("an emotion transfer needs a model of two or more joined marker takes")
    if spec.learned:
        raise EditError("a style learned from a neutral (--style-neutral, --style-model) is for skeletons; for faces "
                        "join the base and the emotion's take")
    if spec.timing not in ("base", "style"):
        raise EditError(f"timing must be 'base' or 'style', not {spec.timing!r}")
    (a0, a1), (b0, b1) = fd.frame_ranges[0], fd.frame_ranges[1]
    u = model.sources_ if edited is None else edited.sources
    x = fd.x if edited is None else edited.x
    scores = style_scores(u, fd.frame_ranges)
    comps = list(emotion_components(spec.components, scores))
    b_at_a, a_at_b, label = align_takes(model, 0, 1, align_dof=spec.align_dof, band=spec.band)
    ua, ub, xa, xb = u[a0:a1], u[b0:b1], x[a0:a1], x[b0:b1]
    base, other = takes[0], takes[1]
    if spec.timing == "base":
        style_part, warp_map, offset, head = sample_rows(ub[:, comps], b_at_a), b_at_a, base.start, base.head
        style_x = sample_rows(xb, b_at_a)
    else:
        ua, xa = sample_rows(ua, a_at_b), sample_rows(xa, a_at_b)
        style_part, warp_map, offset, style_x = ub[:, comps], a_at_b, other.start, xb
        head = None if base.head is None else _sample_head(base.head, a_at_b)
    n = ua.shape[0]
    step = np.zeros_like(ua)
    step[:, comps] = amount_window(replace(spec, amount=1.0), n, offset, int(round(spec.fade * fd.fps)),
                                   "take")[:, None] * (style_part - ua[:, comps])
    u_new = ua + spec.amount * step
    x_new = model.inverse_transform(u_new) if pure else xa + (u_new - ua) @ model.mixing_.T
    shape = (n, -1, 3)
    stabilised = replace(base.motion, positions=x_new.reshape(shape))
    if spec.timing == "base":
        out = base.restore(stabilised)
    else:
        pos = stabilised.positions if head is None else head.restore(stabilised.positions)
        out = replace(base.motion, positions=pos)
    figures = region_figures(xa.reshape(shape), style_x.reshape(shape), x_new.reshape(shape),
                             analysed_regions(base.motion))
    figures.update(align_signal=label, timing=spec.timing, amount=float(spec.amount),
                   mix_percent=float(100 * spec.amount), units=base.motion.units)
    return EmotionTransfer(out, stabilised, model, tuple(comps), scores, warp_map, u_new, step, figures)


def translation(model: MotionICA, components="auto", *, source: int = 0, target: int = 1, amount: float = 1.0,
                frames: tuple | None = None, fade: float = 0.2) -> tuple:
    """Translate records that move take ``source``'s emotion toward take ``target``'s (Fig. 6).

    Each emotion component is moved by the difference of its mean level in
    the two takes (sources have unit variance, so the offset is in standard
    deviations, as :class:`~rtedit.edit.operations.Translate` counts), times
    ``amount``. Replayed on the model, the output clip ``source`` then
    speaks as before with the other take's emotion.

    Parameters
    ----------
    components : "auto" or sequence of int
        ``auto``: by the style score between the two takes (:func:`emotion_components`).

    Returns
    -------
    records : list of Translate
    components : tuple of int
    scores : ndarray of shape (k,)
        Style scores between the two takes.
    """
    fd = model.data_
    n = len(fd.frame_ranges)
    for which, i in (("source", source), ("target", target)):
        if not 0 <= i < n:
            raise EditError(f"{which} take {i + 1} does not exist (the model joins {n})")
    if source == target:
        raise EditError("translating a take to itself changes nothing: give two different takes")
    (s0, s1), (t0, t1) = fd.frame_ranges[source], fd.frame_ranges[target]
    u = model.sources_
    scores = style_scores(u, [(s0, s1), (t0, t1)])
    comps = emotion_components(components, scores)
    offsets = u[t0:t1].mean(axis=0) - u[s0:s1].mean(axis=0)
    records = [Translate(int(c), float(amount * offsets[c]), frames, fade) for c in comps]
    return records, tuple(comps), scores
