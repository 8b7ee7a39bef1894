"""Tracks: motions and models made drawable, frame by frame.

- :class:`MotionTrack` (CPU path): forward kinematics in numpy, joint
  positions uploaded each frame (31 joints: a few hundred bytes).
- :class:`ModelTrack` (GPU path): a points-representation or point-data
  model; the mean and mixing matrix go to the GPU once and each frame sends
  only the component coefficients (and the root offset). With
  ``keep_residual`` the per-frame PCA residual is uploaded as well (it is
  per-frame data); without it the view shows the pure reconstruction
  ``E{x} + P A u'``, which is the default for particles.

Frames may be fractional (video resampling): coefficients, root offsets and
CPU positions are interpolated linearly.

A game rig's ground root (:func:`ground_root`) is not one of the body's
points: both paths upload it after the drawn joints, for the marker drawn on
the ground under it, and leave it out of :meth:`Track.positions_at` (what
cameras frame and labels avoid).
"""

from __future__ import annotations

import numpy as np

from rtedit.motion.capsule_mesh import ground_root, joint_sides, skeleton_topology  # noqa: F401
from rtedit.motion.kinematics import body_path, height, point_joints, positions
from rtedit.render.layers import PALETTE, PointCloudLayer, Reconstruction, SkeletonLayer, world_matrix


def _lerp_rows(x: np.ndarray, t: float) -> np.ndarray:
    t = float(np.clip(t, 0, x.shape[0] - 1))
    i = int(np.floor(t))
    j = min(i + 1, x.shape[0] - 1)
    a = t - i
    if a == 0.0:
        return x[i]
    return x[i] * (1 - a) + x[j] * a


class Track:
    """Base of the tracks: ``n_frames``, ``fps``, ``layer``, ``set_frame``, ``positions_at``."""

    layer = None
    n_frames = 0
    fps = 30.0
    up = "y"
    current = 0.0  # the frame last drawn
    offset = np.zeros(3)  # world placement, set by place()

    def set_frame(self, t: float) -> None:
        raise NotImplementedError

    def positions_at(self, t: float) -> np.ndarray:
        """World positions (Y-up, placed) of the drawn points at frame ``t``, shape (n_points, 3)."""
        raise NotImplementedError

    def center_at(self, t: float) -> np.ndarray:
        """Centroid of :meth:`positions_at` (what a following camera tracks), shape (3,)."""
        return self.positions_at(t).mean(axis=0)

    def ground_root_at(self, t: float) -> np.ndarray | None:
        """World position (placed) of the skeleton's ground root at frame ``t``, shape (3,); ``None`` without one.

        Not one of :meth:`positions_at`'s points: the marker drawn on the
        ground under it frames nothing and sizes nothing.
        """
        return None

    def sample_positions(self, count: int = 24) -> np.ndarray:
        """World positions at ``count`` frames spread over the clip (for framing a camera)."""
        frames = np.linspace(0, self.n_frames - 1, min(count, self.n_frames))
        return np.stack([self.positions_at(t) for t in frames])

    def place(self, offset) -> None:
        """Move the track in world space (side-by-side layouts)."""
        self.offset = np.asarray(offset, dtype=np.float64)
        self._placed = world_matrix(self.up, self.offset)
        self.layer.recon.set_world(self._placed)

    def _matrix(self, t: float) -> np.ndarray:
        """Row-vector world matrix at frame ``t`` (the same for every frame unless a track turns)."""
        return self._placed

    def _world(self, p: np.ndarray, t: float) -> np.ndarray:
        return np.concatenate([p, np.ones(p.shape[:-1] + (1,))], axis=-1) @ self._matrix(t)


class CpuTrack(Track):
    """Positions computed in numpy (``self.points``, frames x points x 3), uploaded each frame.

    Their per-frame centroids are kept too, so that a following camera costs
    O(1) per frame rather than a pass over every point. A skeleton's ground
    root (``self.ground``, frames x 3) is uploaded after them, as the one
    extra point of the reconstruction.
    """

    points: np.ndarray
    ground: np.ndarray | None = None

    def set_frame(self, t: float) -> None:
        self.layer.recon.set_frame(frame=_lerp_rows(self._uploaded, t))

    def ground_root_at(self, t: float) -> np.ndarray | None:
        if self.ground is None:
            return None
        return self._world(_lerp_rows(self.ground, t), t)[:3]

    def positions_at(self, t: float) -> np.ndarray:
        return self._world(_lerp_rows(self.points, t), t)[:, :3]

    def center_at(self, t: float) -> np.ndarray:
        return self._world(_lerp_rows(self._centroids, t), t)[:3]

    def _set_points(self, points: np.ndarray, ground: np.ndarray | None = None) -> None:
        self.points = points
        self.ground = ground
        self._centroids = points.mean(axis=1)
        self._uploaded = points if ground is None else np.concatenate([points, ground[:, None]], axis=1)


