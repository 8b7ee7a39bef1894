"""Feature representations of skeletal motion: ``Motion`` <-> matrix ``X`` (frames x dims).

Each representation has ``encode(motion) -> X`` and
``decode(X, reference) -> Motion``; ``reference`` supplies what ``X`` does
not hold (the skeleton, the root's horizontal path, twist for points).

- ``points``: global positions of the pelvis and every joint below it
  except End Sites (:func:`~rtedit.motion.kinematics.point_joints`), with
  the pelvis's horizontal path removed (the paper's 6.2). The pelvis's
  height stays in ``X``: it is posture (a sneak is lower than a walk). A
  game rig's ground root is not a point: it keeps the reference's position.
- ``quaternions``: the local rotation of every rotating joint, four
  numbers each, sign-continuous over time.
- ``euler``: the file's rotation channels in degrees, unwrapped.
- ``expmap``: rotation vectors (axis times angle) of every rotating joint.

The rotation representations keep the reference's translations.
"""

from __future__ import annotations

import numpy as np

from rtedit.errors import MotionError
from rtedit.motion import quaternion as quat
from rtedit.motion.channels import channel_values, motion_from_channels
from rtedit.motion.kinematics import body_path, forward_kinematics, point_joints, positions
from rtedit.motion.motion import Motion
from rtedit.motion.points_inverse import rotations_from_positions

HORIZONTAL = np.array([1.0, 0.0, 1.0])


class Representation:
    """Base of the representations; subclasses set ``name`` and the two maps."""

    name = ""

    def encode(self, motion: Motion) -> np.ndarray:
        raise NotImplementedError

    def decode(self, x: np.ndarray, reference: Motion) -> Motion:
        raise NotImplementedError

    def labels(self, skeleton) -> list[str]:
        """One name per column of ``X``."""
        raise NotImplementedError

    def encode_many(self, motions: list[Motion]) -> list[np.ndarray]:
        """Encode clips that will be joined (one shared sign or branch reference)."""
        return [self.encode(m) for m in motions]

    @staticmethod
    def _check(x: np.ndarray, reference: Motion, dims: int) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        if x.shape != (reference.n_frames, dims):
            raise MotionError(f"feature matrix must have shape ({reference.n_frames}, {dims}), got {x.shape}")
        return x


class Points(Representation):
    name = "points"

    def encode(self, motion: Motion) -> np.ndarray:
        p = positions(motion)[:, point_joints(motion.skeleton)]
        p = p - (body_path(motion) * HORIZONTAL)[:, None]
        return p.reshape(motion.n_frames, -1)

    def decode(self, x: np.ndarray, reference: Motion) -> Motion:
        return rotations_from_positions(self.global_positions(x, reference), reference)

    def global_positions(self, x: np.ndarray, reference: Motion) -> np.ndarray:
        """All joints' global positions (End Sites follow their parents rigidly, a ground root stays
        where the reference has it), (F, J, 3)."""
        sk = reference.skeleton
        body = point_joints(sk)
        x = self._check(x, reference, 3 * len(body)).reshape(reference.n_frames, len(body), 3)
        g_rot, g_pos = forward_kinematics(sk, reference.rotations, reference.translations)
        out = g_pos.copy()
        out[:, body] = x + (body_path(reference) * HORIZONTAL)[:, None]
        for j in range(sk.n_joints):
            if sk.end_sites[j]:
                p = sk.parents[j]
                out[:, j] = out[:, p] + quat.rotate(g_rot[:, p], sk.offsets[j])
        return out

    def labels(self, skeleton) -> list[str]:
        return [f"{skeleton.names[j]}.{a}" for j in point_joints(skeleton) for a in "xyz"]


def _rotating(skeleton) -> list[int]:
    return [j for j in range(skeleton.n_joints) if skeleton.rotation_order(j)]


