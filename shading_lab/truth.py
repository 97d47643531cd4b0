"""Analytic ground truth: a float64 ray caster for the exact sphere, torus, plane and box.

Tessellated meshes approximate these surfaces; this module renders the surfaces themselves, so the study
can say how far each shading mode and tessellation lies from the image the mesh stands for. It reads the
same `DrawList` as the GPU and the reference (projection, model-view, eye-space lights, features, culling)
and shades every pixel with `reference.lighting.shade`, evaluated at the exact eye-space hit point with
the exact normal. Rays leave the eye (the eye-space origin) through pixel centres (x+0.5, y+0.5), row 0
at the top; a hit counts only between the near and far planes, and a closed surface drawn with back-face
culling shows only its front faces, as OpenGL would draw it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import LabError
from .draw_list import DrawItem, DrawList, prepare
from .reference.lighting import safe_normalize, shade
from .scene import Scene

SURFACES: dict[str, str] = {"icosphere": "sphere", "uv_sphere": "sphere", "torus": "torus", "plane": "plane",
                            "cube": "box"}
"""Primitives the ground truth knows exactly, and the surface each one tessellates."""

REAL_ROOT_TOLERANCE = 1e-6
"""A torus root whose imaginary part is below this (relative) is real: only rays within ~1e-12 of tangency blur."""
NEWTON_STEPS = 3


@dataclass(frozen=True)
class Hits:
    """Where each pixel's ray first meets a visible surface: eye-space point and unit normal, owner, facing."""

    position: np.ndarray
    normal: np.ndarray
    owner: np.ndarray
    front: np.ndarray
    distance: np.ndarray

    @property
    def covered(self) -> np.ndarray:
        return self.owner >= 0


@dataclass(frozen=True)
class Truth:
    """The ground-truth image: float64 (H, W, 3) radiance (background where nothing is hit) and its hits."""

    radiance: np.ndarray
    hits: Hits

    @property
    def covered(self) -> np.ndarray:
        return self.hits.covered


def check_supported(scene: Scene) -> None:
    """Refuse scenes with objects that have no exact surface here, naming the first one."""
    for i, obj in enumerate(scene.objects):
        if obj.primitive not in SURFACES:
            what = f"the mesh file {obj.mesh}" if obj.mesh else f"a '{obj.primitive}'"
            named = f" ('{obj.name}')" if obj.name else ""
            raise LabError(f"{scene.path or 'scene'}: objects[{i}]{named} is {what}; the analytic ground truth knows only "
                           f"the exact {', '.join(sorted(set(SURFACES.values())))} "
                           f"(primitives {', '.join(SURFACES)}).")