def cloud_layer(recon: Reconstruction, samples: np.ndarray, point_size: float | None, label: str) -> PointCloudLayer:
    """A point-cloud layer sized and coloured from sample positions (frames x points x 3)."""
    extent = float(np.ptp(samples.reshape(-1, 3), axis=0).max())
    low, high = np.percentile(samples[..., 1], [2, 98])
    n_points = samples.shape[1]
    size = point_size if point_size is not None else extent / max(60.0, 2.0 * n_points ** 0.5)
    return PointCloudLayer(recon, size, height_range=(float(low), float(high)), label=label)


class MotionTrack(CpuTrack):
    """A skeletal motion through the CPU path."""

    def __init__(self, ctx, motion, *, label: str = "", color=None, up: str = "y"):
        self.motion = motion
        self.up = up
        self.n_frames, self.fps = motion.n_frames, motion.fps
        joints, parents, sides, head = skeleton_topology(motion.skeleton)
        root = ground_root(motion.skeleton)
        p = positions(motion)
        self._set_points(p[:, joints], None if root is None else p[:, root])
        recon = Reconstruction(ctx, np.zeros((self._uploaded.shape[1], 3)), per_frame=True)
        self.layer = SkeletonLayer(recon, parents, sides, height(motion),
                                   PALETTE["base"] if color is None else np.asarray(color), head, label,
                                   ground_root=None if root is None else len(joints))
        self.place((0.0, 0.0, 0.0))
        self.set_frame(0)


