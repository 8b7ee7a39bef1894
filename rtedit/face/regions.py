"""Face regions of a marker set, and the mouth signal that times speech.

C3D and TRC files carry marker names but no regions. Markers named as
rtedit's layout names them (the files of ``rtedit demo face``) take the
layout's regions (:attr:`rtedit.face.layout.MarkerLayout.regions`: mouth,
upper lip, lower lip, jaw, brows, eyelids, cheeks, forehead and the stable
markers), so the region metrics (``d_region``, Eq. 5) and the removal of
head motion work on them as on the takes made in Python.

The jaw opening (the chin's distance to the nose bone, or for a user's
markers the jaw or lower-lip marker whose distance to the stable or upper
markers varies most) rises and falls once per syllable; dynamic time
warping on it aligns two takes of one sentence spoken at different tempi
(the face's counterpart of the thigh angle for gaits). Distances between
markers do not change with the head's rigid motion, so the signal needs no
head frame.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from rtedit.errors import MotionError
from rtedit.motion.point_motion import PointMotion

MATCH_SHARE = 0.5   # share of the marker names that must be the layout's for its regions to be used
JAW = "jaw"          # the default mouth signal
JAW_PAIRS = (("Chin_C", "NoseBone_C"), ("ChinFront_C", "NoseBridge_C"), ("LowerLip_C", "UpperLip_C"))


def face_regions(names) -> dict:
    """The built-in layout's regions for markers named as it names them (``{}`` for other names).

    Parameters
    ----------
    names : sequence of str

    Returns
    -------
    dict of str to tuple of int
        Indices into ``names``; regions no marker falls in are left out.
    """
    from rtedit.face.layout import default_layout
    layout = default_layout()
    names = [str(n) for n in names]
    where = {n: i for i, n in enumerate(layout.names)}
    if not names or sum(n in where for n in names) < MATCH_SHARE * len(names):
        return {}
    out = {}
    for region, members in layout.regions.items():
        wanted = {layout.names[i] for i in members}
        idx = tuple(i for i, n in enumerate(names) if n in wanted)
        if idx:
            out[region] = idx
    return out


def face_marker_vertices(names) -> np.ndarray | None:
    """Vertices of the built-in face under markers of these names, or ``None`` when they are not on it.

    Markers named as rtedit's layout names them sit on its vertices; the 68
    landmarks of an OpenFace track (``LM00`` .. ``LM67``) on the face's
    Multi-PIE landmark vertices.
    """
    from rtedit.face.ict import load_default_face
    from rtedit.face.layout import default_layout
    from rtedit.io.openface import LANDMARK_NAMES
    names = tuple(str(n) for n in names)
    layout = default_layout()
    if names and all(n in layout.names for n in names):
        return np.array([layout.vertices[layout.index(n)] for n in names])
    if names == LANDMARK_NAMES:
        return np.asarray(load_default_face().landmarks_multipie68)
    return None


def with_face_regions(points: PointMotion) -> PointMotion:
    """``points`` with the layout's regions when it has none and its markers bear the layout's names."""
    if points.kind != "markers" or points.regions:
        return points
    regions = face_regions(points.names)
    return replace(points, regions=regions) if regions else points


def with_stable(points: PointMotion, stable) -> PointMotion:
    """``points`` with a ``stable`` region: given names or indices, or ``"auto"`` (the least-moving markers)."""
    from rtedit.face.head_motion import STABLE_REGION, stable_markers
    idx = stable_markers(points, "auto" if stable in (None, "auto") else stable)
    return replace(points, regions={**points.regions, STABLE_REGION: idx})


def _pair(points: PointMotion, spec: str) -> tuple:
    a, sep, b = spec.partition(":")
    if not sep or not a.strip() or not b.strip():
        raise MotionError(f"mouth signal {spec!r}: give 'jaw' or two marker names as MARKER:MARKER")
    out = []
    for name in (a.strip(), b.strip()):
        if name not in points.names:
            raise MotionError(f"mouth signal {spec!r}: no marker named {name!r}")
        out.append(points.names.index(name))
    return tuple(out)


def jaw_markers(points: PointMotion) -> tuple:
    """The two markers whose distance is the jaw opening, ``(lower, upper)`` indices.

    The layout's chin and nose bone when present; else, over the ``jaw``
    and ``lower_lip`` markers, the one whose distance to the centroid of
    the ``stable`` (else ``upper_lip``, ``forehead`` or ``brows``) markers
    varies most, paired with the upper marker nearest that centroid.
    """
    for lower, upper in JAW_PAIRS:
        if lower in points.names and upper in points.names:
            return points.names.index(lower), points.names.index(upper)
    regions = points.regions
    low = sorted(set(regions.get("jaw", ())) | set(regions.get("lower_lip", ())))
    up = next((list(regions[r]) for r in ("stable", "upper_lip", "forehead", "brows") if regions.get(r)), [])
    if not low or not up:
        raise MotionError("no jaw signal: the markers have no jaw or lower-lip region and no stable or upper "
                          "markers; name two markers as --align-dof LOWER:UPPER")
    x = points.positions
    centre = np.nanmean(x[:, up], axis=1)
    with np.errstate(invalid="ignore"):
        spread = np.nanstd(np.linalg.norm(x[:, low] - centre[:, None], axis=-1), axis=0)
    lower = low[int(np.nanargmax(spread))]
    upper = up[int(np.nanargmin(np.nanmean(np.linalg.norm(x[:, up] - centre[:, None], axis=-1), axis=0)))]
    return lower, upper


def mouth_signal(points: PointMotion, spec: str = JAW) -> tuple:
    """The signal two takes are time-warped on.

    Parameters
    ----------
    spec : str
        ``jaw`` (:func:`jaw_markers`) or ``MARKER:MARKER`` (their distance).

    Returns
    -------
    signal : ndarray of shape (n_frames,)
        Gaps filled by linear interpolation.
    label : str
        What the signal is, e.g. ``jaw opening (Chin_C to NoseBone_C)``.
    """
    if spec == JAW:
        i, j = jaw_markers(points)
        label = f"jaw opening ({points.names[i]} to {points.names[j]})"
    else:
        i, j = _pair(points, spec)
        label = f"distance {points.names[i]} to {points.names[j]}"
    d = np.linalg.norm(points.positions[:, i] - points.positions[:, j], axis=-1)
    bad = np.isnan(d)
    if bad.all():
        raise MotionError(f"the {label} is never seen")
    if bad.any():
        t = np.arange(d.size)
        d[bad] = np.interp(t[bad], t[~bad], d[~bad])
    return d, label
