"""The NumPy reference renderer: the same draw list as the GPU, rasterized and shaded in float64.

It reads the same `DrawList` (scene, matrices, eye-space lights, features) as the GPU renderer and
knows nothing of OpenGL. The mode only decides where `lighting.shade` is evaluated — the point its
registry entry names (`modes.Mode.evaluated_at`): once per object (ambient), per face centroid (flat),
per vertex then interpolated (Gouraud), or per pixel with the interpolated normal (Phong).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..errors import LabError
from ..draw_list import DrawItem, DrawList, prepare
from ..modes import mode as mode_entry, reference_names
from ..scene import Scene
from .lighting import ambient_term, safe_normalize, shade
from .raster import Coverage, rasterize


def _eye(item: DrawItem) -> tuple[np.ndarray, np.ndarray]:
    """Eye-space positions and (unnormalized, as the vertex shader passes them) normals of a mesh's vertices."""
    mv = item.modelview
    P = item.mesh.vertices @ mv[:3, :3].T + mv[:3, 3]
    N = item.mesh.normals @ item.normal_matrix.T
    return P, N


Evaluator = Callable[[DrawList, DrawItem, Coverage, np.ndarray], np.ndarray]
"""Radiance of the pixels `hit` (a boolean (H, W) mask) covered by one item, shaded at one evaluation point."""


def _at_object(draw_list: DrawList, item: DrawItem, cov: Coverage, hit: np.ndarray) -> np.ndarray:
    """An unlit mode: the ambient term, one constant per object."""
    return np.broadcast_to(ambient_term(item.material, draw_list.ambient, draw_list.features), (int(hit.sum()), 3))


def _at_face(draw_list: DrawList, item: DrawItem, cov: Coverage, hit: np.ndarray) -> np.ndarray:
    """Flat: lit once per triangle, at its centroid, with its face normal (b-a)x(c-a)."""
    f, mat, lights = draw_list.features, item.material, draw_list.lights
    tri, front = cov.tri[hit], cov.front[hit]
    P, _ = _eye(item)
    corners = P[item.mesh.faces]
    center = corners.mean(axis=1)
    Nf = safe_normalize(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), f.guards)
    V = safe_normalize(-center, f.guards)
    color = shade(center, Nf, V, mat, draw_list.ambient, lights, f)
    if f.two_sided:
        back = shade(center, -Nf, V, mat, draw_list.ambient, lights, f)
        return np.where(front[:, None], color[tri], back[tri])
    return color[tri]


def _at_vertex(draw_list: DrawList, item: DrawItem, cov: Coverage, hit: np.ndarray) -> np.ndarray:
    """Gouraud: lit per vertex, clamped as a colour output is, then interpolated."""
    f, mat, lights = draw_list.features, item.material, draw_list.lights
    tri, front = cov.tri[hit], cov.front[hit]
    P, N = _eye(item)
    faces = item.mesh.faces
    Nv = safe_normalize(N, f.guards)
    V = safe_normalize(-P, f.guards)
    color = np.clip(shade(P, Nv, V, mat, draw_list.ambient, lights, f), 0.0, 1.0)
    w = cov.bary[hit][:, :, None]
    out = (color[faces[tri]] * w).sum(axis=1)
    if f.two_sided:
        back = np.clip(shade(P, -Nv, V, mat, draw_list.ambient, lights, f), 0.0, 1.0)
        out = np.where(front[:, None], out, (back[faces[tri]] * w).sum(axis=1))
    return out


def _at_pixel(draw_list: DrawList, item: DrawItem, cov: Coverage, hit: np.ndarray) -> np.ndarray:
    """Phong: position and normal interpolated, the normal renormalized, lit per pixel."""
    f = draw_list.features
    tri, front = cov.tri[hit], cov.front[hit]
    P, N = _eye(item)
    faces = item.mesh.faces
    w = cov.bary[hit][:, :, None]
    Pp = (P[faces[tri]] * w).sum(axis=1)
    Np = safe_normalize((N[faces[tri]] * w).sum(axis=1), f.guards)
    if f.two_sided:
        Np = np.where(front[:, None], Np, -Np)
    return shade(Pp, Np, safe_normalize(-Pp, f.guards), item.material, draw_list.ambient, draw_list.lights, f)


EVALUATORS: dict[str, Evaluator] = {"object": _at_object, "face": _at_face, "vertex": _at_vertex, "pixel": _at_pixel}
"""One per `modes.EVALUATION_POINTS`: a mode's entry names where it is evaluated, never how."""


def evaluator(mode: str) -> Evaluator:
    """The reference's shading for a mode; a mode whose registry entry names no evaluation point is refused."""
    point = mode_entry(mode).evaluated_at
    if point is None:
        raise LabError(f"mode '{mode}' has no NumPy reference: its entry in shading_lab/modes.py names no "
                       f"evaluation point (evaluated_at = None), so it can be rendered but not compared; "
                       f"the modes the reference renders are: {', '.join(reference_names())}.")
    return EVALUATORS[point]


