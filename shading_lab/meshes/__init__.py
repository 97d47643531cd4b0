"""Triangle meshes: primitives (`primitives`), mesh files through trimesh (`files`, imported when a scene names a
mesh file), face and vertex normals (`normals`), the hygiene report (`hygiene`), the drawable mesh and its cache
(`build`), and an object's matrices (`transforms`)."""

from __future__ import annotations

from .build import MESH_CACHE, Mesh, MeshCache, build_mesh, clear_mesh_cache
from .normals import face_normals, vertex_normals, weld
from .primitives import PRIMITIVE_BUILDERS, cube, icosphere, plane, torus, uv_sphere
from .transforms import model_matrix, normal_matrix

__all__ = [
    "MESH_CACHE", "Mesh", "MeshCache", "PRIMITIVE_BUILDERS", "build_mesh", "clear_mesh_cache", "cube",
    "face_normals", "icosphere", "model_matrix", "normal_matrix", "plane", "torus", "uv_sphere",
    "vertex_normals", "weld",
]
