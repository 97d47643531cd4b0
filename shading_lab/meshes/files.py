"""Mesh files read through trimesh's format loaders into one triangle list with the file's own normals.

A file may give one position a different normal (or texture coordinate) on each face, as every hard-edged
export does (`f 1//1 4//1 3//1`): such corners are split into separate vertices here, so every corner keeps
the normal the file gave it. OBJ is read with trimesh's `maintain_order=False`, whose unmerging splits
corners by (position, texture coordinate, normal); glTF/GLB primitives are split per vertex in the file
itself, and their node transforms are applied here; PLY normals are per vertex (the format has no standard
per-corner normal). The loaders' keyword dictionaries are read directly, so the normals are the ones written
in the file, never ones trimesh computed.
"""

from __future__ import annotations

import io
import logging
import os
import re
import threading
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import MeshError
from ..safe_files import UnusableFile, read_regular
from ..scene.limits import MAX_MESH_BYTES

LOADER_OPTIONS: dict[str, dict] = {
    "obj": {"maintain_order": False, "skip_materials": True, "group_material": False},
    "ply": {"fix_texture": False, "skip_materials": True},
    "glb": {"merge_primitives": False, "skip_materials": True},
}
"""Per format: what trimesh's loader is told. OBJ: split corners (and read no material files); PLY: keep the
vertices as written, so per-vertex normals stay aligned (texture coordinates are not drawn); GLB: keep each
primitive as written (and read no images). The lab draws no materials, so no format opens a texture file."""
MAX_GRAPH_DEPTH = 256
"""Scene graphs (glTF nodes) nested deeper than this are refused rather than walked."""


@dataclass(frozen=True)
class MeshData:
    """A file's triangles: `normals` per vertex as the file supplies them, or None when it supplies none."""

    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray | None
    partial_normals: bool = False
    """True when some parts of the file supply normals and others do not (then `normals` is None)."""


def _read(path: Path, what: str = "a mesh file") -> bytes:
    """A mesh file's bytes, or those of a file it pulls in: regular files only, at most MAX_MESH_BYTES."""
    try:
        return read_regular(path, MAX_MESH_BYTES, what)
    except UnusableFile as exc:
        if exc.kind == "missing":
            if what == "a mesh file":
                raise MeshError(f"{path}: mesh file not found; a path relative to the scene file was expected.") \
                    from None
            raise MeshError(f"{path}: {what} was not found; a path relative to the mesh's folder was expected.") \
                from None
        raise MeshError(f"{exc}; {what} (a regular file of at most {MAX_MESH_BYTES >> 20} MiB, MAX_MESH_BYTES) was "
                        "expected.") from None


def _side_file_resolver(path: Path):
    """A trimesh resolver for the files a mesh names (a glTF buffer's `uri`): only files in the mesh's folder
    or below it (after following links), each read as `_read` reads the mesh itself, never trimesh's
    fallback of trying the bare file name, and never a walk over the folder."""
    from trimesh.resolvers import FilePathResolver

    class SideFiles(FilePathResolver):
        def get(self, name: str) -> bytes:
            try:
                side = self.absolute(name)
            except (ValueError, OSError, RuntimeError):
                raise MeshError(f"{path}: names the file '{name}', which lies outside the mesh's folder "
                                f"{self.parent}; files a mesh pulls in must lie in its folder or below.") from None
            return _read(side, f"a file that {path.name} pulls in")

        def keys(self):
            return iter(())

        def namespaced(self, namespace: str):
            return SideFiles(os.path.join(self.parent, namespace))

    return SideFiles(str(path))


_OBJ_ZERO_INDEX = re.compile(rb"^[ \t]*f[ \t](?:[^\n#]*?[ \t/])?[-+]?0+(?=[ \t/\r\n#]|\Z)", re.MULTILINE)
"""An OBJ face line with an index of 0 (vertex, texture or normal): OBJ counts from 1, negatives from the end."""


def _check_obj_indices(data: bytes, path: Path) -> None:
    zero = _OBJ_ZERO_INDEX.search(data)
    if zero is not None:
        line = data.count(b"\n", 0, zero.start()) + 1
        raise MeshError(f"{path}, line {line}: a face uses index 0, which names no vertex: OBJ numbers vertices "
                        "(and texture coordinates and normals) from 1, and negative indices count back from the "
                        "last; indices of 1 or more were expected.")


STL_HEADER = 84
"""A binary STL: an 80-byte header and a 4-byte triangle count, then 50 bytes per triangle."""
STL_TRIANGLE = 50


