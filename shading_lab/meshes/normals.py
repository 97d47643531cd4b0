"""Face and vertex normals by hand with NumPy (normals are what the lab teaches, so no library computes them),
and the welding of vertices that share a position.
"""

from __future__ import annotations

import numpy as np

AREA_EPS = 1e-20
"""Faces whose doubled area (|cross product|) is at most this are degenerate: they get no normal."""
ZERO_SUM = 1e-12
"""A weighted sum of face normals shorter than this has vanished (the faces around the vertex cancel)."""
METHODS = ("average", "area", "angle")
"""The vertex normals computed here from the faces; `face` and `file` are handled where the mesh is built."""


def face_normals(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit face normals n = (b−a)×(c−a)/|…| and the doubled areas |…|; degenerate faces get n = 0."""
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    cross = np.cross(b - a, c - a)
    length = np.linalg.norm(cross, axis=1)
    unit = np.zeros_like(cross)
    ok = length > AREA_EPS
    unit[ok] = cross[ok] / length[ok, None]
    return unit, length


def weld(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The distinct positions (in order of first appearance) and, for every vertex, the index of its position.

    Vertices are welded when their coordinates are exactly equal: the copies a loader makes of one position
    to give it a different normal or texture coordinate on each face, and positions a file writes twice.
    """
    if len(vertices) == 0:
        return vertices, np.zeros(0, np.int64)
    bits = np.ascontiguousarray(vertices + 0.0, np.float64).view(np.int64).reshape(-1, 3)  # + 0.0: -0.0 is 0.0
    order = np.lexsort(bits.T[::-1])
    ordered = bits[order]
    starts = np.concatenate([[True], np.any(ordered[1:] != ordered[:-1], axis=1)])
    group = np.cumsum(starts) - 1
    first = np.full(group[-1] + 1, len(vertices), np.int64)
    np.minimum.at(first, group, order)
    inverse = np.empty(len(vertices), np.int64)
    inverse[order] = group
    rank = np.empty(len(first), np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(len(first))
    return vertices[np.sort(first)], rank[inverse]


def _accumulate(faces: np.ndarray, per_corner: np.ndarray, n_vertices: int) -> np.ndarray:
    out = np.zeros((n_vertices, 3))
    idx = faces.reshape(-1)
    w = per_corner.reshape(-1, 3)
    for axis in range(3):
        out[:, axis] = np.bincount(idx, weights=w[:, axis], minlength=n_vertices)
    return out


def _corner_angles(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    tri = vertices[faces]
    angles = np.zeros(faces.shape)
    for i in range(3):
        u = tri[:, (i + 1) % 3] - tri[:, i]
        v = tri[:, (i + 2) % 3] - tri[:, i]
        angles[:, i] = np.arctan2(np.linalg.norm(np.cross(u, v), axis=1), np.einsum("ij,ij->i", u, v))
    return angles


def vertex_normals(vertices: np.ndarray, faces: np.ndarray, method: str = "average") -> tuple[np.ndarray, int]:
    """Unit vertex normals and the count of vertices whose weighted sum vanished.

    average: normalized mean of the adjacent faces' unit normals (the lecture's definition);
    area: weighted by face area; angle: weighted by the corner angle. A vertex whose sum is zero
    (a vertex shared by opposite faces) takes the unit normal of its first adjacent face, and a
    vertex with no face keeps the zero vector. Faces are taken by vertex index: weld first for
    the normal of a position.
    """
    unit, length = face_normals(vertices, faces)
    if method == "average":
        corner = np.repeat(unit[:, None, :], 3, axis=1)
    elif method == "area":
        corner = np.repeat((unit * length[:, None])[:, None, :], 3, axis=1)
    elif method == "angle":
        corner = unit[:, None, :] * _corner_angles(vertices, faces)[:, :, None]
    else:
        raise ValueError(f"unknown vertex normal method {method!r}")
    total = _accumulate(faces, corner, len(vertices))
    norm = np.linalg.norm(total, axis=1)
    good = norm > ZERO_SUM
    normals = np.zeros_like(total)
    normals[good] = total[good] / norm[good, None]
    bad = np.flatnonzero(~good)
    fixed = 0
    if len(bad):
        first_face = np.full(len(vertices), -1)
        flat_idx = faces.reshape(-1)
        order = np.arange(len(flat_idx))[::-1]
        first_face[flat_idx[order]] = order // 3
        for v in bad:
            f = first_face[v]
            if f >= 0:
                normals[v] = unit[f]
                fixed += 1
    return normals, fixed