class _JointRotations(Representation):
    """A fixed number of values per rotating joint; subclasses set ``width`` and ``to_quaternions``."""

    width = 0

    def to_quaternions(self, values: np.ndarray) -> np.ndarray:
        """``(..., width)`` values to unit quaternions ``(..., 4)``."""
        raise NotImplementedError

    def decode(self, x: np.ndarray, reference: Motion) -> Motion:
        joints = _rotating(reference.skeleton)
        x = self._check(x, reference, self.width * len(joints))
        rot = reference.rotations.copy()
        rot[:, joints] = self.to_quaternions(x.reshape(reference.n_frames, len(joints), self.width))
        return reference.replace(rotations=rot)


class Quaternions(_JointRotations):
    name = "quaternions"
    width = 4

    def encode(self, motion: Motion, sign_reference: np.ndarray | None = None) -> np.ndarray:
        joints = _rotating(motion.skeleton)
        q = quat.make_continuous(motion.rotations[:, joints], sign_reference)
        return q.reshape(motion.n_frames, -1)

    def encode_many(self, motions: list[Motion]) -> list[np.ndarray]:
        joints = _rotating(motions[0].skeleton)
        reference = quat.canonical(motions[0].rotations[0, joints])
        return [self.encode(m, reference) for m in motions]

    def to_quaternions(self, values: np.ndarray) -> np.ndarray:
        return quat.normalize(values)

    def labels(self, skeleton) -> list[str]:
        return [f"{skeleton.names[j]}.{a}" for j in _rotating(skeleton) for a in "wxyz"]


class Euler(Representation):
    name = "euler"

    def encode(self, motion: Motion) -> np.ndarray:
        sk = motion.skeleton
        values = channel_values(motion)
        return values[:, self._rotation_columns(sk)]

    def decode(self, x: np.ndarray, reference: Motion) -> Motion:
        sk = reference.skeleton
        cols = self._rotation_columns(sk)
        x = self._check(x, reference, len(cols))
        values = channel_values(reference)
        values[:, cols] = x
        decoded = motion_from_channels(sk, values, reference.fps)
        return reference.replace(rotations=decoded.rotations)

    @staticmethod
    def _rotation_columns(sk) -> list[int]:
        cols, col = [], 0
        for chans in sk.channels:
            for c in chans:
                if c.endswith("rotation"):
                    cols.append(col)
                col += 1
        return cols

    def labels(self, skeleton) -> list[str]:
        return [f"{skeleton.names[j]}:{c}" for j in range(skeleton.n_joints)
                for c in skeleton.channels[j] if c.endswith("rotation")]


class ExpMap(_JointRotations):
    name = "expmap"
    width = 3

    def encode(self, motion: Motion) -> np.ndarray:
        joints = _rotating(motion.skeleton)
        q = quat.make_continuous(motion.rotations[:, joints])
        r = quat.log(q)
        # Keep rotation vectors continuous: near 180 degrees log() flips to the antipode.
        r = _continuous_rotvec(r)
        return r.reshape(motion.n_frames, -1)

    def to_quaternions(self, values: np.ndarray) -> np.ndarray:
        return quat.exp(values)

    def labels(self, skeleton) -> list[str]:
        return [f"{skeleton.names[j]}.r{a}" for j in _rotating(skeleton) for a in "xyz"]


def _continuous_rotvec(r: np.ndarray) -> np.ndarray:
    """Choose, frame by frame, the equivalent rotation vector nearest the previous one.

    ``r`` and ``r - 2 pi r/|r|`` describe the same rotation.
    """
    r = r.copy()
    for t in range(1, r.shape[0]):
        n = np.linalg.norm(r[t], axis=-1, keepdims=True)
        unit = r[t] / np.maximum(n, 1e-12)
        alt = r[t] - 2 * np.pi * unit
        better = np.linalg.norm(alt - r[t - 1], axis=-1) < np.linalg.norm(r[t] - r[t - 1], axis=-1)
        r[t] = np.where(better[..., None], alt, r[t])
    return r


REPRESENTATIONS = {cls.name: cls for cls in (Points, Quaternions, Euler, ExpMap)}


def get(name: str) -> Representation:
    """The representation called ``name`` (points, quaternions, euler, expmap)."""
    try:
        return REPRESENTATIONS[name]()
    except KeyError:
        raise MotionError(f"unknown representation {name!r}; choose one of "
                          f"{', '.join(REPRESENTATIONS)}") from None
