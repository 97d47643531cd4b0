"""The mesh-hygiene cases of the stability catalogue, generated: degenerate, sliver, unwelded and
cancelling faces, and broken supplied normals — and the OBJ text that carries them to a scene."""

from __future__ import annotations

from typing import Callable

import numpy as np

from ...meshes import icosphere, plane

MeshData = tuple[np.ndarray, np.ndarray, "np.ndarray | None"]


def _grid(xs: np.ndarray, zs: np.ndarray, ys: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """A height field over the x, z grid, faces counter-clockwise seen from +y."""
    x, z = np.meshgrid(xs, zs, indexing="ij")
    y = np.zeros_like(x) if ys is None else np.broadcast_to(ys, x.shape)
    v = np.stack([x, y, z], -1).reshape(-1, 3)
    nz = len(zs)
    i, k = np.meshgrid(np.arange(len(xs) - 1), np.arange(nz - 1), indexing="ij")
    a = (i * nz + k).ravel()
    b, c = a + 1, a + nz
    f = np.concatenate([np.stack([a, b, c + 1], 1), np.stack([a, c + 1, c], 1)])
    return v, f.astype(np.int64)


def _zero_area_faces() -> MeshData:
    v, f = plane(2.0, 8)
    extra = np.array([[0, 0, 1], [3, 3, 3], [0, 1, 2]])
    return v, np.concatenate([f, extra]), None


def _sliver_triangles() -> MeshData:
    zs = np.array([-1.0, -0.75, -0.5, -0.25, 0.0, 1e-6, 0.25, 0.5, 0.75, 1.0])
    ys = np.where(zs == 1e-6, 1e-6, 0.0)[None, :]
    return (*_grid(np.linspace(-1.0, 1.0, 9), zs, ys), None)


def _duplicate_vertices() -> MeshData:
    v, f = icosphere(2)
    return v[f].reshape(-1, 3), np.arange(3 * len(f), dtype=np.int64).reshape(-1, 3), None


def _opposite_faces(segments: int = 12) -> MeshData:
    """An hourglass: two cones meeting at their apex, a vertex whose face normals cancel exactly."""
    t = 2 * np.pi * np.arange(segments) / segments
    ring = np.stack([0.7 * np.cos(t), np.zeros(segments), -0.7 * np.sin(t)], 1)
    v = np.concatenate([[[0.0, 0.0, 0.0]], ring + [0, 1, 0], [[0.0, 1.0, 0.0]], ring - [0, 1, 0], [[0.0, -1.0, 0.0]]])
    j, jn = np.arange(segments), (np.arange(segments) + 1) % segments
    up, top, down, bottom = 1, 1 + segments, 2 + segments, 2 + 2 * segments
    apex = np.zeros(segments, np.int64)
    f = np.concatenate([
        np.stack([apex, up + j, up + jn], 1), np.stack([np.full(segments, top), up + jn, up + j], 1),
        np.stack([apex, down + jn, down + j], 1), np.stack([np.full(segments, bottom), down + j, down + jn], 1),
    ])
    return v, f.astype(np.int64), None


def _supplied_normals() -> MeshData:
    v, f = plane(2.0, 4)
    n = v * [0.3, 0.0, 0.3] + [0.0, 1.0, 0.0]
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    n[[0, 12, 24]] = 0.0
    n[1:6] *= 3.0
    n[6:9] *= 0.01
    return v, f, n


def _zero_interpolated_normal() -> MeshData:
    v = np.array([[-1.0, 0.0, -1.0], [-1.0, 0.0, 1.0], [1.0, 0.0, -1.0], [1.0, 0.0, 1.0]])
    f = np.array([[0, 1, 3], [0, 3, 2]], np.int64)
    n = np.array([[0.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, -1.0, 0.0]])
    return v, f, n


MESHES: dict[str, Callable[[], MeshData]] = {
    "zero_area_faces": _zero_area_faces, "sliver_triangles": _sliver_triangles,
    "duplicate_vertices": _duplicate_vertices, "opposite_faces": _opposite_faces,
    "supplied_normals": _supplied_normals, "zero_interpolated_normal": _zero_interpolated_normal,
}
"""The mesh-hygiene cases: vertices, faces (0-based) and supplied vertex normals (or None)."""


def obj_text(vertices: np.ndarray, faces: np.ndarray, normals: np.ndarray | None = None) -> str:
    """Wavefront OBJ text, numbers written exactly (repr), with `f a//a` references when normals are given."""
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in vertices.tolist()]
    if normals is not None:
        lines += [f"vn {x!r} {y!r} {z!r}" for x, y, z in normals.tolist()]
        lines += ["f " + " ".join(f"{i + 1}//{i + 1}" for i in face) for face in faces.tolist()]
    else:
        lines += ["f " + " ".join(str(i + 1) for i in face) for face in faces.tolist()]
    return "\n".join(lines) + "\n"
