"""The capsule figure of a skeleton as geometry: which joints are drawn, their sides, and the mesh.

The renderer draws a skeleton as capsules (a cylinder per bone, a sphere per
joint, the head larger); :func:`capsule_mesh` builds the same figure as one
triangle mesh in the rest pose, each vertex bound to one joint, so that a
file format with skinning (USD) shows the skeleton as a figure. Sizes are
fractions of the body height (:data:`BONE_RADII`, :data:`JOINT_RADIUS`,
:data:`HEAD_RADIUS`).
"""

from __future__ import annotations

import numpy as np

from rtedit.motion.kinematics import point_joints
from rtedit.motion.roles import SIDES, name_key, rest_points, roles_of

BONE_RADII = (0.021, 0.015)  # a bone's radius at its parent and at its child, of the body height
JOINT_RADIUS = 0.024
HEAD_RADIUS = 0.062


def cylinder(segments: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """A unit open cylinder along +Y (radius 1, y in [0, 1]) as triangles.

    Returns
    -------
    positions, normals : ndarray of shape (6 * segments, 3)
    """
    a = np.linspace(0, 2 * np.pi, segments + 1)
    ring = np.stack([np.cos(a), np.zeros_like(a), np.sin(a)], -1)
    tris_p, tris_n = [], []
    for i in range(segments):
        p00, p01 = ring[i], ring[i + 1]
        p10, p11 = ring[i] + [0, 1, 0], ring[i + 1] + [0, 1, 0]
        n0, n1 = ring[i], ring[i + 1]
        tris_p += [p00, p10, p11, p00, p11, p01]
        tris_n += [n0, n0, n1, n0, n1, n1]
    return np.array(tris_p, dtype="f4"), np.array(tris_n, dtype="f4")


def ground_root(skeleton) -> int | None:
    """The skeleton's root when it lies above the pelvis (a game rig's ``joint_Root``), else ``None``.

    It is not part of the body: it is drawn as a small marker on the ground
    (:attr:`~rtedit.render.layers.SkeletonLayer.ground_root`), never as a
    bone, and no capsule size, camera framing or body height counts it.
    """
    pelvis = roles_of(skeleton).get("pelvis") or 0
    return 0 if pelvis != 0 and not skeleton.end_sites[0] else None


def skeleton_topology(skeleton):
    """Drawn joints (End Sites and a ground root above the pelvis left out), their parents and sides, and the head.

    A game rig's static ``joint_Root`` is not part of the body: drawn, it would
    be a bone from the origin to the hips, and it would size every capsule
    (it is drawn as a marker on the ground instead, see :func:`ground_root`).

    Returns
    -------
    joints : ndarray of int
        Skeleton indices of the drawn joints.
    parents : ndarray of int
        Parent of each drawn joint, in drawn numbering.
    sides : ndarray of int
        +1 left, -1 right, 0 centre (:func:`joint_sides`).
    head : int or None
    """
    roles = roles_of(skeleton)
    joints = point_joints(skeleton)
    index = {int(j): k for k, j in enumerate(joints)}
    parents = []
    for j in joints:
        p = skeleton.parents[j]
        while p >= 0 and int(p) not in index:
            p = skeleton.parents[p]
        parents.append(index.get(int(p), -1))
    head = roles.get("head")
    return joints, np.array(parents), joint_sides(skeleton)[joints], index.get(head) if head is not None else None


def joint_sides(skeleton) -> np.ndarray:
    """The side of every joint: +1 left, -1 right, 0 centre, shape (n_joints,).

    A joint is on the side of the role chain it belongs to
    (:func:`~rtedit.motion.roles.roles_of`), whatever the rig calls it:

    - at or below a side's role joint (``left_hip``, ``left_clavicle``,
      ``left_wrist``...), the side of the nearest such role above it
      (fingers, toes, twist joints);
    - the pelvis, the spine, neck and head and every joint above them: centre;
    - otherwise, above role joints of one side only (CMU's ``LHipJoint``
      between the pelvis and ``LeftUpLeg``): that side; of both: centre.

    Only a joint no role speaks for (an eye on the head; every joint when
    the skeleton has no roles) takes its side from its name
    (:func:`~rtedit.motion.roles.name_key`).
    """
    roles = roles_of(skeleton)
    parents = skeleton.parents
    n = skeleton.n_joints
    mark = np.zeros(n, dtype=int)
    centre = np.zeros(n, dtype=bool)
    for role, j in roles.joints.items():
        side = role.split("_", 1)[0]
        if side in SIDES:
            mark[j] = 1 if side == "left" else -1
        else:
            centre[j] = True
    nearest = mark.copy()  # the side of the nearest side role at or above (parents come first)
    for j in range(n):
        if not nearest[j] and parents[j] >= 0:
            nearest[j] = nearest[parents[j]]
    under = np.zeros(n, dtype=int)  # bit 1: a left role at or below, bit 2: a right one
    for j in range(n - 1, -1, -1):
        under[j] |= 1 if mark[j] > 0 else 2 if mark[j] < 0 else 0
        if parents[j] >= 0:
            under[parents[j]] |= under[j]
            centre[parents[j]] |= centre[j]
    out = np.zeros(n, dtype=int)
    for j in range(n):
        if nearest[j]:
            out[j] = nearest[j]
        elif centre[j] or under[j] == 3:
            out[j] = 0
        elif under[j]:
            out[j] = 1 if under[j] == 1 else -1
        else:
            side = name_key(skeleton.names[j])[0]
            out[j] = 1 if side == "left" else -1 if side == "right" else 0
    return out


def sphere(rings: int = 6, segments: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """A unit sphere as a latitude-longitude quad mesh (poles as fans of triangles).

    Returns
    -------
    points : ndarray of shape (2 + (rings - 1) * segments, 3)
    faces : ndarray of shape (rings * segments, 4) of int
        Counter-clockwise seen from outside; a triangle repeats its last index.
    """
    lat = np.linspace(0, np.pi, rings + 1)[1:-1]
    lon = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    ring = np.stack([np.sin(lat)[:, None] * np.cos(lon), np.cos(lat)[:, None] * np.ones_like(lon),
                     np.sin(lat)[:, None] * np.sin(lon)], -1).reshape(-1, 3)
    points = np.concatenate([[[0.0, 1.0, 0.0]], ring, [[0.0, -1.0, 0.0]]])
    bottom = len(points) - 1
    faces = []
    for s in range(segments):
        n = (s + 1) % segments
        faces.append((1 + s, 0, 1 + n, 1 + n))
        for r in range(rings - 2):
            a, b = 1 + r * segments, 1 + (r + 1) * segments
            faces.append((a + s, a + n, b + n, b + s))
        last = 1 + (rings - 2) * segments
        faces.append((last + s, last + n, bottom, bottom))
    return points, np.array(faces)


def capsule_mesh(skeleton, height: float, *, segments: int = 12) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The capsule figure in the rest pose (every rotation the identity) as one mesh.

    Each drawn joint (:func:`skeleton_topology`) is a sphere, each bone a
    tapered tube from the parent's sphere to the child's; a tube is bound to
    its parent joint, a sphere to its joint, with weight one. The spheres
    come first, in the order of the joints, then the tubes, in the order of
    their child joints.

    Parameters
    ----------
    height : float
        Body height in the skeleton's units (sets the radii).

    Returns
    -------
    points : ndarray of shape (n_points, 3)
        Rest-pose positions, the skeleton's units.
    faces : ndarray of shape (n_faces, 4) of int
        Quads, counter-clockwise seen from outside (a triangle repeats an index).
    joints : ndarray of shape (n_points,) of int
        The skeleton joint each point is bound to.
    """
    rest = rest_points(skeleton)
    joints, parents, _, head = skeleton_topology(skeleton)
    ball, ball_faces = sphere(segments=segments)
    radii = np.full(len(joints), JOINT_RADIUS * height)
    if head is not None:
        radii[head] = HEAD_RADIUS * height
    balls = rest[joints][:, None] + radii[:, None, None] * ball  # (n_drawn, n_ball, 3)
    child = np.flatnonzero(parents >= 0)
    bone_parents = joints[parents[child]]
    tubes = _tubes(rest[bone_parents], rest[joints[child]], segments, BONE_RADII[0] * height, BONE_RADII[1] * height)
    tube_faces = np.array([(segments + s, segments + (s + 1) % segments, (s + 1) % segments, s)
                           for s in range(segments)])
    starts = len(joints) * len(ball) + 2 * segments * np.arange(len(child))
    faces = np.concatenate([(ball_faces + len(ball) * np.arange(len(joints))[:, None, None]).reshape(-1, 4),
                            (tube_faces + starts[:, None, None]).reshape(-1, 4)])
    bound = np.concatenate([np.repeat(joints, len(ball)), np.repeat(bone_parents, 2 * segments)])
    return np.concatenate([balls.reshape(-1, 3), tubes.reshape(-1, 3)]), faces, bound


def _tubes(a: np.ndarray, b: np.ndarray, segments: int, ra: float, rb: float) -> np.ndarray:
    """Two rings of ``segments`` points around each segment a-b (radius ``ra`` at a, ``rb`` at b).

    Parameters
    ----------
    a, b : ndarray of shape (n_bones, 3)

    Returns
    -------
    ndarray of shape (n_bones, 2 * segments, 3)
    """
    axis = b - a
    length = np.linalg.norm(axis, axis=1, keepdims=True)
    y = np.where(length > 0, axis / np.where(length > 0, length, 1.0), (0.0, 1.0, 0.0))
    helper = np.where(np.abs(y[:, :1]) < 0.9, (1.0, 0.0, 0.0), (0.0, 0.0, 1.0))
    x = np.cross(y, helper)
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    z = np.cross(x, y)
    angle = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    ring = np.cos(angle)[:, None, None] * x + np.sin(angle)[:, None, None] * z  # (segments, n_bones, 3)
    ring = ring.transpose(1, 0, 2)
    return np.concatenate([a[:, None] + ra * ring, b[:, None] + rb * ring], axis=1)
