"""Each mode draws what its definition implies, checked on the GPU (both backends) against hand formulas.

The expected colours here are written from the lecture's formula in plain NumPy, independently of
`reference/lighting.py`, for a quad seen head-on (so every pixel's surface point is known exactly).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from shading_lab.draw_list import prepare
from shading_lab.reference.raster import rasterize
from shading_lab.reference.render import clip_positions
from support.scenes import make_scene

SIZE = 48
FOV = 60.0
EYE_Z = 3.0
MATERIAL = {"ka": [0.2, 0.1, 0.05], "kd": [0.6, 0.5, 0.4], "ks": [0.5, 0.6, 0.7], "shininess": 12.0}
AMBIENT = [0.3, 0.4, 0.5]
FLOAT32_TOLERANCE = 2e-4

LIGHTS = {
    "directional": {"type": "directional", "direction": [-0.3, -0.4, -1.0], "color": [0.9, 0.8, 0.7]},
    "point": {"type": "point", "position": [0.4, 0.3, 0.8], "color": [1.0, 0.9, 0.6],
              "attenuation": [0.5, 0.3, 0.2]},
    "spot": {"type": "spot", "position": [0.1, -0.1, 1.0], "direction": [0.0, 0.0, -1.0], "cutoff": 25.0,
             "exponent": 3.0, "color": [1.0, 1.0, 0.8], "attenuation": [1.0, 0.2, 0.0]},
}


def _quad_scene(light: dict, mode: str, specular: str = "phong", subdivisions: int = 1,
                material: dict = MATERIAL) -> object:
    return make_scene({
        "render": {"size": [SIZE, SIZE], "mode": mode, "specular": specular, "background": [0, 0, 0]},
        "camera": {"position": [0, 0, EYE_Z], "target": [0, 0, 0], "fov_y": FOV, "near": 0.5, "far": 10},
        "ambient": {"color": AMBIENT},
        "lights": [light],
        "objects": [{"primitive": "plane", "size": 4.0, "subdivisions": subdivisions, "rotate": [90, 0, 0],
                     "material": material}],
    })


def _pixel_points() -> np.ndarray:
    """World (= model, z = 0) points under every pixel centre of the head-on view, (H, W, 3), row 0 on top."""
    t = math.tan(math.radians(FOV / 2))
    c = (np.arange(SIZE) + 0.5) / SIZE * 2 - 1
    x = c[None, :] * t * EYE_Z
    y = -c[:, None] * t * EYE_Z
    return np.stack(np.broadcast_arrays(x, y, np.zeros((SIZE, SIZE))), axis=-1)


def _hand_formula(P: np.ndarray, light: dict, specular: str, material: dict = MATERIAL,
                  gate: bool = True) -> np.ndarray:
    """R = ka·Ia + att·spot·[kd·I·max(0, n·l) + ks·I·max(0, e·r)^p] for the quad (n = +z), written out;
    the specular term is zero where n·l ≤ 0 (`gate=False` leaves that out, to show that it matters)."""
    ka, kd, ks, p = (np.array(material[k]) for k in ("ka", "kd", "ks", "shininess"))
    I = np.array(light["color"])
    n = np.array([0.0, 0.0, 1.0])
    e = np.array([0.0, 0.0, EYE_Z]) - P
    e /= np.linalg.norm(e, axis=-1, keepdims=True)
    att = np.ones(P.shape[:-1])
    spot = np.ones(P.shape[:-1])
    if light["type"] == "directional":
        d = np.array(light["direction"])
        l = np.broadcast_to(-d / np.linalg.norm(d), P.shape)
    else:
        v = np.array(light["position"]) - P
        dist = np.linalg.norm(v, axis=-1)
        l = v / dist[..., None]
        kc, kl, kq = light["attenuation"]
        att = 1 / (kc + kl * dist + kq * dist ** 2)
        if light["type"] == "spot":
            cos_angle = -(l @ np.array(light["direction"]))
            spot = np.where(cos_angle >= math.cos(math.radians(light["cutoff"])),
                            np.maximum(cos_angle, 0) ** light["exponent"], 0.0)
    ndl = l @ n
    if specular == "phong":
        r = 2 * ndl[..., None] * n - l
        s = np.maximum(0, np.einsum("...i,...i", e, r))
    else:
        h = l + e
        h /= np.linalg.norm(h, axis=-1, keepdims=True)
        s = np.maximum(0, h @ n)
    spec = np.where(ndl > 0, s ** p, 0.0) if gate else s ** p
    direct = kd * I * np.maximum(0, ndl)[..., None] + ks * I * spec[..., None]
    return ka * np.array(AMBIENT) + (att * spot)[..., None] * direct


@pytest.mark.parametrize("specular", ["phong", "blinn"])
@pytest.mark.parametrize("light", sorted(LIGHTS))
def test_phong_mode_pixels_equal_the_formula(renderer, light, specular):
    image = renderer.render(_quad_scene(LIGHTS[light], "phong", specular))
    expected = _hand_formula(_pixel_points(), LIGHTS[light], specular)
    assert np.abs(image - expected).max() < FLOAT32_TOLERANCE
    if light == "spot":
        lit = expected[..., 0] > (np.array(MATERIAL["ka"]) * AMBIENT)[0] + 1e-9
        assert 0.05 < lit.mean() < 0.9, "the test view must contain both sides of the cone edge"


@pytest.mark.parametrize("specular", ["phong", "blinn"])
def test_no_highlight_from_a_light_behind_the_surface(renderer, specular):
    """n·l < 0 while e·r > 0 (or n·h > 0) over much of the quad: the specular term must stay zero there."""
    light = {"type": "directional", "direction": [-0.99, 0.0, 0.14], "color": [1, 1, 1]}
    material = dict(MATERIAL, shininess=1.0)
    image = renderer.render(_quad_scene(light, "phong", specular, material=material))
    points = _pixel_points()
    expected = _hand_formula(points, light, specular, material)
    assert np.abs(image - expected).max() < FLOAT32_TOLERANCE
    ungated = _hand_formula(points, light, specular, material, gate=False)
    assert np.abs(ungated - expected).max() > 0.1, "the view must be one where the gate changes the picture"


def test_spot_cone_edge_is_sharp_at_the_cutoff(renderer):
    light = dict(LIGHTS["spot"], exponent=0.0, position=[0.0, 0.0, 1.0])
    image = renderer.render(_quad_scene(light, "phong"))
    r = np.linalg.norm(_pixel_points()[..., :2], axis=-1)
    edge = math.tan(math.radians(light["cutoff"]))
    ambient_only = np.array(MATERIAL["ka"]) * AMBIENT
    inside, outside = r < edge * 0.97, r > edge * 1.03
    assert inside.any() and outside.any()
    assert np.all(image[inside][:, 0] > ambient_only[0] + 0.1)
    assert np.allclose(image[outside], ambient_only, atol=1e-6)


def _triangle_ids(scene) -> tuple[np.ndarray, np.ndarray]:
    draw_list = prepare(scene)
    cov = rasterize(clip_positions(draw_list, draw_list.items[0]), draw_list.size, cull="none")
    tri = cov.tri
    interior = np.zeros_like(tri, dtype=bool)
    core = tri[1:-1, 1:-1]
    interior[1:-1, 1:-1] = (core >= 0) & (core == tri[:-2, 1:-1]) & (core == tri[2:, 1:-1]) \
        & (core == tri[1:-1, :-2]) & (core == tri[1:-1, 2:])
    return tri, interior


@pytest.mark.parametrize("light", sorted(LIGHTS))
def test_flat_mode_is_the_formula_at_each_centroid_one_colour_per_triangle(renderer, light):
    scene = _quad_scene(LIGHTS[light], "flat", subdivisions=2)
    image = renderer.render(scene)
    tri, interior = _triangle_ids(scene)
    draw_list = prepare(scene)
    mesh, model = draw_list.items[0].mesh, np.linalg.inv(draw_list.view) @ draw_list.items[0].modelview
    centroids = (mesh.vertices[mesh.faces].mean(axis=1) @ model[:3, :3].T) + model[:3, 3]
    expected = _hand_formula(centroids, LIGHTS[light], "phong")
    seen = np.unique(tri[interior])
    assert len(seen) >= 6
    for t in seen:
        pixels = image[interior & (tri == t)]
        assert np.ptp(pixels, axis=0).max() == 0.0, "one colour per triangle"
        assert np.abs(pixels[0] - expected[t]).max() < FLOAT32_TOLERANCE


@pytest.mark.parametrize("light", ["point", "spot"])
def test_gouraud_colour_is_linear_across_each_triangle(renderer, light):
    spec = dict(LIGHTS[light], cutoff=85.0, exponent=1.0) if light == "spot" else LIGHTS[light]
    scene = _quad_scene(spec, "gouraud", subdivisions=2)
    image = renderer.render(scene).astype(np.float64)
    tri, interior = _triangle_ids(scene)
    ys, xs = np.mgrid[0:SIZE, 0:SIZE]
    for t in np.unique(tri[interior]):
        mask = interior & (tri == t)
        A = np.stack([xs[mask], ys[mask], np.ones(mask.sum())], axis=1)
        for ch in range(3):
            coef, *_ = np.linalg.lstsq(A, image[mask][:, ch], rcond=None)
            assert np.abs(A @ coef - image[mask][:, ch]).max() < 1e-5
    assert np.ptp(image[interior][:, 0]) > 0.02, "the colour must actually vary for the test to mean anything"


def test_phong_shows_a_highlight_inside_a_big_triangle_that_gouraud_misses(renderer):
    light = {"type": "point", "position": [0.0, 0.0, 0.6], "color": [1, 1, 1]}
    scene = _quad_scene(light, "phong")
    phong = renderer.render(scene)
    gouraud = renderer.render(scene, mode="gouraud")
    _, interior = _triangle_ids(scene)
    peak = np.unravel_index(np.argmax(phong.sum(axis=2) * interior), interior.shape)
    assert interior[peak] and abs(peak[0] - SIZE / 2) < 4 and abs(peak[1] - SIZE / 2) < 4
    assert phong[peak].min() > gouraud[interior].max(axis=0).max() + 0.3


def _ellipsoid_scene(scale: list[float], light_dir: list[float]) -> object:
    return make_scene({
        "render": {"size": [64, 64], "mode": "phong", "terms": ["diffuse"]},
        "camera": {"position": [0, 0, 6], "fov_y": 40, "near": 1, "far": 20},
        "lights": [{"type": "directional", "direction": light_dir}],
        "objects": [{"primitive": "icosphere", "subdivisions": 5, "scale": scale,
                     "material": {"kd": [1, 1, 1], "ks": [0, 0, 0]}}],
    })


def test_nonuniform_scale_lights_with_the_true_ellipsoid_normal(renderer):
    a, b, c = 2.0, 0.7, 1.0
    light_dir = np.array([-1.0, -1.0, -1.0])
    image = renderer.render(_ellipsoid_scene([a, b, c], list(light_dir)))
    l = -light_dir / np.linalg.norm(light_dir)
    t = math.tan(math.radians(20))
    checked = 0
    for row in range(8, 56, 6):
        for col in range(4, 60, 6):
            d = np.array([((col + 0.5) / 32 - 1) * t, (1 - (row + 0.5) / 32) * t, -1.0])
            o = np.array([0, 0, 6.0])
            k = np.array([1 / a ** 2, 1 / b ** 2, 1 / c ** 2])
            qa, qb, qc = (k * d * d).sum(), 2 * (k * o * d).sum(), (k * o * o).sum() - 1
            disc = qb * qb - 4 * qa * qc
            if disc <= 0.05:
                continue
            p = o + d * (-qb - math.sqrt(disc)) / (2 * qa)
            n = p * k
            n /= np.linalg.norm(n)
            assert image[row, col, 0] == pytest.approx(max(0.0, n @ l), abs=0.03), (row, col)
            checked += 1
    assert checked > 20


def test_negative_scale_keeps_winding_and_lighting_right(renderer):
    base = {
        "render": {"size": [96, 72], "mode": "phong"},
        "camera": {"position": [0, 0.8, 3.4], "fov_y": 40},
        "lights": [{"type": "point", "position": [1.5, 1.5, 2.0]}],
        "objects": [{"primitive": "teapot", "subdivisions": 4}],
    }
    mirrored = {**base, "lights": [{"type": "point", "position": [-1.5, 1.5, 2.0]}],
                "objects": [{"primitive": "teapot", "subdivisions": 4, "scale": [-1, 1, 1]}]}
    a = renderer.render(make_scene(base))
    b = renderer.render(make_scene(mirrored))
    diff = np.abs(a[:, ::-1] - b).max(axis=2)
    assert (diff > 2 / 255).mean() < 0.01, "the mirror image must match except along silhouette edges"
    assert a.max() > 0.5


@pytest.mark.osmesa
def test_backends_render_identical_images():
    from shading_lab.gpu.renderer import Renderer

    scene = _quad_scene(LIGHTS["spot"], "phong")
    with Renderer(backend="egl") as egl, Renderer(backend="osmesa") as osmesa:
        assert egl.backend == "egl" and osmesa.backend == "osmesa"
        for mode in ("ambient", "flat", "gouraud", "phong"):
            assert np.array_equal(egl.render(scene, mode=mode), osmesa.render(scene, mode=mode)), mode