def _check_binary_stl(data: bytes, path: Path) -> None:
    """A binary STL whose triangle count disagrees with its size is named as damaged, with both numbers (trimesh
    would read it as empty or as garbage text). Text STL ('solid ... facet ...') is left to trimesh."""
    text = data[:5].lower() == b"solid" and b"facet" in data[:4096]
    if text:
        return
    if len(data) < STL_HEADER:
        raise MeshError(f"{path}: is {len(data)} bytes, shorter than the {STL_HEADER}-byte header of a binary STL "
                        "(and not text STL); a complete STL file was expected.")
    stated = int.from_bytes(data[80:84], "little")
    held, extra = divmod(len(data) - STL_HEADER, STL_TRIANGLE)
    if stated != held or extra:
        raise MeshError(f"{path}: its header says {stated:,} triangle{'' if stated == 1 else 's'}, the file holds "
                        f"{held:,}" + (f" and {extra} bytes more" if extra else "") + f" ({len(data):,} bytes; "
                        f"{STL_HEADER} + 50 per triangle); the file is truncated or damaged, and a complete STL was "
                        "expected.")


def _load_kwargs(path: Path, ext: str) -> dict:
    """What trimesh's loader for `ext` answers: one mesh's keyword arguments, or a scene's geometry and graph."""
    import trimesh

    loader = trimesh.exchange.load.mesh_loaders.get(ext)
    if loader is None:
        raise MeshError(f"{path}: the extension '.{ext}' is not a mesh format trimesh reads; a triangle mesh in "
                        "OBJ, STL, PLY, OFF or GLB format was expected.")
    data = _read(path)
    if ext == "obj":
        _check_obj_indices(data, path)
    if ext == "stl":
        _check_binary_stl(data, path)
    with _QUIET_TRIMESH:
        return _call_loader(loader, data, path, ext)


_QUIET_TRIMESH = threading.Lock()
"""Held while trimesh reads a file with its logger raised to ERROR (what it logs of a file, the lab's MeshError or
hygiene report says): the save, set and restore of that process-wide level never interleave between threads."""


def _call_loader(loader, data: bytes, path: Path, ext: str) -> dict:
    log = logging.getLogger("trimesh")
    level = log.level
    log.setLevel(max(level, logging.ERROR))
    try:
        return loader(io.BytesIO(data), file_type=ext, resolver=_side_file_resolver(path),
                      **LOADER_OPTIONS.get(ext, {}))
    except MeshError:
        raise
    except Exception as exc:  # trimesh raises many types for corrupt files
        raise _unreadable(path, ext, exc) from None
    finally:
        log.setLevel(level)


def _unreadable(path: Path, ext: str, exc: Exception) -> MeshError:
    # trimesh tries an optional text decoder on binary garbage; its absence says nothing about the file.
    detail = "the data is neither valid text nor valid binary" if isinstance(exc, ImportError) \
        else f"{type(exc).__name__}: {exc}"
    return MeshError(f"{path}: could not be read as {ext.upper() or 'a mesh'} data ({detail}); "
                     "a triangle mesh in OBJ, STL, PLY, OFF or GLB format was expected.")


def _placed_parts(kwargs: dict, path: Path) -> list[tuple[dict, np.ndarray]]:
    """Every (mesh keyword arguments, 4×4 world matrix) the loader's answer places, in graph order."""
    if "geometry" not in kwargs:
        return [(kwargs, np.eye(4))]
    geometry = kwargs.get("geometry") or {}
    graph = kwargs.get("graph")
    if not graph:
        return [(g, np.eye(4)) for g in geometry.values()]
    base = kwargs.get("base_frame", "world")
    parent: dict = {}
    for edge in graph:
        if isinstance(edge, dict) and "frame_to" in edge:
            matrix = np.asarray(edge.get("matrix", np.eye(4)), dtype=np.float64).reshape(4, 4)
            parent[edge["frame_to"]] = (edge.get("frame_from", base), matrix, edge.get("geometry"))

    def world(frame) -> np.ndarray:
        m = np.eye(4)
        for _ in range(MAX_GRAPH_DEPTH):
            if frame == base or frame not in parent:
                return m
            frame, local, _ = parent[frame]
            m = local @ m
        raise MeshError(f"{path}: its node graph is nested more than {MAX_GRAPH_DEPTH} deep or has a cycle; "
                        "a tree of nodes was expected.")

    return [(geometry[name], world(frame)) for frame, (_, _, name) in parent.items() if name in geometry]


