"""Style transfer against ground truth: how far a result's posture moved from the base toward the truth.

When a set of clips holds the same content in many styles (Bandai-Namco's
``run`` and ``walk`` in fifteen styles), a transfer of the ``walk`` style
onto the ``normal`` run can be compared with the run actually performed in
that style. The posture descriptor ``d`` of a motion is the mean over frames
of its body joints' positions relative to the pelvis, turned into the
body's heading frame (heading 0, :mod:`rtedit.motion.facing`) and divided
by body height; the share of the way a result went is

``share = 1 - |d(result) - d(truth)| / |d(base) - d(truth)|``

(1 at the truth, 0 at the base; negative when the result moved away). The
baseline a transfer is held against adds the exact constant posture
difference of the two style clips to the base,
``d(base) + d(walk_S) - d(walk_normal)``.

Posture is only part of a style: the same share is computed per phase of
the gait cycle (phase 0 at each start of a left-foot contact, rising
linearly to 1 at the next), on the descriptor of each of ``n_bins`` phase
bins. There the baseline still adds one constant offset to every bin.

Only the body counts: a game rig's ground root (Bandai's ``joint_Root``,
static at the origin in most clips and carrying the path in others) is the
body's path, not a joint of the body (:func:`rtedit.motion.kinematics.rigid_bones`).
"""

from __future__ import annotations

import numpy as np

from rtedit.errors import MotionError
from rtedit.motion import facing
from rtedit.motion.contacts import SIDES, foot_contacts, foot_quality
from rtedit.motion.kinematics import body_height, body_path, knee_flexion, positions, rigid_bones, trunk_lean
from rtedit.motion.motion import Motion
from rtedit.motion.roles import roles_of

N_BINS = 10
PATH_TOLERANCE = 0.001     # of body height: the largest move of the result's path over the ground off the base's
CONTACT_TOLERANCE = 0.02   # of body height, above the base's ankle, for a planted ankle (foot_contacts' height_tol)


def body_joints(motion: Motion) -> np.ndarray:
    """The joints the descriptor is made of: the pelvis and every joint below it (End Sites too).

    Returns
    -------
    ndarray of shape (n_body,) of int
    """
    sk = motion.skeleton
    pelvis = roles_of(sk).require("pelvis", purpose="to measure posture")[0]
    below = rigid_bones(sk)
    below[pelvis] = True
    return np.flatnonzero(below)


def posture_frames(motion: Motion, joints: np.ndarray | None = None) -> np.ndarray:
    """Each frame's joint positions relative to the pelvis, in the heading frame, over body height.

    Parameters
    ----------
    joints : ndarray of shape (n_body,) of int, optional
        Default :func:`body_joints`.

    Returns
    -------
    ndarray of shape (n_frames, n_body, 3)
        Y up, the body facing +Z on every frame.
    """
    p = positions(motion)
    sk = motion.skeleton
    joints = body_joints(motion) if joints is None else np.asarray(joints, dtype=int)
    pelvis = roles_of(sk, p[0]).require("pelvis", purpose="to measure posture")[0]
    h = facing.headings_from_positions(sk, p)
    rel = p[:, joints] - p[:, pelvis, None]
    c, s = np.cos(h)[:, None], np.sin(h)[:, None]
    # Turn by -heading about +Y: the forward direction (sin h, 0, cos h) goes to +Z.
    x = c * rel[..., 0] - s * rel[..., 2]
    z = s * rel[..., 0] + c * rel[..., 2]
    return np.stack([x, rel[..., 1], z], axis=-1) / body_height(sk, p)


def descriptor(motion: Motion, joints: np.ndarray | None = None) -> np.ndarray:
    """The posture descriptor ``d``: :func:`posture_frames` averaged over frames.

    Returns
    -------
    ndarray of shape (n_body, 3)
    """
    return posture_frames(motion, joints).mean(axis=0)


def contact_starts(contacts: np.ndarray) -> np.ndarray:
    """Frames where a contact begins (a planted frame after a free one), shape (n_starts,).

    A clip that opens in contact does not count its first frame: the contact
    began before the clip did.
    """
    c = np.asarray(contacts, dtype=bool)
    return np.flatnonzero(c[1:] & ~c[:-1]) + 1