class ModelTrack(Track):
    """A fitted model drawn through the GPU path.

    Parameters
    ----------
    model : MotionICA
        Fitted on ``points`` (skeletons) or ``markers`` (point data).
    components : sequence of int, optional
        Show only these components (Eq. 3 / 8: a component motion); default all.
    weights, offsets : ndarray of shape (k,), optional
        Live edits: ``c = weights * u(t) + offsets``.
    keep_residual : bool
        Upload the per-frame PCA residual so the view equals the data
        (skeletons); off for the pure reconstruction.
    sources : ndarray of shape (n_frames, k), optional
        Sources to play (edited ones); default the model's.
    frames : (start, stop), optional
        Play only these rows of the model (one clip of a joined model);
        ``sources`` then covers just those rows.
    turn : (angles, pivot), optional
        Show a prepared clip where its file has it: frame ``t`` is turned
        by ``-angles[t]`` radians about the vertical through ``pivot``,
        undoing the preparation's facing (``PreparedClip.turned_by`` about
        the prepared clip's first root position), as the processed result
        is. Without it the view shows the prepared (turned) clip.
    """

    def __init__(self, ctx, model, *, components=None, weights=None, offsets=None, keep_residual: bool = False,
                 sources=None, frames=None, label: str = "", color=None, up: str = "y",
                 point_size: float | None = None, turn=None):
        fd = model.data_
        if fd.representation not in ("points", "markers"):
            raise ValueError(f"the GPU path draws point-based models, not {fd.representation!r}")
        self.model = model
        self.up = up
        self.k = model.n_components_
        rows = slice(*(frames or (0, fd.n_frames)))
        self.sources = model.sources_[rows] if sources is None else np.asarray(sources)
        self.n_frames, self.fps = self.sources.shape[0], fd.fps
        self.weights = np.ones(self.k) if weights is None else np.asarray(weights, dtype=np.float64)
        self.offsets = np.zeros(self.k) if offsets is None else np.asarray(offsets, dtype=np.float64)
        self.mask = np.zeros(self.k)
        self.mask[list(range(self.k)) if components is None else list(components)] = 1.0
        self.rows = (rows.start, rows.stop)
        n_points = getattr(fd, "n_particles", None) or model.mean_.shape[0] // 3
        cols = slice(0, 3 * n_points)  # the positions (particles' decomposed attributes follow them)
        mean = model.mean_[cols].reshape(n_points, 3)
        mixing = model.mixing_[cols].reshape(n_points, 3, self.k)
        residual = None
        if keep_residual:
            residual = (fd.x - model.reconstruction())[rows, cols].reshape(-1, n_points, 3)
        self._flat = (model.mean_[cols], model.mixing_[cols])  # the uploaded points' mean and mixing, flat (CPU)
        self._n_body = n_points
        if fd.representation == "points":
            # The model's points are the drawn joints (point_joints). A game rig's ground root is not
            # one of them: with the per-frame residual it is uploaded after them, for its marker, where
            # the reference has it (no component moves it); without, it is not drawn.
            ref = fd.reference
            joints, parents, sides, head = skeleton_topology(ref.skeleton)
            row = {int(j): i for i, j in enumerate(point_joints(ref.skeleton))}
            uploaded = [row[int(j)] for j in joints]
            mean, mixing = mean[uploaded], mixing[uploaded]
            residual = None if residual is None else residual[:, uploaded]
            self._n_body = len(joints)
            root = ground_root(ref.skeleton) if residual is not None else None
            if root is not None:
                path = body_path(ref)[rows] * np.array([1.0, 0.0, 1.0])
                mean = np.concatenate([mean, np.zeros((1, 3))])
                mixing = np.concatenate([mixing, np.zeros((1, 3, self.k))])
                residual = np.concatenate([residual, (positions(ref)[rows, root] - path)[:, None]], axis=1)
            self._flat = (mean.reshape(-1), mixing.reshape(-1, self.k))
        else:
            kept = self._kept_points()
            mean, mixing = mean[kept], mixing[kept]
            residual = None if residual is None else residual[:, kept]
            self._flat = (mean.reshape(-1), mixing.reshape(-1, self.k))
            self._n_body = mean.shape[0]
        self.residual = residual
        # The centroid is linear in the coefficients too: O(k) per frame for a following camera.
        body = slice(0, self._n_body)
        self._centroid_basis = (mean[body].mean(axis=0), mixing[body].mean(axis=0),
                                None if residual is None else residual[:, body].mean(axis=1))
        if fd.representation == "points":
            recon = Reconstruction(ctx, mean, mixing, per_frame=keep_residual)
            self.root = body_path(ref)[rows] * np.array([1.0, 0.0, 1.0])
            self.layer = SkeletonLayer(recon, parents, sides, height(ref),
                                       PALETTE["component"] if color is None else np.asarray(color), head, label,
                                       ground_root=None if root is None else self._n_body)
        else:
            self.root = np.zeros((self.n_frames, 3))
            samples = fd.x[:, cols].reshape(fd.n_frames, n_points, 3)[:, kept]
            self.layer = self._point_layer(ctx, mean, mixing, samples, point_size, label)
        self._turn = None
        if turn is not None:
            angles = np.unwrap(np.asarray(turn[0], dtype=np.float64).reshape(-1))  # frames interpolate
            if angles.shape[0] != self.n_frames:
                raise ValueError(f"turn has {angles.shape[0]} angles for {self.n_frames} frames")
            pivot = np.asarray(turn[1], dtype=np.float64) * np.array([1.0, 0.0, 1.0])
            self._turn = (angles[:, None], pivot)
        self.place((0.0, 0.0, 0.0))
        self.set_frame(0)

    def _kept_points(self) -> slice:
        """The points of a point-data model drawn: all (particle thumbnails override it)."""
        return slice(None)

    def _point_layer(self, ctx, mean, mixing, samples, point_size, label):
        """The layer of a point-data model (markers): a point cloud (particles override it)."""
        recon = Reconstruction(ctx, mean, mixing, per_frame=self.residual is not None)
        return cloud_layer(recon, samples, point_size, label)

    def _matrix(self, t: float) -> np.ndarray:
        if self._turn is None:
            return self._placed
        angles, pivot = self._turn
        a = -float(_lerp_rows(angles, t)[0])
        c, s = np.cos(a), np.sin(a)
        m = np.eye(4)
        m[0, 0], m[0, 2], m[2, 0], m[2, 2] = c, -s, s, c  # row vectors: +Z turns towards +X for a > 0
        m[3, :3] = pivot - pivot @ m[:3, :3]
        return m @ self._placed

    def coefficients(self, t: float) -> np.ndarray:
        """``c(t) = mask * (weights * u(t) + offsets)``, shape (k,)."""
        return self.mask * (self.weights * _lerp_rows(self.sources, t) + self.offsets)

    def set_frame(self, t: float) -> None:
        if self._turn is not None:
            self.layer.recon.set_world(self._matrix(t))
        self.layer.recon.set_frame(self.coefficients(t), _lerp_rows(self.root, t),
                                   None if self.residual is None else _lerp_rows(self.residual, t))

    def _points_at(self, t: float) -> np.ndarray:
        """Every uploaded point at frame ``t``, unplaced: what the GPU reconstructs, (n_uploaded, 3)."""
        mean, mixing = self._flat
        p = (mean + mixing @ self.coefficients(t)).reshape(-1, 3)
        if self.residual is not None:
            p = p + _lerp_rows(self.residual, t)
        return p + _lerp_rows(self.root, t)

    def positions_at(self, t: float) -> np.ndarray:
        return self._world(self._points_at(t)[: self._n_body], t)[:, :3]

    def ground_root_at(self, t: float) -> np.ndarray | None:
        if self.layer.ground_root is None:
            return None
        return self._world(self._points_at(t)[self._n_body], t)[:3]

    def center_at(self, t: float) -> np.ndarray:
        mean, mixing, residual = self._centroid_basis
        p = mean + mixing @ self.coefficients(t) + _lerp_rows(self.root, t)
        if residual is not None:
            p = p + _lerp_rows(residual, t)
        return self._world(p, t)[:3]


