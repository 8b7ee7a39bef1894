"""What the renderer draws: point sets reconstructed on the GPU, shown as
skeletons, point clouds or meshes.

A :class:`Reconstruction` holds, on the GPU, the mean and the mixing matrix
of a set of points (the paper's ``E{x}`` and ``P A``) once; per frame only
the coefficients ``c = weights * u(t) + offsets`` (one small uniform upload,
independent of the number of points), a root offset, and — only where a
per-frame residual is kept or positions come from the CPU — one small
buffer of per-point offsets.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rtedit.motion.capsule_mesh import BONE_RADII, HEAD_RADIUS, JOINT_RADIUS
from rtedit.render.shaders import DEFAULT_DEFINES

MAX_COEFFS = DEFAULT_DEFINES["MAX_COEFFS"]

Z_UP_TO_Y_UP = np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]], dtype=np.float64)


def world_matrix(up: str = "y", offset=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Row-vector 4x4 (``p @ M``) turning ``up`` to +Y, then moving by ``offset`` (Y-up world units)."""
    m = np.eye(4)
    if up == "z":
        m = Z_UP_TO_Y_UP.copy()  # row vectors: (x, y, z) -> (x, z, -y)
    elif up != "y":
        raise ValueError(f"up axis must be 'y' or 'z', not {up!r}")
    t = np.eye(4)
    t[3, :3] = offset
    return m @ t


class Reconstruction:
    """GPU buffers for ``p_j(t) = E{x}_j + sum_i c_i(t) (P A)_{j,i} + frame_j(t) + root(t)``.

    Parameters
    ----------
    ctx : moderngl.Context
    mean : ndarray of shape (n_points, 3)
    mixing : ndarray of shape (n_points, 3, k), optional
        ``None`` for a CPU path: positions then come per frame through
        :meth:`set_frame`'s ``frame`` argument.
    per_frame : bool
        Whether a per-point buffer is uploaded each frame (residual or CPU
        positions).
    """

    def __init__(self, ctx, mean: np.ndarray, mixing: np.ndarray | None = None, *, per_frame: bool = False):
        mean = np.asarray(mean, dtype=np.float64)
        self.n_points = mean.shape[0]
        self.k = 0 if mixing is None else mixing.shape[2]
        if self.k > MAX_COEFFS:
            raise ValueError(f"at most {MAX_COEFFS} components can be drawn on the GPU, got {self.k}")
        basis = np.zeros((self.k + 1, self.n_points, 4), dtype="f4")
        basis[0, :, :3] = mean
        if mixing is not None:
            basis[1:, :, :3] = np.transpose(mixing, (2, 0, 1))
        self.basis = ctx.buffer(basis.tobytes())
        self.per_frame = per_frame
        self.frame = ctx.buffer(reserve=max(16, 16 * self.n_points)) if per_frame else ctx.buffer(reserve=16)
        self.coeffs = np.zeros(MAX_COEFFS, dtype="f4")  # the uniform array as uploaded; the first k used
        self.root = np.zeros(3, dtype="f4")
        self.world = np.eye(4, dtype="f4")
        self._frame_buf = np.zeros((self.n_points, 4), dtype="f4")

    def set_world(self, matrix: np.ndarray) -> None:
        self.world = np.asarray(matrix, dtype="f4")

    def set_frame(self, coeffs: np.ndarray | None = None, root=None, frame: np.ndarray | None = None) -> None:
        """Per-frame data: ``coeffs`` (k,), ``root`` (3,), ``frame`` (n_points, 3) if ``per_frame``."""
        if coeffs is not None:
            self.coeffs[: self.k] = coeffs
        if root is not None:
            self.root[:] = root
        if frame is not None:
            if not self.per_frame:
                raise ValueError("this reconstruction was made without a per-frame buffer")
            self._frame_buf[:, :3] = frame
            self.frame.write(self._frame_buf)

    def bind(self, program) -> None:
        self.basis.bind_to_storage_buffer(0)
        self.frame.bind_to_storage_buffer(1)
        names = _uniform_names(program)
        _set(program, names, "n_points", self.n_points)
        _set(program, names, "n_coeffs", self.k)
        if "coeffs" in names and self.k:  # (a compute shader has the same members)
            program["coeffs"].write(self.coeffs)
        _set(program, names, "use_frame_data", self.per_frame)
        _set(program, names, "root_offset", tuple(float(v) for v in self.root))
        if "world" in names:
            program["world"].write(self.world)

    def release(self) -> None:
        self.basis.release()
        self.frame.release()


