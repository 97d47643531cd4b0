"""The mesh names other modules import (`from .geometry import build_mesh, Mesh, ...`), kept here so those
imports keep working; the code lives in the `shading_lab.meshes` package, one module per job."""

from __future__ import annotations

from .meshes import (MESH_CACHE, PRIMITIVE_BUILDERS, Mesh, MeshCache, build_mesh, clear_mesh_cache, cube,
                     face_normals, icosphere, model_matrix, normal_matrix, plane, read_mesh_file, torus, uv_sphere,
                     vertex_normals)

__all__ = [
    "MESH_CACHE", "Mesh", "MeshCache", "PRIMITIVE_BUILDERS", "build_mesh", "clear_mesh_cache", "cube", "face_normals",
    "icosphere", "model_matrix", "normal_matrix", "plane", "read_mesh_file", "torus", "uv_sphere", "vertex_normals",
]
