"""The stability catalogue: every stiff or extreme case as a scene, with what is extreme about it.

The cases are the scene files in `scenes/extreme/` and, for mesh hygiene, small generated meshes (`mesh_cases.py`),
written next to a generated scene because a scene names its mesh by path.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from ...atomic_io import save_text
from ...errors import LabError
from ...meshes import build_mesh
from ...paths import SCENE_DIR
from ...scene import Scene, SceneObject, load_scene, parse_scene
from .mesh_cases import MESHES, obj_text

CATALOGUE_DIR = SCENE_DIR / "extreme"
SPECULARS: tuple[str, ...] = ("phong", "blinn")
"""Each case runs with both specular variants: e·r and Blinn's n·h."""

CASE_NOTES: dict[str, str] = {
    "specular_p0": "p = 0: pow(0, 0) where n·l > 0 but e·r <= 0",
    "specular_p1": "p = 1: the widest lobe",
    "specular_p1000": "p = 1000: highlight a few pixels wide",
    "specular_p1e5": "p = 1e5: one-pixel highlight, underflow next to it",
    "specular_p1e6": "p = 1e6: one pixel that float32 cannot follow",
    "grazing": "n·l = 1e-8: grazing light, specular step at n·l = 0",
    "light_on_surface": "light exactly on a vertex, kc = 0: L = normalize(0), 1/0",
    "light_inside": "point light inside a closed sphere",
    "light_behind_camera": "point and spot light behind the eye",
    "spot_edge_on_vertex": "spot cone edge exactly through vertices",
    "spot_cutoff_0": "spot cutoff 0 degrees: a single lit ray",
    "spot_cutoff_90": "spot cutoff 90 degrees: a half-space",
    "attenuation_kc0": "kc = 0, light 1e-4 above the surface: d -> 0",
    "scale_1000_to_1": "non-uniform scale 1000:1",
    "negative_scale": "negative (mirroring) scales",
    "huge_distance": "sphere 1e5 away, scaled 3e4 to fill the view",
    "far_from_origin": "everything 1e6 from the world origin",
    "tiny": "sphere of radius 1e-4",
    "depth_range": "near 1e-4, far 1e5 (depth precision)",
    "hdr": "intensities of 100",
    "zero_intensity": "all intensities 0",
    "inside_one_sided": "back faces from inside, one-sided",
    "inside_two_sided": "back faces from inside, two-sided",
    "zero_area_faces": "mesh with zero-area faces (dropped on load)",
    "sliver_triangles": "mesh with sliver faces (kept, reported)",
    "duplicate_vertices": "unwelded mesh: every vertex duplicated",
    "opposite_faces": "hourglass apex: a vertex whose face normals sum to 0",
    "supplied_normals": "supplied normals of zero and non-unit length",
    "zero_interpolated_normal": "supplied normals n and -n: Phong normal 0 mid-face",
}
"""Every case of the catalogue, scene files and generated meshes alike, with what is extreme about it."""


@dataclass(frozen=True)
class Case:
    """One scene of the catalogue."""

    name: str
    scene: Scene
    note: str


def scene_cases(names: Sequence[str] | None = None) -> list[Case]:
    """The cases shipped as scene files in scenes/extreme/."""
    paths = sorted(CATALOGUE_DIR.glob("*.toml"))
    return [Case(p.stem, load_scene(p), CASE_NOTES.get(p.stem, "")) for p in paths if names is None or p.stem in names]


_TOP_DOWN = {"position": [0.0, 4.0, 0.0], "target": [0.0, 0.0, 0.0], "up": [0.0, 0.0, -1.0], "fov_y": 40.0}
_SIDE = {"position": [0.0, 0.6, 3.6], "target": [0.0, 0.0, 0.0], "fov_y": 45.0}
_LIGHTS = [{"type": "directional", "direction": [0.4, -1.0, -0.3], "color": [0.7, 0.7, 0.7]},
           {"type": "point", "position": [1.0, 2.5, 1.5], "color": [0.5, 0.5, 0.5]}]
_MATERIAL = {"ka": [0.2, 0.2, 0.25], "kd": [0.4, 0.45, 0.6], "ks": [0.5, 0.5, 0.5], "shininess": 24.0}


def mesh_cases(folder: Path, names: Sequence[str] | None = None) -> list[Case]:
    """Write each mesh case's OBJ file into `folder` and return the cases, scenes naming those files."""
    folder.mkdir(parents=True, exist_ok=True)
    cases = []
    for name, build in MESHES.items():
        if names is not None and name not in names:
            continue
        vertices, faces, normals = build()
        save_text(folder / f"{name}.obj", obj_text(vertices, faces, normals))
        side = name in ("duplicate_vertices", "opposite_faces")
        data = {
            "render": {"size": [65, 65], "background": [0.05, 0.05, 0.08]},
            "camera": dict(_SIDE if side else _TOP_DOWN),
            "ambient": {"color": [0.2, 0.2, 0.2]},
            "lights": [dict(light) for light in _LIGHTS],
            "objects": [{"mesh": f"{name}.obj", "normals": "file" if normals is not None else "average",
                         "material": dict(_MATERIAL)}],
        }
        cases.append(Case(name, parse_scene(data, folder / f"{name}.toml"), CASE_NOTES[name]))
    return cases


def rejected_meshes(folder: Path) -> list[str]:
    """Write meshes with NaN and Inf in their data and return what loading each one says (a MeshError each)."""
    quad = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]])
    faces = np.array([[0, 1, 2], [0, 2, 3]])
    bad_vertex = quad.copy()
    bad_vertex[2, 0] = np.nan
    bad_normals = np.tile([0.0, 0.0, 1.0], (4, 1))
    bad_normals[3, 1] = np.inf
    messages = []
    for name, (v, n, method) in {"nan_vertex": (bad_vertex, None, "average"),
                                  "inf_normal": (quad, bad_normals, "file")}.items():
        path = save_text(folder / f"{name}.obj", obj_text(v, faces, n))
        try:
            build_mesh(SceneObject(mesh=path.resolve(), normals=method))
        except LabError as exc:
            messages.append(str(exc))
        else:
            messages.append(f"{path}: loaded although it holds NaN or Inf (a bug)")
    return messages


def catalogue(mesh_folder: Path, names: Sequence[str] | None = None) -> list[Case]:
    """Every case: the scene files, then the generated mesh cases (their OBJ files written to `mesh_folder`)."""
    cases = scene_cases(names) + mesh_cases(mesh_folder, names)
    if names is not None:
        unknown = sorted(set(names) - {c.name for c in cases})
        if unknown:
            raise LabError(f"no stability case named {', '.join(repr(u) for u in unknown)}; "
                           f"the cases are: {', '.join(CASE_NOTES)}.")
    return cases

