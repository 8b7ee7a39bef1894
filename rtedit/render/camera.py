"""An orbit camera (yaw, pitch, distance; zoom) that frames whatever it is given.

World space is Y-up; Z-up data are turned by the ``world`` matrix of their
layer. Angles in degrees.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

PRESETS = {"three-quarter": (35.0, 12.0), "front": (0.0, 5.0), "side": (90.0, 5.0), "back": (180.0, 5.0),
           "top": (0.0, 80.0)}


@dataclass(frozen=True)
class Camera:
    """Looks at ``target`` from ``distance`` along yaw (about +Y, from +Z) and pitch."""

    target: tuple = (0.0, 1.0, 0.0)
    distance: float = 4.0
    yaw: float = 35.0
    pitch: float = 12.0
    fov: float = 35.0
    near_share: float = 0.01

    @property
    def position(self) -> np.ndarray:
        y, p = np.radians(self.yaw), np.radians(self.pitch)
        offset = np.array([np.sin(y) * np.cos(p), np.sin(p), np.cos(y) * np.cos(p)]) * self.distance
        return np.asarray(self.target, dtype=np.float64) + offset

    def view(self) -> np.ndarray:
        """Row-vector look-at matrix (pyrr's convention), computed directly: it runs every frame."""
        eye = self.position
        fx, fy, fz = forward = (np.asarray(self.target, dtype=np.float64) - eye) / self.distance
        sx, sz = -fz, fx  # forward x world up (0, 1, 0)
        n = max(float(np.hypot(sx, sz)), 1e-12)
        sx, sz = sx / n, sz / n
        side = np.array([sx, 0.0, sz])
        up = np.array([-sz * fy, sz * fx - sx * fz, sx * fy])  # side x forward
        m = np.eye(4)
        m[:3, 0], m[:3, 1], m[:3, 2] = side, up, -forward
        m[3, :3] = -eye @ m[:3, :3]
        return m

    def projection(self, aspect: float) -> np.ndarray:
        near, far = self.distance * self.near_share, self.distance * 50.0
        f = 1.0 / np.tan(np.radians(self.fov) / 2)
        m = np.zeros((4, 4))
        m[0, 0], m[1, 1] = f / aspect, f
        m[2, 2], m[2, 3] = (far + near) / (near - far), -1.0
        m[3, 2] = 2 * far * near / (near - far)
        return m

    def view_projection(self, aspect: float) -> np.ndarray:
        """Column-major for GL (pyrr's row-vector convention: ``p @ view @ proj``)."""
        return self.view() @ self.projection(aspect)

    def project(self, points: np.ndarray, width: int, height: int) -> np.ndarray:
        """Pixel coordinates (x right, y down) of world points, shape (..., 2)."""
        p = np.concatenate([points, np.ones(points.shape[:-1] + (1,))], axis=-1)
        clip = p @ self.view_projection(width / height)
        ndc = clip[..., :3] / clip[..., 3:4]
        return np.stack([(ndc[..., 0] + 1) * 0.5 * width, (1 - ndc[..., 1]) * 0.5 * height], axis=-1)

    def zoom(self, factor: float) -> Camera:
        return replace(self, distance=max(self.distance * factor, 1e-6))


def fit(points: np.ndarray, *, yaw: float = 35.0, pitch: float = 12.0, fov: float = 35.0, aspect: float = 16 / 9,
        fill: float = 0.7) -> Camera:
    """A camera that shows ``points`` (any shape ending in 3) at ``fill`` of the view height.

    Works for any unit (inches, centimetres, metres): only the points' own
    extent matters. Degenerate input (one point) gets a unit-sized view.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    p = p[np.all(np.isfinite(p), axis=1)]
    if p.size == 0:
        return Camera()
    if p.shape[0] > 5000:  # particle clouds: a few strays must not shrink the view
        lo, hi = np.percentile(p, 1, axis=0), np.percentile(p, 99, axis=0)
    else:
        lo, hi = p.min(axis=0), p.max(axis=0)
    center = (lo + hi) / 2
    extent = hi - lo
    tall = max(extent[1], 1e-9)
    wide = max(np.hypot(extent[0], extent[2]), 1e-9)
    size = max(tall, wide / aspect, 1e-3 * max(extent.max(), 1.0))
    distance = (size / fill) / 2 / np.tan(np.radians(fov) / 2) + wide / 2
    return Camera(tuple(center), float(distance), yaw, pitch, fov)