def require_reference(modes: list[str]) -> None:
    """Refuse, before anything is rendered, a mode the reference cannot render (the message `evaluator` gives)."""
    for mode in modes:
        evaluator(mode)


def clip_positions(draw_list: DrawList, item: DrawItem) -> np.ndarray:
    """(T, 3, 4) clip-space corners of an item's triangles, composed in float64."""
    mvp = draw_list.projection @ item.modelview
    v = item.mesh.vertices @ mvp[:3, :3].T + mvp[:3, 3]
    w = item.mesh.vertices @ mvp[3, :3] + mvp[3, 3]
    clip = np.concatenate([v, w[:, None]], axis=1)
    return clip[item.mesh.faces]


@dataclass(frozen=True)
class ReferenceImage:
    """A reference render with its coverage: per pixel the item index and that item's triangle (-1: none)."""

    image: np.ndarray
    owner: np.ndarray
    triangle: np.ndarray


@dataclass(frozen=True)
class Fragments:
    """The reference's rasterization of a draw list: per item, in draw order, its coverage and the pixels it is
    drawn at (depth-tested against the items before it), and the final item and triangle per pixel.

    It depends only on the size, each item's clip-space corners and culling: draw lists of one scene that differ
    in their terms, lights, normals or materials share it, and shading it gives each of them bit for bit what
    rasterizing it again would (`fits` says whether a draw list is one of them)."""

    size: tuple[int, int]
    clips: tuple[np.ndarray, ...]
    culls: tuple[bool, ...]
    layers: tuple[tuple[int, Coverage, np.ndarray], ...]
    owner: np.ndarray
    triangle: np.ndarray

    def fits(self, draw_list: DrawList) -> bool:
        """Whether `draw_list` has this rasterization's geometry (the same size, corners and culling)."""
        return (tuple(draw_list.size) == self.size and len(draw_list.items) == len(self.clips)
                and all(item.cull_back == cull and np.array_equal(clip_positions(draw_list, item), clip)
                        for item, clip, cull in zip(draw_list.items, self.clips, self.culls)))


def rasterize_draw_list(draw_list: DrawList) -> Fragments:
    """Rasterize every item of a draw list once, with the depth test between items (no shading)."""
    w, h = draw_list.size
    depth = np.full((h, w), np.inf)
    owner = np.full((h, w), -1)
    triangle = np.full((h, w), -1)
    clips = tuple(clip_positions(draw_list, item) for item in draw_list.items)
    layers = []
    for index, (item, clip) in enumerate(zip(draw_list.items, clips)):
        cov = rasterize(clip, (w, h), cull="back" if item.cull_back else "none")
        hit = (cov.tri >= 0) & (cov.depth < depth)
        if not hit.any():
            continue
        layers.append((index, cov, hit))
        depth[hit] = cov.depth[hit]
        owner[hit] = index
        triangle[hit] = cov.tri[hit]
    return Fragments((w, h), clips, tuple(item.cull_back for item in draw_list.items), tuple(layers), owner,
                     triangle)


def render_draw_list_detail(draw_list: DrawList, fragments: Fragments | None = None) -> ReferenceImage:
    """Float64 (H, W, 3) radiance of a draw list, with the object and triangle seen at each pixel; `fragments`
    (`rasterize_draw_list` of a draw list with the same geometry) spares rasterizing it again."""
    shade_hit = evaluator(draw_list.mode)
    if fragments is None:
        fragments = rasterize_draw_list(draw_list)
    elif not fragments.fits(draw_list):
        raise ValueError("these fragments were rasterized from another geometry (size, corners or culling)")
    w, h = draw_list.size
    image = np.empty((h, w, 3))
    image[:] = draw_list.scene.render.background
    for index, cov, hit in fragments.layers:
        image[hit] = shade_hit(draw_list, draw_list.items[index], cov, hit)
    return ReferenceImage(image, fragments.owner.copy(), fragments.triangle.copy())


def render_draw_list(draw_list: DrawList, return_coverage: bool = False):
    """Float64 (H, W, 3) radiance of a draw list (and the per-pixel item index, -1 for background)."""
    result = render_draw_list_detail(draw_list)
    if return_coverage:
        return result.image, result.owner
    return result.image


def render_reference(scene: Scene, mode: str | None = None, specular: str | None = None,
                     size: tuple[int, int] | None = None, guards: bool = True) -> np.ndarray:
    """Render a scene with the NumPy reference: float64 (H, W, 3) radiance, row 0 at the top."""
    return render_draw_list(prepare(scene, mode=mode, specular=specular, size=size, guards=guards))