def _uniform_names(program) -> frozenset:
    """The program's member names, kept on the program (``name in program`` walks them all)."""
    if not isinstance(program.extra, frozenset):
        program.extra = frozenset(program)
    return program.extra


def _set(program, names: frozenset, name: str, value) -> None:
    if name in names:
        program[name].value = value


LEFT_TINT = np.array([0.95, 0.45, 0.25])
RIGHT_TINT = np.array([0.25, 0.55, 0.95])

MARKER_GREY = np.array([0.46, 0.47, 0.50])  # a ground root's marker: the character's colour greyed
MARKER_RADIUS = 0.045  # of the body height: a marker 9 % of it across

PALETTE = {
    "base": np.array([0.62, 0.66, 0.72]),
    "style": np.array([0.45, 0.72, 0.50]),
    "result": np.array([0.93, 0.62, 0.30]),
    "component": np.array([0.70, 0.58, 0.85]),
    "interpolated": np.array([0.85, 0.55, 0.70]),
}


@dataclass
class SkeletonLayer:
    """A character: bones between joints and their parents, joints as spheres.

    Parameters
    ----------
    recon : Reconstruction
        One point per drawn joint.
    parents : ndarray of shape (n_points,)
        Parent of each drawn joint in the same numbering, -1 for the root.
    sides : ndarray of shape (n_points,)
        -1 right, 0 centre, +1 left (tints).
    height : float
        Body height in the motion's units (sets bone thickness).
    color : ndarray of shape (3,)
    head : int or None
        Index of the head joint (drawn larger).
    label : str
    ground_root : int or None
        Index in ``recon`` of a game rig's ground root (a point after the
        joints, not a joint): drawn with the ground, as a small flat marker
        on it under the root, never as a bone.
    """

    recon: Reconstruction
    parents: np.ndarray
    sides: np.ndarray
    height: float
    color: np.ndarray = field(default_factory=lambda: PALETTE["base"].copy())
    head: int | None = None
    label: str = ""
    ground_root: int | None = None

    def instance_data(self):
        """Per-bone and per-joint instance arrays."""
        h = self.height
        bones = [(p, j) for j, p in enumerate(self.parents) if p >= 0]
        colors = [self._tint(self.sides[j]) for _, j in bones]
        bone = np.zeros(len(bones), dtype=[("joints", "i4", 2), ("radii", "f4", 2), ("color", "f4", 3)])
        bone["joints"] = bones
        bone["radii"] = [(BONE_RADII[0] * h, BONE_RADII[1] * h)] * len(bones)
        bone["color"] = colors
        joint = np.zeros(len(self.parents), dtype=[("joint", "i4"), ("radius", "f4"), ("color", "f4", 3)])
        joint["joint"] = np.arange(len(self.parents))
        joint["radius"] = JOINT_RADIUS * h
        joint["color"] = [self._tint(s) * 0.85 for s in self.sides]
        if self.head is not None:
            joint["radius"][self.head] = HEAD_RADIUS * h
            joint["color"][self.head] = self.color
        return bone, joint

    def marker_data(self) -> np.ndarray:
        """The ground root's marker as one instance of the bone program (a flat shape, zero length).

        Its radius is :data:`MARKER_RADIUS` of the body height, its colour the
        character's colour greyed (muted, and still telling whose it is).
        """
        marker = np.zeros(1, dtype=[("joints", "i4", 2), ("radii", "f4", 2), ("color", "f4", 3)])
        marker["joints"] = (self.ground_root, self.ground_root)
        marker["radii"] = (MARKER_RADIUS * self.height,) * 2
        marker["color"] = 0.6 * self.color + 0.4 * MARKER_GREY
        return marker

    def _tint(self, side: int) -> np.ndarray:
        if side > 0:
            return 0.6 * self.color + 0.4 * LEFT_TINT
        if side < 0:
            return 0.6 * self.color + 0.4 * RIGHT_TINT
        return self.color


@dataclass
class PointCloudLayer:
    """Particles or markers as round point sprites coloured by height."""

    recon: Reconstruction
    size: float
    color_low: np.ndarray = field(default_factory=lambda: np.array([0.95, 0.35, 0.15]))
    color_high: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.85, 0.35]))
    height_range: tuple = (0.0, 1.0)
    label: str = ""


@dataclass
class MeshLayer:
    """A deforming triangle mesh (a face) with per-vertex normals from its one-rings."""

    recon: Reconstruction
    triangles: np.ndarray
    rings: np.ndarray
    ring_size: int
    color: np.ndarray = field(default_factory=lambda: np.array([0.86, 0.70, 0.62]))
    label: str = ""
