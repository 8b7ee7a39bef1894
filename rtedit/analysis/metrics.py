"""The paper's numeric interpretation of components (4.3) and its comparison of
representations (4.2).

- ``d_emotion`` per component over pairs of motions after DTW alignment.
- ``d_region`` (Eq. 4) between reconstructions from two component subsets,
  and the influence of each component on a region (Eq. 5).
- A table of reconstruction error, bone-length drift and jerk of the
  component motions for points, quaternions, Euler angles and expmap.
"""

from __future__ import annotations

import numpy as np

from rtedit.decompose.style_scores import auto_components, spread_ratios, style_scores
from rtedit.motion.dtw import warping_path
from rtedit.motion.kinematics import point_joints

REGIONS = ("legs", "arms", "spine and head")


def skeleton_regions(skeleton) -> dict[str, list[int]]:
    """Joint indices of each region, found by role (End Sites excluded).

    Legs: each hip, the joints between the pelvis and it (a CMU
    ``LHipJoint``) and all below it. Arms: each clavicle (else shoulder),
    the joints between the spine and it, and all below. Spine and head:
    the other joints below the pelvis. The pelvis itself is in none.
    """
    from rtedit.motion.roles import roles_of
    roles = roles_of(skeleton)
    pelvis = roles.get("pelvis")
    head_path = set()
    j = roles.get("head")
    while j is not None and j >= 0:
        head_path.add(j)
        j = int(skeleton.parents[j])

    def limb(top: int | None) -> set:
        if top is None:
            return set()
        out = {top} | set(skeleton.descendants(top))
        j = int(skeleton.parents[top])
        while j >= 0 and j != pelvis and j not in head_path:
            out.add(j)
            j = int(skeleton.parents[j])
        return out

    legs = limb(roles.get("left_hip")) | limb(roles.get("right_hip"))
    arms = set()
    for side in ("left", "right"):
        top = roles.get(f"{side}_clavicle")
        arms |= limb(top if top is not None else roles.get(f"{side}_shoulder"))
    rest = set(skeleton.descendants(pelvis)) - legs - arms if pelvis is not None else set()
    body = set(int(j) for j in point_joints(skeleton))
    return {"legs": sorted(legs & body), "arms": sorted(arms & body), "spine and head": sorted(rest & body)}


def regions_of(data) -> dict[str, np.ndarray]:
    """Point indices (rows of the position array) of each region.

    Skeletons: legs, arms, spine and head (by joint role, End Sites
    excluded). Markers: the file's own regions (a face's mouth, upper lip,
    lower lip, jaw, brows, eyelids, cheeks, forehead: rtedit's layout or an
    NPZ's own) but the ``stable`` markers, which only fix the head's frame.
    """
    if data.representation == "markers":
        return {k: np.array(v) for k, v in data.reference.regions.items() if k != "stable" and len(v)}
    sk = data.reference.skeleton
    row = {int(j): k for k, j in enumerate(point_joints(sk))}
    return {region: np.array([row[j] for j in joints], dtype=np.int64)
            for region, joints in skeleton_regions(sk).items()}


def _region_points(model, x: np.ndarray) -> np.ndarray:
    """Positions per frame and body point (End Sites excluded), shape (n_frames, n_points, 3)."""
    fd = model.data_
    if fd.representation in ("points", "markers"):
        return x.reshape(x.shape[0], -1, 3)
    from rtedit.motion.kinematics import positions
    return positions(fd.decode(x))[:, point_joints(fd.reference.skeleton)]


def d_region(xa: np.ndarray, xb: np.ndarray, points: np.ndarray) -> float:
    """Eq. 4: RMS over frames and region points of the distance between two reconstructions.

    Parameters
    ----------
    xa, xb : ndarray of shape (n_frames, n_points, 3)
    points : ndarray of int
    """
    diff = xa[:, points] - xb[:, points]
    return float(np.sqrt(np.mean(np.sum(diff ** 2, axis=-1))))


def subset_reconstruction(model, subset) -> np.ndarray:
    """``E{x} + P A u`` over a subset of components (the paper's x_A), shape (n_frames, n_dims)."""
    subset = list(subset)
    if not subset:
        return np.broadcast_to(model.mean_, model.sources_.shape[:1] + model.mean_.shape).copy()
    return model.component_matrix(subset)


