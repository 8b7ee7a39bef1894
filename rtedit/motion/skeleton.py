"""The joint hierarchy of a character."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rtedit.errors import MotionError

POSITION_CHANNELS = ("Xposition", "Yposition", "Zposition")
ROTATION_CHANNELS = ("Xrotation", "Yrotation", "Zrotation")


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Skeleton:
    """Joint names, parents, rest offsets and each joint's channel layout.

    Parameters
    ----------
    names : tuple of str, length n_joints
    parents : ndarray of shape (n_joints,)
        Index of each joint's parent, ``-1`` for the root. Parents come
        before their children.
    offsets : ndarray of shape (n_joints, 3)
        Rest offset of each joint from its parent, in the file's units.
    channels : tuple of tuple of str
        Each joint's channels as the file lists them (``"Zrotation"``, ...);
        End Sites have none.
    end_sites : tuple of bool
        Which joints are BVH End Sites (no channels, no name in the file).
    """

    names: tuple
    parents: np.ndarray
    offsets: np.ndarray
    channels: tuple
    end_sites: tuple = field(default=None)

    def __post_init__(self):
        names = tuple(str(n) for n in self.names)
        parents = np.asarray(self.parents, dtype=np.int64).reshape(-1)
        offsets = np.asarray(self.offsets, dtype=np.float64)
        n = len(names)
        if parents.shape != (n,) or offsets.shape != (n, 3) or len(self.channels) != n:
            raise MotionError(
                f"skeleton arrays disagree: {n} names, parents {parents.shape}, "
                f"offsets {offsets.shape} (expected ({n}, 3)), {len(self.channels)} channel lists")
        if n == 0:
            raise MotionError("a skeleton needs at least one joint")
        if parents[0] != -1 or np.any(parents[1:] < 0):
            raise MotionError("joint 0 must be the only root (parent -1)")
        bad = np.nonzero(parents[1:] >= np.arange(1, n))[0]
        if bad.size:
            j = int(bad[0]) + 1
            raise MotionError(f"joint {names[j]!r} comes before its parent (index {parents[j]})")
        if len(set(names)) != n:
            dup = next(x for x in names if names.count(x) > 1)
            raise MotionError(f"joint name {dup!r} appears twice")
        channels = tuple(tuple(c) for c in self.channels)
        for name, ch in zip(names, channels):
            for c in ch:
                if c not in POSITION_CHANNELS + ROTATION_CHANNELS:
                    raise MotionError(f"joint {name!r}: unknown channel {c!r}")
        end_sites = tuple(bool(e) for e in (self.end_sites or (False,) * n))
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "parents", _readonly(parents))
        object.__setattr__(self, "offsets", _readonly(offsets))
        object.__setattr__(self, "channels", channels)
        object.__setattr__(self, "end_sites", end_sites)

    @property
    def n_joints(self) -> int:
        return len(self.names)

    @property
    def n_channels(self) -> int:
        return sum(len(c) for c in self.channels)

    def index(self, name: str) -> int:
        """Index of the joint called ``name`` (a clear error if absent)."""
        try:
            return self.names.index(name)
        except ValueError:
            raise MotionError(f"no joint named {name!r} in the skeleton") from None

    def find(self, *candidates: str) -> int | None:
        """Index of the first of ``candidates`` present, compared case-insensitively."""
        lower = [n.lower() for n in self.names]
        for c in candidates:
            if c.lower() in lower:
                return lower.index(c.lower())
        return None

    def rotation_order(self, j: int) -> str:
        """Axis letters of joint ``j``'s rotation channels in file order, e.g. ``"ZYX"``."""
        return "".join(c[0] for c in self.channels[j] if c.endswith("rotation"))

    def position_axes(self, j: int) -> str:
        """Axis letters of joint ``j``'s position channels, e.g. ``"XYZ"``."""
        return "".join(c[0] for c in self.channels[j] if c.endswith("position"))

    @property
    def has_position(self) -> np.ndarray:
        """Boolean mask of shape (n_joints,): joints with position channels."""
        return np.array([bool(self.position_axes(j)) for j in range(self.n_joints)])

    def children(self, j: int) -> list[int]:
        return [int(c) for c in np.nonzero(self.parents == j)[0]]

    def descendants(self, j: int) -> list[int]:
        """All joints below ``j``, in skeleton order."""
        inside = np.zeros(self.n_joints, dtype=bool)
        inside[j] = True
        for k in range(j + 1, self.n_joints):
            inside[k] = inside[self.parents[k]]
        inside[j] = False
        return [int(k) for k in np.nonzero(inside)[0]]

    @property
    def body_joints(self) -> np.ndarray:
        """Indices of the joints that are not End Sites."""
        return np.array([j for j in range(self.n_joints) if not self.end_sites[j]], dtype=np.int64)

    def same_topology(self, other: "Skeleton") -> str | None:
        """``None`` when both have the same names and tree, else the first difference."""
        for j in range(max(self.n_joints, other.n_joints)):
            if j >= self.n_joints or j >= other.n_joints:
                extra = (other if j >= self.n_joints else self).names[j]
                return f"joint {extra!r} (index {j}) exists in only one skeleton"
            if self.names[j] != other.names[j] or self.parents[j] != other.parents[j]:
                return (f"joint {j} differs: {self.names[j]!r} (parent {self.parents[j]}) "
                        f"vs {other.names[j]!r} (parent {other.parents[j]})")
        return None
