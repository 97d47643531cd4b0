"""Primitive meshes as (vertices, faces): float64 positions, int64 triangles counter-clockwise seen from outside.

Each builder takes the keyword parameters that docs/scenes.md lists for its primitive; `PRIMITIVE_BUILDERS` maps
the scene's `primitive` name to its builder.
"""

from __future__ import annotations

import math

import numpy as np


def icosphere(subdivisions: int = 3, radius: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """An icosahedron subdivided `subdivisions` times, projected onto the sphere."""
    t = (1 + math.sqrt(5)) / 2
    v = np.array([[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t],
                  [0, -1, -t], [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]], float)
    f = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
                  [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
                  [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]], np.int64)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    for _ in range(subdivisions):
        edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
        keys, inverse = np.unique(edges[:, 0] * len(v) + edges[:, 1], return_inverse=True)
        uniq = np.stack([keys // len(v), keys % len(v)], axis=1)
        mid = v[uniq[:, 0]] + v[uniq[:, 1]]
        mid /= np.linalg.norm(mid, axis=1, keepdims=True)
        m = inverse.reshape(3, -1).T + len(v)
        v = np.concatenate([v, mid])
        a, b, c = f[:, 0], f[:, 1], f[:, 2]
        ab, bc, ca = m[:, 0], m[:, 1], m[:, 2]
        f = np.concatenate([np.stack([a, ab, ca], 1), np.stack([b, bc, ab], 1),
                            np.stack([c, ca, bc], 1), np.stack([ab, bc, ca], 1)])
    return v * radius, f


def uv_sphere(segments: int = 32, rings: int = 16, radius: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """A latitude-longitude sphere with one vertex at each pole."""
    theta = np.linspace(0, math.pi, rings + 1)[1:-1]
    phi = np.linspace(0, 2 * math.pi, segments, endpoint=False)
    th, ph = np.meshgrid(theta, phi, indexing="ij")
    ring = np.stack([np.sin(th) * np.cos(ph), np.cos(th), -np.sin(th) * np.sin(ph)], -1).reshape(-1, 3)
    v = np.concatenate([[[0, 1, 0]], ring, [[0, -1, 0]]]) * radius
    s = segments
    j = np.arange(s)
    jn = (j + 1) % s
    faces = [np.stack([np.zeros(s, np.int64), 1 + j, 1 + jn], 1)]
    for r in range(rings - 2):
        a, b = 1 + r * s + j, 1 + r * s + jn
        c, d = a + s, b + s
        faces += [np.stack([a, c, d], 1), np.stack([a, d, b], 1)]
    last = len(v) - 1
    base = 1 + (rings - 2) * s
    faces.append(np.stack([np.full(s, last), base + jn, base + j], 1))
    return v, np.concatenate(faces).astype(np.int64)


def cube(size: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """An axis-aligned cube of side `size` on 8 shared corners (so averaged normals point diagonally)."""
    h = size / 2
    v = np.array([[x, y, z] for x in (-h, h) for y in (-h, h) for z in (-h, h)], float)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    f = [(a, b, c) for a, b, c, d in quads] + [(a, c, d) for a, b, c, d in quads]
    return v, np.array(f, np.int64)


def plane(size: float | tuple[float, float] = 2.0, subdivisions: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """A plane in XZ facing +Y, `subdivisions` quads along each side."""
    w, d = (size, size) if isinstance(size, (int, float)) else size
    n = subdivisions
    xs = np.linspace(-w / 2, w / 2, n + 1)
    zs = np.linspace(-d / 2, d / 2, n + 1)
    x, z = np.meshgrid(xs, zs, indexing="ij")
    v = np.stack([x, np.zeros_like(x), z], -1).reshape(-1, 3)
    i, k = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    a = (i * (n + 1) + k).ravel()
    b, c, e = a + 1, a + n + 1, a + n + 2
    f = np.concatenate([np.stack([a, b, e], 1), np.stack([a, e, c], 1)])
    return v, f.astype(np.int64)


def torus(major_radius: float = 1.0, minor_radius: float = 0.35, major_segments: int = 48,
          minor_segments: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """A torus around the Y axis."""
    u = np.linspace(0, 2 * math.pi, major_segments, endpoint=False)
    w = np.linspace(0, 2 * math.pi, minor_segments, endpoint=False)
    uu, ww = np.meshgrid(u, w, indexing="ij")
    r = major_radius + minor_radius * np.cos(ww)
    v = np.stack([r * np.cos(uu), minor_radius * np.sin(ww), -r * np.sin(uu)], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(major_segments), np.arange(minor_segments), indexing="ij")
    i2, j2 = (i + 1) % major_segments, (j + 1) % minor_segments
    a = (i * minor_segments + j).ravel()
    b = (i2 * minor_segments + j).ravel()
    c = (i2 * minor_segments + j2).ravel()
    d = (i * minor_segments + j2).ravel()
    f = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return v, f.astype(np.int64)


def _teapot(subdivisions: int = 8) -> tuple[np.ndarray, np.ndarray]:
    from ..teapot import teapot_mesh

    return teapot_mesh(subdivisions)


PRIMITIVE_BUILDERS = {
    "icosphere": icosphere, "uv_sphere": uv_sphere, "cube": cube,
    "plane": plane, "torus": torus, "teapot": _teapot,
}