def _triangles(part: dict, path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """A part's vertices, triangles (quads and polygons fanned by trimesh) and supplied normals (or None)."""
    import trimesh

    vertices = np.asarray(part.get("vertices", np.zeros((0, 3))), dtype=np.float64)
    raw = part.get("faces")
    if raw is None or len(raw) == 0 or len(vertices) == 0:
        return vertices, np.zeros((0, 3), np.int64), None
    if vertices.ndim != 2 or vertices.shape[1] != 3:
        raise MeshError(f"{path}: reads as vertices of {vertices.shape[-1]} coordinates; vertices with x, y and z "
                        "and triangular faces were expected.")
    try:
        faces = np.asarray(trimesh.Trimesh(vertices=vertices, faces=raw, process=False, validate=False).faces,
                           dtype=np.int64)
    except Exception as exc:  # ragged or non-integer face lists
        raise MeshError(f"{path}: its faces could not be read as polygons ({type(exc).__name__}: {exc}); "
                        "faces of three or more vertex indices were expected.") from None
    if faces.ndim != 2 or faces.shape[1] != 3:
        raise MeshError(f"{path}: reads as faces of {faces.shape[-1]} corners; triangular faces were expected.")
    if faces.size and (faces.min() < 0 or faces.max() >= len(vertices)):
        raise MeshError(f"{path}: faces refer to vertices that do not exist (indices must lie in "
                        f"0..{len(vertices) - 1}).")
    normals = part.get("vertex_normals")
    if normals is not None:
        normals = np.asarray(normals, dtype=np.float64)
        if normals.shape != vertices.shape:
            normals = None
    return vertices, faces, normals


def _place(vertices: np.ndarray, faces: np.ndarray, normals: np.ndarray | None, m: np.ndarray, path: Path):
    """Apply a node's matrix: positions by M, normals by the inverse transpose (keeping the file's lengths), and
    triangles reversed under a mirroring matrix so that they stay counter-clockwise seen from outside."""
    if np.array_equal(m, np.eye(4)) or not np.isfinite(vertices).all():
        return vertices, faces, normals
    linear = m[:3, :3]
    det = float(np.linalg.det(linear))
    if not np.isfinite(det) or abs(det) < 1e-300:
        raise MeshError(f"{path}: a node's transform is singular (determinant {det:g}); an invertible matrix "
                        "was expected.")
    with np.errstate(over="ignore", invalid="ignore"):
        vertices = vertices @ linear.T + m[:3, 3]
        if normals is not None and np.isfinite(normals).all():
            turned = normals @ np.linalg.inv(linear)
            turned_length = np.linalg.norm(turned, axis=1, keepdims=True)
            normals = turned * (np.linalg.norm(normals, axis=1, keepdims=True) / np.where(turned_length > 0,
                                                                                        turned_length, 1))
    return vertices, (faces[:, ::-1].copy() if det < 0 else faces), normals


def _pieces(kwargs: dict, path: Path) -> list[tuple[np.ndarray, np.ndarray, np.ndarray | None]]:
    """(vertices, faces, normals or None) of every placed part that has triangles."""
    pieces = []
    for part, matrix in _placed_parts(kwargs, path):
        vertices, faces, normals = _triangles(part, path)
        if len(faces):
            pieces.append(_place(vertices, faces, normals, matrix, path))
    return pieces


def read_mesh_file(path: Path) -> MeshData:
    """The triangles of a mesh file, every part placed and concatenated, with the normals the file supplies."""
    ext = path.suffix.lower().lstrip(".")
    kwargs = _load_kwargs(path, ext)
    try:
        pieces = _pieces(kwargs, path)
    except MeshError:
        raise
    except Exception as exc:  # a loader's answer of an unexpected shape, from a corrupt file
        raise _unreadable(path, ext, exc) from None
    if not pieces:
        raise MeshError(f"{path}: contains no triangles; a mesh with at least one face was expected.")
    offsets = np.cumsum([0] + [len(v) for v, _, _ in pieces])
    vertices = np.concatenate([v for v, _, _ in pieces])
    faces = np.concatenate([f + offsets[i] for i, (_, f, _) in enumerate(pieces)])
    supplied = [n for _, _, n in pieces if n is not None]
    normals = np.concatenate(supplied) if len(supplied) == len(pieces) else None
    return MeshData(vertices, faces, normals, partial_normals=0 < len(supplied) < len(pieces))
