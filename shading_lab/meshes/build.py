"""The drawable mesh of a scene object, and the bounded cache that builds each mesh once.

Every mesh that leaves here has finite float64 vertices, int64 faces wound counter-clockwise seen from outside
(after the object's transform), and unit vertex normals for the chosen method. Averaged normals (`average`,
`area`, `angle`) are computed over welded positions (`normals.weld`), so a file that splits a corner into one
vertex per face normal still gets the lecture's vertex normal; `file` keeps every corner's own normal.
Nothing here prints: what the user should hear goes through `warnings` (`MeshWarning`, `MeshReport`), and
the full description stays in `Mesh.report`.
"""

from __future__ import annotations

import warnings
from collections import OrderedDict
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from ..errors import MeshError, MeshReport, MeshWarning
from ..scene import SceneObject
from ..scene.limits import MAX_OBJECTS, MAX_SCENE_TRIANGLES
from . import hygiene
from .normals import METHODS, face_normals, vertex_normals, weld
from .primitives import PRIMITIVE_BUILDERS

CACHE_CAPACITY = MAX_OBJECTS
"""Meshes a cache keeps: as many as a scene may have objects, so one command never builds a mesh twice."""
CACHE_TRIANGLES = 2 * MAX_SCENE_TRIANGLES
"""Triangles a cache keeps: twice what one scene may draw, so a scene's meshes always fit beside the last one's.
Beyond either bound the least recently used meshes are dropped (and rebuilt when asked for again)."""


@dataclass(frozen=True, eq=False)
class Mesh:
    """Triangles ready to draw: `normals` are per vertex (for Gouraud and Phong); flat uses face normals."""

    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray
    closed: bool
    report: tuple[str, ...] = field(default=())

    @property
    def triangle_count(self) -> int:
        return int(len(self.faces))

    @cached_property
    def box_corners(self) -> np.ndarray:
        """(8, 3) float64: the corners of the box around the vertices (all zeros for a mesh without vertices)."""
        if len(self.vertices) == 0:
            return np.zeros((8, 3))
        lo, hi = self.vertices.min(axis=0).astype(float), self.vertices.max(axis=0).astype(float)
        return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])


@dataclass(frozen=True, eq=False)
class Built:
    """A freshly built mesh, whether its report holds news, and the warnings its building raised."""

    mesh: Mesh
    notable: bool
    notices: tuple[str, ...] = ()


def _source(mesh_path: str | None, primitive: str | None, params: tuple) -> tuple:
    """(where, vertices, faces, supplied normals or None, why there are none) of a primitive or a mesh file."""
    if primitive is not None:
        vertices, faces = PRIMITIVE_BUILDERS[primitive](**dict(params))
        return f"primitive '{primitive}'", vertices, faces, None, "supplies no vertex normals"
    from .files import read_mesh_file

    path = Path(mesh_path)
    data = read_mesh_file(path)
    why = "supplies vertex normals for only some of its parts" if data.partial_normals else "supplies no vertex normals"
    return str(path), data.vertices, data.faces, data.normals, why


def build(key: tuple, mirrored: bool) -> Built:
    """Build the mesh that `SceneObject.source_key` names (uncached); `mirrored`: the object's transform has
    det < 0, so the triangles' order is reversed to stay counter-clockwise after it."""
    mesh_path, primitive, params, method = key
    where, vertices, faces, supplied, why = _source(mesh_path, primitive, params)
    findings = hygiene.Findings()
    faces = np.asarray(faces, np.int64)
    vertices = hygiene.usable_vertices(vertices, faces, where)
    positions, position_of = weld(vertices)
    welded_faces = position_of[faces]
    keep = hygiene.drop_degenerate(vertices, faces, welded_faces, where, findings)
    faces, welded_faces = faces[keep], welded_faces[keep]
    notices: list[str] = []
    if method == "file" and supplied is None:
        notices.append(f"{where} {why}; using averaged face normals instead.")
        method = "average"
    if method in METHODS:
        hygiene.duplicates_welded(len(vertices), len(positions), findings)
    hygiene.check_winding(welded_faces, findings)
    closed = hygiene.is_closed(welded_faces)
    if notices:
        findings.add("no normals supplied: recomputed as averages")
    elif method != "file":
        instead = " instead of the supplied ones" if supplied is not None else ""
        findings.add(f"normals recomputed ({method}){instead}", supplied is not None)

    if method == "file":
        given, zero = hygiene.supplied_normals(supplied, vertices, faces, where, findings)
        averaged, _ = vertex_normals(positions, welded_faces, "average")
        length = np.linalg.norm(given, axis=1)
        normals = np.where(zero[:, None], averaged[position_of], given / np.where(zero, 1, length)[:, None])
        mesh = _mesh(vertices, faces, normals, closed, findings, mirrored)
    elif method == "face":
        unit, _ = face_normals(vertices, faces)
        corners = vertices[faces].reshape(-1, 3)
        own = np.arange(len(corners), dtype=np.int64).reshape(-1, 3)
        mesh = _mesh(corners, own, np.repeat(unit, 3, axis=0), False, findings, mirrored)
    else:
        normals, fixed = vertex_normals(positions, welded_faces, method)
        if fixed:
            findings.add(f"{hygiene.count(fixed, 'vertex', 'vertices')} with a zero {method} normal took an adjacent "
                         "face's normal", True)
        mesh = _mesh(positions, welded_faces, normals, closed, findings, mirrored)
    return Built(mesh, findings.notable, tuple(notices))