def eye_rays(projection: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """(H, W, 3) eye-space directions from the eye through each pixel centre, on the plane z = −1."""
    w, h = size
    nx = (2.0 * (np.arange(w) + 0.5) / w) - 1.0
    ny = 1.0 - (2.0 * (np.arange(h) + 0.5) / h)
    gx, gy = np.meshgrid(nx, ny)
    ndc = np.stack([gx, gy, -np.ones_like(gx), np.ones_like(gx)], axis=-1)
    eye = ndc @ np.linalg.inv(projection).T
    eye = eye[..., :3] / eye[..., 3:4]
    return eye / -eye[..., 2:3]


def _params(item: DrawItem) -> dict:
    return dict(item.obj.params)


def _sphere(o: np.ndarray, d: np.ndarray, radius: float) -> np.ndarray:
    """Both ray parameters of |o + t·d| = radius (inf on a miss), from the closest point so that no digits cancel."""
    dd = np.einsum("ij,ij->i", d, d)
    tc = -(d @ o) / dd
    p = o + tc[:, None] * d
    h = radius * radius - np.einsum("ij,ij->i", p, p)
    hit = h >= 0
    half = np.sqrt(np.where(hit, h, 0.0) / dd)
    t = np.stack([tc - half, tc + half], axis=1)
    return np.where(hit[:, None], t, np.inf)


def _torus_quartic(o: np.ndarray, d: np.ndarray, major: float, minor: float):
    """Coefficients of the depressed quartic s⁴ + A·s² + B·s + C in the distance s from the ray's closest point."""
    length = np.sqrt(np.einsum("ij,ij->i", d, d))
    u = d / length[:, None]
    along = u @ o
    p = o - along[:, None] * u
    k = np.einsum("ij,ij->i", p, p) + major * major - minor * minor
    a = u[:, 0] ** 2 + u[:, 2] ** 2
    b = p[:, 0] * u[:, 0] + p[:, 2] * u[:, 2]
    c = p[:, 0] ** 2 + p[:, 2] ** 2
    four_r2 = 4.0 * major * major
    return (2.0 * k - four_r2 * a, -2.0 * four_r2 * b, k * k - four_r2 * c), along, length


def _torus(o: np.ndarray, d: np.ndarray, major: float, minor: float) -> np.ndarray:
    """The four ray parameters where the ray meets (|x|² + R² − r²)² = 4R²(x² + z²) (inf where not real).

    Roots come from the eigenvalues of the companion matrix (backward stable, vectorized over rays),
    polished by Newton steps on the quartic itself (a step is kept only where it lowers the residual, so
    near-double roots of grazing rays cannot be thrown off), so each real root is accurate to float64.
    """
    t = np.full((len(d), 4), np.inf)
    closest = np.linalg.norm(o - ((d @ o) / np.einsum("ij,ij->i", d, d))[:, None] * d, axis=1)
    near = np.flatnonzero(closest <= major + minor)
    if len(near) == 0:
        return t
    (A, B, C), along, length = _torus_quartic(o, d[near], major, minor)
    companion = np.zeros((len(near), 4, 4))
    companion[:, 0, 1], companion[:, 0, 2], companion[:, 0, 3] = -A, -B, -C
    companion[:, 1, 0] = companion[:, 2, 1] = companion[:, 3, 2] = 1.0
    roots = np.linalg.eigvals(companion)
    real = np.abs(roots.imag) <= REAL_ROOT_TOLERANCE * (major + minor + np.abs(roots.real))
    s = roots.real.copy()
    A, B, C = A[:, None], B[:, None], C[:, None]

    def quartic(x: np.ndarray) -> np.ndarray:
        return ((x * x + A) * x + B) * x + C

    f = quartic(s)
    for _ in range(NEWTON_STEPS):
        df = (4.0 * s * s + 2.0 * A) * s + B
        safe = np.abs(df) > 1e-300
        step = np.where(safe, s - f / np.where(safe, df, 1.0), s)
        f_step = quartic(step)
        better = np.abs(f_step) < np.abs(f)
        s, f = np.where(better, step, s), np.where(better, f_step, f)
    t[near] = np.where(real, (s - along[:, None]) / length[:, None], np.inf)
    return np.sort(t, axis=1)


def _plane(o: np.ndarray, d: np.ndarray, size: float | tuple[float, float]) -> np.ndarray:
    """The ray parameter where the ray meets the rectangle y = 0, |x| ≤ w/2, |z| ≤ depth/2 (inf on a miss)."""
    w, depth = (size, size) if isinstance(size, (int, float)) else size
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(d[:, 1] != 0, -o[1] / np.where(d[:, 1] != 0, d[:, 1], 1.0), np.inf)
    x = o[0] + t * d[:, 0]
    z = o[2] + t * d[:, 2]
    inside = np.isfinite(t) & (np.abs(x) <= w / 2) & (np.abs(z) <= depth / 2)
    return np.where(inside, t, np.inf)[:, None]


def _box(o: np.ndarray, d: np.ndarray, half: float) -> np.ndarray:
    """Entry and exit ray parameters of the cube |x|, |y|, |z| ≤ half (slabs; inf on a miss)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        moving = d != 0
        safe = np.where(moving, d, 1.0)
        t1, t2 = (-half - o) / safe, (half - o) / safe
        inside = np.abs(o) <= half
        lo = np.where(moving, np.minimum(t1, t2), np.where(inside, -np.inf, np.inf))
        hi = np.where(moving, np.maximum(t1, t2), np.where(inside, np.inf, -np.inf))
    t_in, t_out = lo.max(axis=1), hi.min(axis=1)
    hit = t_in <= t_out
    return np.where(hit[:, None], np.stack([t_in, t_out], axis=1), np.inf)


def _object_normals(surface: str, points: np.ndarray, params: dict) -> np.ndarray:
    """Outward unit normals of the exact surface at object-space points."""
    if surface == "sphere":
        return points / params["radius"]
    if surface == "plane":
        return np.broadcast_to(np.array([0.0, 1.0, 0.0]), points.shape).copy()
    if surface == "box":
        axis = np.argmax(np.abs(points), axis=-1)
        normals = np.zeros_like(points)
        np.put_along_axis(normals, axis[..., None], np.sign(np.take_along_axis(points, axis[..., None], -1)), -1)
        return normals
    ring = np.sqrt(points[..., 0] ** 2 + points[..., 2] ** 2)
    centre = np.zeros_like(points)
    scale = params["major_radius"] / np.where(ring > 0, ring, 1.0)
    centre[..., 0] = points[..., 0] * scale
    centre[..., 2] = points[..., 2] * scale
    return (points - centre) / params["minor_radius"]


def _intersect(item: DrawItem, rays: np.ndarray, near: float, far: float) -> tuple[np.ndarray, np.ndarray]:
    """The first visible hit of each eye ray with one object: ray parameter (inf on a miss) and eye-space normal."""
    surface = SURFACES[item.obj.primitive]
    params = _params(item)
    inverse = np.linalg.inv(item.modelview)
    o = inverse[:3, 3]
    d = rays @ inverse[:3, :3].T
    if surface == "sphere":
        t = _sphere(o, d, params["radius"])
    elif surface == "torus":
        t = _torus(o, d, params["major_radius"], params["minor_radius"])
    elif surface == "box":
        t = _box(o, d, params["size"] / 2.0)
    else:
        t = _plane(o, d, params["size"])
    finite = np.isfinite(t)
    points = o + np.where(finite, t, 0.0)[..., None] * d[:, None, :]
    normals = _object_normals(surface, points, params) @ item.normal_matrix.T
    normals = safe_normalize(normals)
    facing = np.einsum("ikj,ij->ik", normals, rays)
    ok = finite & (t >= near) & (t <= far)
    if item.cull_back:
        ok &= facing < 0
    t = np.where(ok, t, np.inf)
    first = np.argmin(t, axis=1)
    rows = np.arange(len(t))
    return t[rows, first], normals[rows, first]


def cast(draw_list: DrawList) -> Hits:
    """Cast one ray per pixel centre against every object and keep the nearest visible hit."""
    check_supported(draw_list.scene)
    w, h = draw_list.size
    rays = eye_rays(draw_list.projection, draw_list.size).reshape(-1, 3)
    cam = draw_list.scene.camera
    best = np.full(len(rays), np.inf)
    normal = np.zeros((len(rays), 3))
    owner = np.full(len(rays), -1)
    for index, item in enumerate(draw_list.items):
        t, n = _intersect(item, rays, cam.near, cam.far)
        closer = t < best
        best = np.where(closer, t, best)
        normal[closer] = n[closer]
        owner[closer] = index
    hit = owner >= 0
    position = np.where(hit[:, None], rays * np.where(hit, best, 0.0)[:, None], 0.0)
    front = np.einsum("ij,ij->i", normal, rays) < 0
    shape = (h, w)
    return Hits(position.reshape(h, w, 3), normal.reshape(h, w, 3), owner.reshape(shape),
                front.reshape(shape), np.where(hit, best, np.inf).reshape(shape))


def render_truth(draw_list: DrawList) -> Truth:
    """Float64 ground-truth radiance of a draw list: the exact surfaces shaded by the reference's `shade`."""
    hits = cast(draw_list)
    f = draw_list.features
    image = np.empty((*hits.owner.shape, 3))
    image[:] = draw_list.scene.render.background
    for index, item in enumerate(draw_list.items):
        mask = hits.owner == index
        if not mask.any():
            continue
        P = hits.position[mask]
        N = hits.normal[mask]
        if f.two_sided:
            N = np.where(hits.front[mask][:, None], N, -N)
        image[mask] = shade(P, N, safe_normalize(-P, f.guards), item.material, draw_list.ambient, draw_list.lights, f)
    return Truth(image, hits)


def truth_image(scene: Scene, specular: str | None = None, size: tuple[int, int] | None = None) -> Truth:
    """The ground truth of a scene (the shading mode does not matter: the surface is exact everywhere)."""
    check_supported(scene)
    return render_truth(prepare(scene, specular=specular, size=size))