class PointsTrack(CpuTrack):
    """Marker or particle positions through the CPU path (gaps filled over time)."""

    def __init__(self, ctx, points, *, label: str = "", up: str = "y", point_size: float | None = None):
        from rtedit.decompose.features import fill_gaps
        self.up = up
        self._set_points(fill_gaps(points.positions))
        self.n_frames, self.fps = points.n_frames, points.fps
        self.layer = self._point_layer(ctx, points, point_size, label)
        self.place((0.0, 0.0, 0.0))
        self.set_frame(0)


    def _point_layer(self, ctx, points, point_size, label):
        """The layer for ``points``: a point cloud (particles override it)."""
        recon = Reconstruction(ctx, np.zeros((points.n_points, 3)), per_frame=True)
        return cloud_layer(recon, self.points, point_size, label)


class MeshTrack(Track):
    """A deforming mesh whose vertices are one linear map of the components per frame.

    Parameters
    ----------
    mean : ndarray of shape (n_vertices, 3)
    mixing : ndarray of shape (n_vertices, 3, k)
        For a face: the RBF map from markers to vertices times the marker
        model's mixing matrix (the whole chain is linear, the paper's 7.1).
    sources : ndarray of shape (n_frames, k)
    triangles : ndarray of shape (n_triangles, 3)
    """

    def __init__(self, ctx, mean, mixing, sources, triangles, *, fps: float = 30.0, label: str = "",
                 up: str = "y", color=None):
        from rtedit.render.geometry import mesh_rings
        from rtedit.render.layers import MeshLayer
        self.up = up
        self.mean = np.asarray(mean, dtype=np.float64)
        self.mixing = np.asarray(mixing, dtype=np.float64)
        self.sources = np.asarray(sources, dtype=np.float64)
        self.weights = np.ones(self.mixing.shape[2])
        self.n_frames, self.fps = self.sources.shape[0], fps
        rings, ring_size = mesh_rings(triangles, self.mean.shape[0])
        recon = Reconstruction(ctx, self.mean, self.mixing)
        kwargs = {} if color is None else {"color": np.asarray(color)}
        self.layer = MeshLayer(recon, np.asarray(triangles, dtype=np.int32), rings, ring_size, label=label, **kwargs)
        self.place((0.0, 0.0, 0.0))
        self.set_frame(0)

    def set_frame(self, t: float) -> None:
        self.layer.recon.set_frame(self.weights * _lerp_rows(self.sources, t), np.zeros(3))

    def positions_at(self, t: float) -> np.ndarray:
        c = self.weights * _lerp_rows(self.sources, t)
        return self._world(self.mean + np.tensordot(self.mixing, c, axes=(2, 0)), t)[:, :3]
