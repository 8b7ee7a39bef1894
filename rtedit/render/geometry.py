"""Unit meshes for instancing (the cylinder from :mod:`rtedit.motion.capsule_mesh`, a quad) and mesh topology for the shaders."""

from __future__ import annotations

import numpy as np

from rtedit.motion.capsule_mesh import cylinder  # noqa: F401 (the renderer's bone instance)


def ground_marker(segments: int = 32, ring: float = 0.62, dot: float = 0.3) -> tuple[np.ndarray, np.ndarray]:
    """A flat target in the XZ plane (y = 0), as triangles facing up: a ring and a dot.

    The ring runs from radius ``ring`` to 1, the dot from 0 to ``dot``; every
    normal is +Y, so it shades as the flat thing it is.

    Returns
    -------
    positions, normals : ndarray of shape (9 * segments, 3)
    """
    a = np.linspace(0, 2 * np.pi, segments + 1)
    circle = np.stack([np.cos(a), np.zeros_like(a), np.sin(a)], -1)
    tris = []
    for i in range(segments):
        c0, c1 = circle[i], circle[i + 1]
        tris += [ring * c0, c0, c1, ring * c0, c1, ring * c1, np.zeros(3), dot * c0, dot * c1]
    p = np.array(tris, dtype="f4")
    n = np.tile(np.array([0.0, 1.0, 0.0], dtype="f4"), (len(p), 1))
    return p, n


def quad() -> np.ndarray:
    """Two triangles covering [-1, 1]^2, shape (6, 2)."""
    return np.array([(-1, -1), (1, -1), (1, 1), (-1, -1), (1, 1), (-1, 1)], dtype="f4")


def mesh_rings(triangles: np.ndarray, n_vertices: int) -> tuple[np.ndarray, int]:
    """Each vertex's one-ring in order around it, for per-vertex normals in the shader.

    Parameters
    ----------
    triangles : ndarray of shape (n_triangles, 3)
        Counter-clockwise vertex indices.

    Returns
    -------
    rings : ndarray of int32, shape (n_vertices * (ring_size + 1),)
        Per vertex: the count (negative for an open ring at a boundary), then
        the neighbours.
    ring_size : int
    """
    succ: list[dict] = [{} for _ in range(n_vertices)]
    for a, b, c in np.asarray(triangles, dtype=int):
        succ[a][b] = c
        succ[b][c] = a
        succ[c][a] = b
    rings = []
    for v in range(n_vertices):
        nxt = succ[v]
        if not nxt:
            rings.append((0, []))
            continue
        starts = set(nxt) - set(nxt.values())  # a neighbour nobody leads to: the ring is open there
        start = next(iter(starts)) if starts else next(iter(nxt))
        ring, cur = [start], start
        while cur in nxt and nxt[cur] != start and len(ring) <= len(nxt):
            cur = nxt[cur]
            ring.append(cur)
        rings.append((-len(ring) if starts else len(ring), ring))
    size = max(1, max(abs(c) for c, _ in rings))
    out = np.zeros((n_vertices, size + 1), dtype=np.int32)
    for v, (count, ring) in enumerate(rings):
        out[v, 0] = count
        out[v, 1:1 + len(ring)] = ring
    return out.reshape(-1), size


def indexed(vertices: np.ndarray, decimals: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """Share equal vertices for indexed drawing (vertex cache).

    Parameters
    ----------
    vertices : ndarray of shape (n, d)
    decimals : int
        Rows equal to this many decimals are one vertex.

    Returns
    -------
    unique : ndarray of float32, shape (m, d)
    indices : ndarray of int32, shape (n,)
        ``unique[indices]`` is ``vertices`` to ``decimals``.
    """
    keys = np.round(vertices, decimals)
    _, inverse = np.unique(keys, axis=0, return_inverse=True)
    return vertices[np.unique(inverse, return_index=True)[1]].astype("f4"), inverse.reshape(-1).astype("i4")
