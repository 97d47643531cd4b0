"""Mesh hygiene: reject what cannot be drawn, drop zero-area faces, and describe what a mesh holds.

Every check returns its findings as report lines (`Findings`); nothing here prints. The mesh builder joins
them into `Mesh.report`, and tells the user (through `warnings`) when a line is news (`notable`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import MeshError
from ..scene import MAX_MAGNITUDE, MIN_MAGNITUDE
from .normals import AREA_EPS, face_normals

DEGENERATE_RELATIVE = 1e-15
"""On load, faces with doubled area at most this times the mesh's extent squared are dropped as zero-area."""
SLIVER_RATIO = 1e-5
"""Faces whose height is below this fraction of their longest edge are slivers: kept, but reported, because
a face normal computed from their float32 corners (flat mode) can be off by u·|P|/height radians."""
UNIT_TOLERANCE = 1e-6
"""Supplied normals whose length differs from 1 by more than this are reported as rescaled."""
ZERO_LENGTH = 1e-12
"""Supplied normals at most this long have no direction: they are replaced by averages."""


@dataclass(eq=False)
class Findings:
    """Report lines in order, and whether any of them is worth telling the user."""

    lines: list[str] = field(default_factory=list)
    notable: bool = False

    def add(self, line: str, notable: bool = False) -> None:
        self.lines.append(line)
        self.notable = self.notable or notable


def count(n: int, singular: str, plural: str) -> str:
    return f"{n} {singular if n == 1 else plural}"


def reject_nonfinite(where: str, plural: str, singular: str, data: np.ndarray) -> None:
    """A MeshError naming how many rows hold NaN or infinity, and the first of them (numbered from 1, as in OBJ)."""
    bad = ~np.isfinite(data).all(axis=1)
    if bad.any():
        first = int(np.flatnonzero(bad)[0])
        shown = ", ".join(f"{c:g}" for c in data[first])
        verb = "contains" if int(bad.sum()) == 1 else "contain"
        raise MeshError(f"{where}: {int(bad.sum())} of the {len(data)} {plural} {verb} NaN or infinity (the first is "
                        f"{singular} {first + 1}: ({shown})); finite numbers were expected, so the mesh was rejected.")


def usable_vertices(vertices: np.ndarray, faces: np.ndarray, where: str) -> np.ndarray:
    """The vertices with coordinates below MIN_MAGNITUDE read as 0, after rejecting NaN, Inf, overflowing
    coordinates and faces that name missing vertices."""
    reject_nonfinite(where, "vertices", "vertex", vertices)
    largest = float(np.abs(vertices).max(initial=0.0))
    if largest > MAX_MAGNITUDE:
        raise MeshError(f"{where}: a vertex coordinate reaches {largest:.3g}; coordinates of magnitude at most "
                        f"{MAX_MAGNITUDE:g} were expected (beyond that the lighting overflows float32).")
    if faces.size and (faces.min() < 0 or faces.max() >= len(vertices)):
        raise MeshError(f"{where}: faces refer to vertices that do not exist (indices must lie in 0..{len(vertices) - 1}).")
    return np.where(np.abs(vertices) < MIN_MAGNITUDE, 0.0, vertices)


def _degenerate_kinds(welded_faces: np.ndarray) -> tuple[int, int]:
    """Of degenerate faces: how many repeat a position, how many have distinct but collinear corners."""
    f = welded_faces
    repeated = (f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2])
    return int(repeated.sum()), int((~repeated).sum())


def _sliver_count(vertices: np.ndarray, faces: np.ndarray, doubled_area: np.ndarray) -> int:
    """Faces whose height (doubled area / longest edge) is below SLIVER_RATIO times the longest edge."""
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    longest2 = np.maximum.reduce([np.einsum("ij,ij->i", d, d) for d in (b - a, c - b, a - c)])
    return int(np.count_nonzero(doubled_area < SLIVER_RATIO * longest2))


