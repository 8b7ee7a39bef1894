"""Unit meshes for instancing: a tapered cylinder, a sphere, quads."""

from __future__ import annotations

import numpy as np


def cylinder(segments: int = 16, rings: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """A unit open cylinder along +Y (radius 1, y in [0, 1]) as triangles.

    Returns
    -------
    positions, normals : ndarray of shape (n_vertices, 3)
    """
    a = np.linspace(0, 2 * np.pi, segments + 1)
    ring = np.stack([np.cos(a), np.zeros_like(a), np.sin(a)], -1)
    tris_p, tris_n = [], []
    for i in range(segments):
        for r in range(rings):
            y0, y1 = r / rings, (r + 1) / rings
            p00, p01 = ring[i] + [0, y0, 0], ring[i + 1] + [0, y0, 0]
            p10, p11 = ring[i] + [0, y1, 0], ring[i + 1] + [0, y1, 0]
            n0, n1 = ring[i], ring[i + 1]
            tris_p += [p00, p10, p11, p00, p11, p01]
            tris_n += [n0, n0, n1, n0, n1, n1]
    return np.array(tris_p, dtype="f4"), np.array(tris_n, dtype="f4")


def sphere(subdivisions: int = 2) -> np.ndarray:
    """A unit icosphere as triangles, shape (n_vertices, 3) (positions are normals)."""
    t = (1 + 5 ** 0.5) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
         (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6),
         (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10),
         (8, 6, 7), (9, 8, 1)]
    verts = [np.array(p, dtype=np.float64) / np.linalg.norm(p) for p in v]
    faces = f
    for _ in range(subdivisions):
        cache: dict = {}

        def mid(i, j):
            key = (min(i, j), max(i, j))
            if key not in cache:
                m = verts[i] + verts[j]
                verts.append(m / np.linalg.norm(m))
                cache[key] = len(verts) - 1
            return cache[key]
        new = []
        for a, b, c in faces:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            new += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = new
    verts = np.array(verts)
    return verts[np.array(faces).reshape(-1)].astype("f4")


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
    succ: list[dict] = [dict() for _ in range(n_vertices)]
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
    """Share equal vertices: (unique rows, int32 indices) for indexed drawing (vertex cache)."""
    keys = np.round(vertices, decimals)
    unique, inverse = np.unique(keys, axis=0, return_inverse=True)
    return vertices[np.unique(inverse, return_index=True)[1]].astype("f4"), inverse.reshape(-1).astype("i4")