def _mesh(vertices: np.ndarray, faces: np.ndarray, normals: np.ndarray, closed: bool, findings: hygiene.Findings,
          mirrored: bool) -> Mesh:
    """Normals come from the model's own winding; a mirroring transform (det < 0) then reverses the
    triangles' order so that, after the transform, they are still counter-clockwise seen from outside."""
    if mirrored:
        faces = faces[:, ::-1].copy()
    return Mesh(vertices, faces, normals, closed, tuple(findings.lines))


class MeshCache:
    """Built meshes keyed by what identifies their triangles and normals (`SceneObject.source_key`) and whether
    the object mirrors them, so the same primitive in two places is built and uploaded once.

    Bounded: beyond `capacity` meshes or `triangles` triangles the least recently used meshes are dropped (the
    newest is always kept). It also remembers which meshes' hygiene reports it has told, so each mesh (whatever
    its normals method) is told once until `clear()`.
    """

    def __init__(self, capacity: int = CACHE_CAPACITY, triangles: int = CACHE_TRIANGLES) -> None:
        self.capacity = capacity
        self.max_triangles = triangles
        self._meshes: OrderedDict[tuple, Mesh] = OrderedDict()
        self._triangles = 0
        self._told: set[tuple] = set()

    def get(self, obj: SceneObject, where: str = "") -> Mesh:
        """The object's mesh, built on first use; `where` prefixes the messages of errors."""
        key = (obj.source_key, bool(np.prod(obj.scale) < 0))
        mesh = self._meshes.get(key)
        if mesh is not None:
            self._meshes.move_to_end(key)
            return mesh
        try:
            built = build(*key)
        except MeshError as exc:
            if not where:
                raise
            raise MeshError(f"{where}: {exc}") from None
        for notice in built.notices:
            warnings.warn(MeshWarning(notice), stacklevel=3)
        told = key[0][:3]
        if built.notable and told not in self._told:
            self._told.add(told)
            where_built = obj.source_key[0] or f"primitive '{obj.primitive}'"
            warnings.warn(MeshReport(f"{where_built}: {'; '.join(built.mesh.report)}."), stacklevel=3)
        self._meshes[key] = built.mesh
        self._triangles += built.mesh.triangle_count
        while len(self._meshes) > 1 and (len(self._meshes) > self.capacity or self._triangles > self.max_triangles):
            _, old = self._meshes.popitem(last=False)
            self._triangles -= old.triangle_count
        return built.mesh

    def clear(self) -> None:
        """Forget every built mesh and every told report, so mesh files edited on disk are read again."""
        self._meshes.clear()
        self._triangles = 0
        self._told.clear()

    def __len__(self) -> int:
        return len(self._meshes)


MESH_CACHE = MeshCache()
"""The cache `build_mesh` uses when its caller passes none: one per process, bounded, cleared by
`clear_mesh_cache()` (the window's live reload)."""


def build_mesh(obj: SceneObject, where: str = "", cache: MeshCache | None = None) -> Mesh:
    """The drawable mesh of a scene object, from `cache` (the process's `MESH_CACHE` by default)."""
    return (MESH_CACHE if cache is None else cache).get(obj, where)


def clear_mesh_cache() -> None:
    """Forget every mesh the default cache built, so mesh files edited on disk are read again."""
    MESH_CACHE.clear()