def gait_phase(motion: Motion, side: str = "Left") -> np.ndarray:
    """The phase of the gait cycle on every frame, from one foot's contacts.

    Phase 0 at each start of a contact of ``side``'s foot
    (:func:`rtedit.motion.contacts.foot_contacts`), rising linearly to 1 at
    the next. Before the first start and after the last the phase carries on
    at the rate of the nearest whole cycle, wrapping at 1.

    Returns
    -------
    ndarray of shape (n_frames,)
        In [0, 1).

    Raises
    ------
    MotionError
        When the foot starts a contact fewer than twice (no whole cycle).
    """
    p = positions(motion)
    starts = contact_starts(foot_contacts(motion.skeleton, p, motion.fps)[side])
    if starts.size < 2:
        raise MotionError(f"the {side.lower()} foot starts {starts.size} contact(s); a gait phase needs "
                          f"two (a whole cycle)")
    t = np.arange(motion.n_frames, dtype=np.float64)
    cycles = np.interp(t, starts, np.arange(starts.size, dtype=np.float64))
    first, last = starts[1] - starts[0], starts[-1] - starts[-2]
    cycles = np.where(t < starts[0], (t - starts[0]) / first, cycles)
    cycles = np.where(t > starts[-1], starts.size - 1 + (t - starts[-1]) / last, cycles)
    return np.mod(cycles, 1.0)


def phase_bins(phase: np.ndarray, n_bins: int = N_BINS) -> np.ndarray:
    """Which of ``n_bins`` equal phase bins each frame falls in, shape (n_frames,) of int."""
    return np.minimum((np.asarray(phase) * n_bins).astype(int), n_bins - 1)


def phase_descriptors(motion: Motion, n_bins: int = N_BINS, joints: np.ndarray | None = None,
                      phase: np.ndarray | None = None) -> np.ndarray:
    """The posture descriptor of each phase bin of the gait cycle.

    Parameters
    ----------
    phase : ndarray of shape (n_frames,), optional
        Default :func:`gait_phase` of the motion's left foot.

    Returns
    -------
    ndarray of shape (n_bins, n_body, 3)
        A bin no frame falls in is NaN.
    """
    frames = posture_frames(motion, joints)
    bins = phase_bins(gait_phase(motion) if phase is None else phase, n_bins)
    out = np.full((n_bins,) + frames.shape[1:], np.nan)
    for b in range(n_bins):
        if np.any(bins == b):
            out[b] = frames[bins == b].mean(axis=0)
    return out


def share(result: np.ndarray, base: np.ndarray, truth: np.ndarray) -> float:
    """``1 - |result - truth| / |base - truth|``, the norm over every coordinate.

    Parameters
    ----------
    result, base, truth : ndarray of one shape
        Descriptors: (n_body, 3), or (n_bins, n_body, 3) for the whole gait cycle.

    Returns
    -------
    float
        1 at the truth, 0 at the base, negative further away than the base.
        NaN when base and truth are the same.
    """
    gap = float(np.linalg.norm(np.asarray(base) - truth))
    return 1.0 - float(np.linalg.norm(np.asarray(result) - truth)) / gap if gap > 0 else float("nan")