def region_influence(model, points: np.ndarray, emotion: tuple = ()) -> np.ndarray:
    """Eq. 5: ``d(x_{E+{i}}, x_all) - d(x_E, x_all)`` for every component ``i``.

    Returns
    -------
    ndarray of shape (k,)
    """
    k = model.n_components_
    x_all = _region_points(model, model.reconstruction())
    base = d_region(_region_points(model, subset_reconstruction(model, emotion)), x_all, points)
    out = np.zeros(k)
    for i in range(k):
        subset = sorted(set(emotion) | {i})
        out[i] = d_region(_region_points(model, subset_reconstruction(model, subset)), x_all, points) - base
    return out


def d_emotion(model, pairs: list[tuple[int, int]]) -> np.ndarray:
    """RMS difference per component between paired clips after DTW alignment (4.3.1).

    Parameters
    ----------
    pairs : list of (clip index, clip index)
        Pairs of joined clips with the same content and different style.
        Each pair is aligned by multivariate DTW on its sources.

    Returns
    -------
    ndarray of shape (k,)
    """
    u = model.sources_
    total = np.zeros(model.n_components_)
    count = 0
    for a, b in pairs:
        (a0, a1), (b0, b1) = model.data_.frame_ranges[a], model.data_.frame_ranges[b]
        ua, ub = u[a0:a1], u[b0:b1]
        path = warping_path(ua, ub)
        total += np.sum((ua[path[:, 0]] - ub[path[:, 1]]) ** 2, axis=0)
        count += path.shape[0]
    return np.sqrt(total / max(count, 1))


def component_table(model) -> list[dict]:
    """Per component: explained variance, style score, spread ratio, d_emotion, region influence.

    Style columns need two joined clips; region influence uses the ``auto``
    style components as the emotion subset ``E``.
    """
    fd = model.data_
    k = model.n_components_
    rows = [{"component": i + 1, "explained_variance": float(model.explained_variance_[i])} for i in range(k)]
    emotion: tuple = ()
    if len(fd.frame_ranges) >= 2:
        scores = style_scores(model.sources_, fd.frame_ranges)
        spread = spread_ratios(model.sources_, fd.frame_ranges)
        pairs = [(i, i + 1) for i in range(0, len(fd.frame_ranges) - 1, 2)]
        emo = d_emotion(model, pairs)
        emotion = auto_components(scores)
        for i in range(k):
            rows[i].update(style_score=float(scores[i]), spread_ratio=float(spread[i]), d_emotion=float(emo[i]),
                           style=i in emotion)
    if fd.representation != "raw":
        for region, pts in regions_of(fd).items():
            if len(pts):
                infl = region_influence(model, pts, tuple(e for e in emotion))
                for i in range(k):
                    rows[i][f"d_region[{region}]"] = float(infl[i])
    return rows


def representation_table(motions, k: int = 5, seed: int = 0) -> list[dict]:
    """The paper's 4.2 comparison on given clips: one row per representation.

    Columns: ``reconstruction_error`` (mean joint distance of the pure
    reconstruction from the prepared clips, share of body height),
    ``bone_length_drift`` (mean relative std of bone lengths over the
    component motions), ``jerk`` (mean third derivative of joint positions
    of the component motions, body heights per s^3).
    """
    from rtedit.decompose.ica import MotionICA
    from rtedit.decompose.prepare import join
    from rtedit.motion.kinematics import body_height, bone_lengths, positions
    rows = []
    for name in ("points", "quaternions", "euler", "expmap"):
        fd = join(list(motions), representation=name)
        model = MotionICA(k, representation=name, random_state=seed).fit(fd)
        ref = fd.reference
        sk = ref.skeleton
        truth = positions(ref)
        h = body_height(sk, truth)
        recon = fd.positions(model.reconstruction())
        err = float(np.mean(np.linalg.norm(recon - truth, axis=-1)) / h)
        rest = np.linalg.norm(sk.offsets, axis=-1)
        ok = rest > 1e-9
        drift, jerk = [], []
        for i in range(k):
            p = fd.positions(model.component_matrix([i]))
            lengths = bone_lengths(sk, p)[:, ok]
            drift.append(np.mean(lengths.std(axis=0) / rest[ok]))
            d3 = np.diff(p, n=3, axis=0) * ref.fps ** 3
            jerk.append(np.mean(np.linalg.norm(d3, axis=-1)) / h)
        rows.append({"representation": name, "reconstruction_error": err,
                     "bone_length_drift": float(np.mean(drift)), "jerk": float(np.mean(jerk)),
                     "explained_variance": float(model.explained_variance_.sum())})
    return rows