def drop_degenerate(vertices: np.ndarray, faces: np.ndarray, welded_faces: np.ndarray, where: str,
                    findings: Findings) -> np.ndarray:
    """The mask of faces to keep: zero-area ones are dropped and counted, slivers kept and counted."""
    _, length = face_normals(vertices, faces)
    extent = float(np.ptp(vertices, axis=0).max()) if len(vertices) else 0.0
    degenerate = length <= max(AREA_EPS, extent * extent * DEGENERATE_RELATIVE)
    if degenerate.any():
        repeated, collinear = _degenerate_kinds(welded_faces[degenerate])
        dropped = count(int(degenerate.sum()), "degenerate (zero-area) face", "degenerate (zero-area) faces")
        findings.add(f"{dropped} dropped ({repeated} with a repeated vertex, {collinear} with collinear corners)", True)
    else:
        findings.add("no degenerate faces")
    if degenerate.all():
        raise MeshError(f"{where}: every face has zero area; a mesh with at least one proper triangle was expected.")
    slivers = _sliver_count(vertices, faces[~degenerate], length[~degenerate])
    if slivers:
        findings.add(f"{count(slivers, 'sliver face', 'sliver faces')} (height < {SLIVER_RATIO:g} of the longest "
                     "edge) kept", True)
    return ~degenerate


def _edges(faces: np.ndarray) -> np.ndarray:
    return np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])


def _edge_keys(edges: np.ndarray) -> np.ndarray:
    """Each edge (a, b) as the one integer a·n + b (n: one more than the largest index), so that counting equal
    edges sorts integers rather than rows."""
    n = np.int64(edges.max()) + 1 if len(edges) else np.int64(1)
    return edges[:, 0].astype(np.int64) * n + edges[:, 1]


def is_closed(faces: np.ndarray) -> bool:
    """Every edge shared by exactly two triangles that run it in opposite directions."""
    if len(faces) == 0:
        return False
    edges = _edges(faces)
    if np.unique(_edge_keys(edges), return_counts=True)[1].max() > 1:
        return False
    undirected = np.unique(_edge_keys(np.sort(edges, axis=1)), return_counts=True)
    return bool(np.all(undirected[1] == 2))


def check_winding(faces: np.ndarray, findings: Findings) -> None:
    """Count the edges that two faces run in the same direction (their windings disagree)."""
    _, counts = np.unique(_edge_keys(_edges(faces)), return_counts=True)
    flipped = int(np.count_nonzero(counts > 1))
    if flipped:
        findings.add(f"winding inconsistent on {count(flipped, 'edge', 'edges')} (faces left as the file gives them)",
                     True)
    else:
        findings.add("winding consistent")


def duplicates_welded(n_vertices: int, n_positions: int, findings: Findings) -> None:
    """Vertices at exactly the position of another were welded for the averaged normals (not news: expected of
    any file that splits corners)."""
    if n_vertices > n_positions:
        findings.add(f"{count(n_vertices - n_positions, 'duplicate vertex', 'duplicate vertices')} (same position "
                     "as another) welded, so the faces around a position share its normal")


def supplied_normals(normals: np.ndarray, vertices: np.ndarray, faces: np.ndarray, where: str,
                     findings: Findings) -> tuple[np.ndarray, np.ndarray]:
    """The supplied normals made usable (tiny components read as 0) and the mask of those of zero length, after
    rejecting NaN, Inf and overflow; reports zero-length, non-unit and against-the-winding normals."""
    reject_nonfinite(where, "supplied normals", "normal", normals)
    if float(np.abs(normals).max(initial=0.0)) > MAX_MAGNITUDE:
        raise MeshError(f"{where}: a supplied vertex normal has a component beyond {MAX_MAGNITUDE:g}; "
                        "normals of moderate length were expected, so the mesh was rejected.")
    normals = np.where(np.abs(normals) < MIN_MAGNITUDE, 0.0, normals)
    length = np.linalg.norm(normals, axis=1)
    zero = length <= ZERO_LENGTH
    if zero.any():
        findings.add(f"{count(int(zero.sum()), 'supplied normal', 'supplied normals')} of zero length replaced by "
                     "averages", True)
    unscaled = int(np.count_nonzero(np.abs(length[~zero] - 1) > UNIT_TOLERANCE))
    if unscaled:
        findings.add(f"{count(unscaled, 'supplied normal', 'supplied normals')} not of unit length rescaled", True)
    unit, _ = face_normals(vertices, faces)
    against = np.einsum("fcj,fj->fc", normals[faces], unit) < 0
    if against.any():
        findings.add(f"{count(int(against.sum()), 'corner has a supplied normal', 'corners have supplied normals')} "
                     f"pointing against the face's winding (n · face normal < 0) on "
                     f"{count(int(against.any(axis=1).sum()), 'face', 'faces')}: the file's normals and its winding "
                     "disagree (used as given)", True)
    if not (zero.any() or unscaled or against.any()):
        findings.add("supplied normals used as given")
    return normals, zero