def bin_shares(result: np.ndarray, base: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """:func:`share` in each phase bin on its own.

    Parameters
    ----------
    result, base, truth : ndarray of shape (n_bins, n_body, 3)

    Returns
    -------
    ndarray of shape (n_bins,)
    """
    return np.array([share(r, b, t) for r, b, t in zip(result, base, truth)])


def baseline(base: np.ndarray, walk_style: np.ndarray, walk_neutral: np.ndarray) -> np.ndarray:
    """The base with the exact constant posture difference of the style clips added.

    Parameters
    ----------
    base : ndarray of shape (n_body, 3) or (n_bins, n_body, 3)
    walk_style, walk_neutral : ndarray of shape (n_body, 3)
        Whole-clip descriptors: the offset is one constant for every phase.
    """
    return np.asarray(base) + (np.asarray(walk_style) - walk_neutral)


def lean_and_knee(motion: Motion) -> dict:
    """Mean trunk lean and knee flexion, degrees: ``{"lean": ..., "knee": ...}``."""
    p = positions(motion)
    return {"lean": float(trunk_lean(motion.skeleton, p).mean()),
            "knee": float(knee_flexion(motion.skeleton, p).mean())}


def moved_share(result: float, base: float, truth: float) -> float:
    """``(result - base) / (truth - base)`` of one figure: 1 at the truth, negative the other way, NaN if equal."""
    gap = truth - base
    return float((result - base) / gap) if gap != 0 else float("nan")


def kept(base: Motion, result: Motion) -> dict:
    """Whether a result keeps the base's frame count, path and foot contacts.

    The path is the pelvis's over the ground (the horizontal part of
    :func:`rtedit.motion.kinematics.body_path`): it may move off the base's
    by :data:`PATH_TOLERANCE` of body height. Its height is posture (a
    style that bends the knees lowers the body) and is only reported. A contact is kept
    when, through every contact frame of the base, the result's ankle is at
    most :data:`CONTACT_TOLERANCE` of body height above the base's (higher,
    :func:`rtedit.motion.contacts.foot_contacts` would not find it planted)
    and the feet slide within :func:`rtedit.motion.contacts.foot_quality`'s limits.

    Returns
    -------
    dict
        ``frames``, ``path``, ``contacts`` (bool each); ``path_error``,
        ``pelvis_drop`` (the mean lowering of the pelvis) and ``contact_lift``
        (body heights), ``slide`` and ``slide_limit`` (file units per second).
    """
    out = {"frames": result.n_frames == base.n_frames}
    if not out["frames"]:
        return {**out, "path": False, "contacts": False, "path_error": float("nan"),
                "pelvis_drop": float("nan"), "contact_lift": float("nan"), "slide": float("nan"),
                "slide_limit": float("nan")}
    pb, pr = positions(base), positions(result)
    sk = base.skeleton
    h = body_height(sk, pb)
    moved = body_path(result) - body_path(base)
    path_error = float(np.linalg.norm(moved[:, [0, 2]], axis=-1).max() / h)
    contacts = foot_contacts(sk, pb, base.fps)
    roles = roles_of(sk, pb[0])
    lift = 0.0
    for side in SIDES:
        a = roles.require(f"{side.lower()}_ankle", purpose="to check foot contacts")[0]
        c = contacts[side]
        if c.any():
            lift = max(lift, float((pr[c, a, 1] - pb[c, a, 1]).max() / h))
    q = foot_quality(sk, pb, pr, base.fps)
    out.update(path=path_error <= PATH_TOLERANCE,
               contacts=bool(lift <= CONTACT_TOLERANCE and q["slide"] <= q["slide_limit"]),
               path_error=path_error, pelvis_drop=float(-moved[:, 1].mean() / h), contact_lift=lift,
               slide=q["slide"], slide_limit=q["slide_limit"])
    return out


def evaluate(base: Motion, truth: Motion, walk_style: Motion, walk_neutral: Motion, results: dict,
             n_bins: int = N_BINS) -> dict:
    """One style against its ground truth: every way's result and the baseline.

    Parameters
    ----------
    base : Motion
        The content in neutral style (the tiled normal run).
    truth : Motion
        The same content performed in the style.
    walk_style, walk_neutral : Motion
        The style's source clips (the other content in the style and in neutral).
    results : dict of str to Motion or None
        Each way's transferred result, on the base's frames and skeleton;
        ``None`` for a way not yet available.

    Returns
    -------
    dict
        ``base``, ``truth``, ``walk_style``, ``walk_neutral`` (each
        :func:`lean_and_knee`), ``baseline``
        (``{"share", "phase_share", "bin_shares"}``) and ``ways``: per name,
        ``None`` or ``{"share", "phase_share", "bin_shares", "lean", "knee",
        "moved"`` (:func:`moved_share` of lean and knee) ``, "toward"`` (each
        moved the truth's way, dict of bool) ``, "kept"`` (:func:`kept`) ``}``.
    """
    joints = body_joints(base)
    d_base, d_truth = descriptor(base, joints), descriptor(truth, joints)
    d_ws, d_wn = descriptor(walk_style, joints), descriptor(walk_neutral, joints)
    base_phase = gait_phase(base)
    p_base = phase_descriptors(base, n_bins, joints, base_phase)
    p_truth = phase_descriptors(truth, n_bins, joints)
    lk_base, lk_truth = lean_and_knee(base), lean_and_knee(truth)
    p_line = baseline(p_base, d_ws, d_wn)
    out = {"base": lk_base, "truth": lk_truth,
           "walk_style": lean_and_knee(walk_style), "walk_neutral": lean_and_knee(walk_neutral),
           "baseline": {"share": share(baseline(d_base, d_ws, d_wn), d_base, d_truth),
                        "phase_share": share(p_line, p_base, p_truth),
                        "bin_shares": bin_shares(p_line, p_base, p_truth)},
           "ways": {}}
    for name, result in results.items():
        if result is None:
            out["ways"][name] = None
            continue
        # The result keeps the base's timing: its phase is the base's.
        p_res = phase_descriptors(result, n_bins, joints, base_phase if result.n_frames == base.n_frames else None)
        lk = lean_and_knee(result)
        moved = {k: moved_share(lk[k], lk_base[k], lk_truth[k]) for k in ("lean", "knee")}
        out["ways"][name] = {
            "share": share(descriptor(result, joints), d_base, d_truth),
            "phase_share": share(p_res, p_base, p_truth),
            "bin_shares": bin_shares(p_res, p_base, p_truth),
            **lk,
            "moved": moved,
            "toward": {k: bool(moved[k] > 0) for k in ("lean", "knee")},
            "kept": kept(base, result)}
    return out


# A time-varying transfer, to hold against the constant offset: the style clips' posture
# difference per phase of the gait cycle, added to the base at the base's own phase.


def phase_offsets(walk_style: Motion, walk_neutral: Motion, n_bins: int = N_BINS,
                  joints: np.ndarray | None = None, n_components: int | None = None, seed: int = 0) -> np.ndarray:
    """The style clips' posture difference in each phase bin of the gait cycle.

    ``phase_descriptors(walk_style) - phase_descriptors(walk_neutral)``; with
    ``n_components``, only what the style components carry: the two clips'
    :func:`posture_frames` are joined and decomposed (:class:`rtedit.decompose.MotionICA`),
    the style components picked by their scores (the ``auto`` rule), and
    the difference is that of their sources per bin, mixed back.

    Returns
    -------
    ndarray of shape (n_bins, n_body, 3)
    """
    if n_components is None:
        return (phase_descriptors(walk_style, n_bins, joints) - phase_descriptors(walk_neutral, n_bins, joints))
    from rtedit.decompose.ica import MotionICA
    from rtedit.decompose.style_scores import auto_components, style_scores
    fn, fs = (posture_frames(m, joints) for m in (walk_neutral, walk_style))
    shape = fn.shape[1:]
    x = np.concatenate([fn.reshape(len(fn), -1), fs.reshape(len(fs), -1)])
    model = MotionICA(n_components, random_state=seed).fit(x)
    ranges = ((0, len(fn)), (len(fn), len(x)))
    comps = list(auto_components(style_scores(model.sources_, ranges)))
    un, us = model.sources_[:len(fn), comps], model.sources_[len(fn):, comps]
    bn, bs = phase_bins(gait_phase(walk_neutral), n_bins), phase_bins(gait_phase(walk_style), n_bins)
    out = np.zeros((n_bins, model.mixing_.shape[0]))
    for b in range(n_bins):
        if np.any(bn == b) and np.any(bs == b):
            out[b] = (us[bs == b].mean(0) - un[bn == b].mean(0)) @ model.mixing_[:, comps].T
    return out.reshape((n_bins,) + shape)


def offsets_at(offsets: np.ndarray, phase: np.ndarray) -> np.ndarray:
    """Per-bin offsets at every frame's phase, linear between bin centres and round the cycle.

    Parameters
    ----------
    offsets : ndarray of shape (n_bins, ...)
    phase : ndarray of shape (n_frames,)

    Returns
    -------
    ndarray of shape (n_frames, ...)
    """
    n_bins = offsets.shape[0]
    x = np.asarray(phase) * n_bins - 0.5
    i = np.floor(x).astype(int)
    f = (x - i).reshape((-1,) + (1,) * (offsets.ndim - 1))
    return offsets[i % n_bins] * (1 - f) + offsets[(i + 1) % n_bins] * f


def offset_positions(base: Motion, offsets: np.ndarray, joints: np.ndarray | None = None) -> np.ndarray:
    """The base's global joint positions with posture offsets added in its heading frame.

    The offsets are pelvis-relative, so a posture that bends the knees
    would lift the feet: each frame the body is lowered (or raised) by the
    offset's height at the base's lower ankle, so the supporting foot stays
    where the base's was. The pelvis's horizontal path is the base's.

    Parameters
    ----------
    offsets : ndarray of shape (n_frames, n_body, 3)
        In :func:`posture_frames`' units (body heights, heading frame).

    Returns
    -------
    ndarray of shape (n_frames, n_joints, 3)
        For :func:`rtedit.edit.postprocess.finish` (bone lengths, filter, feet).
    """
    p = positions(base)
    sk = base.skeleton
    joints = body_joints(base) if joints is None else np.asarray(joints, dtype=int)
    o = np.asarray(offsets, dtype=np.float64) * body_height(sk, p)
    h = facing.headings_from_positions(sk, p)
    c, s = np.cos(h)[:, None], np.sin(h)[:, None]
    world = np.stack([c * o[..., 0] + s * o[..., 2], o[..., 1], -s * o[..., 0] + c * o[..., 2]], axis=-1)
    roles = roles_of(sk, p[0])
    ankles = [int(np.flatnonzero(joints == roles.require(f"{side}_ankle", purpose="to keep the feet down")[0])[0])
              for side in ("left", "right")]
    lower = np.argmin(p[:, [joints[a] for a in ankles], 1], axis=1)
    drop = world[np.arange(len(p)), np.asarray(ankles)[lower], 1]
    world[..., 1] -= drop[:, None]
    out = p.copy()
    out[:, joints] += world
    return out
