"""The NumPy reference checked on its own, so that it does not merely agree with the GPU.

A head-on quad seen by a camera at the origin looking down −Z (so eye space is world space): every
pixel centre's surface point is known in closed form, and the expected colours come from numbers worked
out by hand (at the image centre) or from the lecture's formula written out below in plain scalar
Python, independent of `shading_lab.reference.lighting`.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from support.scenes import make_scene
from shading_lab.draw_list import prepare
from shading_lab.reference.render import render_draw_list, render_reference
from shading_lab.scene import MODES, load_scene

W, H = 41, 31
"""Odd sizes, so the centre pixel's centre is the image centre; not square, so x and y cannot be swapped."""
DEPTH = 2.0
"""The quad lies in the plane z = −DEPTH and covers the whole view."""
ASPECT = W / H
CENTRE = (H // 2, W // 2)
KA, KD, KS, P = (0.2, 0.4, 0.0), (0.4, 0.2, 0.8), (0.2, 0.2, 0.2), 2.0
IA = (0.5, 0.5, 0.5)
COS60, SIN60 = 0.5, math.sqrt(3) / 2
LIT_FROM_60 = (SIN60, 0.0, COS60)
"""Unit vector from the centre point towards the light: 60° from the normal, in the x-z plane."""
ROOT = Path(__file__).resolve().parent.parent


def quad_scene(lights: list[dict], ka=KA, kd=KD, ks=KS, shininess=P, specular: str = "phong",
               mode: str = "phong", size: tuple[int, int] = (W, H)):
    """A 8×8 quad facing +Z at z = −DEPTH, camera at the origin with a 90° vertical field of view."""
    return make_scene({
        "render": {"size": list(size), "background": [0.0, 0.0, 0.0], "mode": mode, "specular": specular},
        "camera": {"position": [0.0, 0.0, 0.0], "target": [0.0, 0.0, -1.0], "up": [0.0, 1.0, 0.0],
                   "fov_y": 90.0, "near": 0.1, "far": 100.0},
        "ambient": {"color": list(IA)},
        "lights": lights,
        "objects": [{"primitive": "plane", "size": 8.0, "subdivisions": 1, "rotate": [90.0, 0.0, 0.0],
                     "translate": [0.0, 0.0, -DEPTH],
                     "material": {"ka": list(ka), "kd": list(kd), "ks": list(ks), "shininess": shininess}}],
    })


def surface_point(row: int, col: int, size: tuple[int, int] = (W, H)) -> tuple[float, float, float]:
    """Where the ray through a pixel centre (row 0 at the top) meets the plane z = −DEPTH."""
    w, h = size
    x_ndc = 2 * (col + 0.5) / w - 1
    y_ndc = 1 - 2 * (row + 0.5) / h
    return (DEPTH * x_ndc * w / h, DEPTH * y_ndc, -DEPTH)


# --- the model in plain scalars: R = ka·Ia + Σ att·spot·[kd·I·max(0, n·l) + ks·I·max(0, e·r)^p] -----------


def _sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def _dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def _unit(a):
    n = math.sqrt(_dot(a, a))
    return tuple(x / n for x in a)


def scalar_model(point, normal, lights: list[dict], ka=KA, kd=KD, ks=KS, p=P, blinn=False) -> np.ndarray:
    """The lecture's formula at one surface point, eye at the origin; `lights` as in the scene dicts."""
    v = _unit(tuple(-c for c in point))
    color = [a * i for a, i in zip(ka, IA)]
    for light in lights:
        intensity = light.get("color", (1.0, 1.0, 1.0))
        if light["type"] == "directional":
            l, factor = _unit(tuple(-c for c in light["direction"])), 1.0
        else:
            to_light = _sub(light["position"], point)
            d = math.sqrt(_dot(to_light, to_light))
            l = _unit(to_light)
            kc, kl, kq = light.get("attenuation", (1.0, 0.0, 0.0))
            factor = 1.0 / (kc + kl * d + kq * d * d)
            if light["type"] == "spot":
                cos_angle = _dot(tuple(-c for c in l), _unit(light["direction"]))
                inside = cos_angle >= math.cos(math.radians(light["cutoff"]))
                factor *= max(0.0, cos_angle) ** light["exponent"] if inside else 0.0
        n_dot_l = _dot(normal, l)
        if blinn:
            s = max(0.0, _dot(normal, _unit(tuple(a + b for a, b in zip(l, v)))))
        else:
            r = tuple(2 * n_dot_l * n - c for n, c in zip(normal, l))
            s = max(0.0, _dot(v, r))
        spec = s ** p if n_dot_l > 0 else 0.0
        for ch in range(3):
            color[ch] += factor * intensity[ch] * (kd[ch] * max(0.0, n_dot_l) + ks[ch] * spec)
    return np.array(color)


# --- lights of each type, all arriving at the image centre from 60° off the normal ------------------------

CENTRE_POINT = (0.0, 0.0, -DEPTH)
LIGHT_POSITION = tuple(c + 2.0 * u for c, u in zip(CENTRE_POINT, LIT_FROM_60))
"""Two units from the centre point along LIT_FROM_60."""
ATTENUATION = (1.0, 0.5, 0.25)
"""At distance 2: 1/(1 + 0.5·2 + 0.25·4) = 1/3."""
LIGHTS = {
    "directional": {"type": "directional", "direction": [-c for c in LIT_FROM_60]},
    "point": {"type": "point", "position": list(LIGHT_POSITION), "attenuation": list(ATTENUATION)},
    "spot": {"type": "spot", "position": list(LIGHT_POSITION), "attenuation": list(ATTENUATION),
             "direction": [-c for c in LIT_FROM_60], "cutoff": 40.0, "exponent": 3.0},
}

# At the centre: n·l = cos 60° = 1/2. Phong: r = 2(n·l)n − l = (−√3/2, 0, 1/2) and e = (0, 0, 1), so
# e·r = 1/2 and (e·r)² = 1/4. Blinn: h = normalize(l + e) = (1/2, 0, √3/2), n·h = √3/2, (n·h)² = 3/4.
# ka·Ia = (0.1, 0.2, 0); kd·(n·l) = (0.2, 0.1, 0.4); ks·s² = 0.05 (Phong) or 0.15 (Blinn).
# The point and spot lights are 2 away with attenuation 1/3; the spot points straight at the centre (factor 1).
HAND_CENTRE = {
    ("directional", "phong"): (0.1 + 0.2 + 0.05, 0.2 + 0.1 + 0.05, 0.0 + 0.4 + 0.05),
    ("directional", "blinn"): (0.1 + 0.2 + 0.15, 0.2 + 0.1 + 0.15, 0.0 + 0.4 + 0.15),
    ("point", "phong"): (0.1 + (0.2 + 0.05) / 3, 0.2 + (0.1 + 0.05) / 3, (0.4 + 0.05) / 3),
    ("point", "blinn"): (0.1 + (0.2 + 0.15) / 3, 0.2 + (0.1 + 0.15) / 3, (0.4 + 0.15) / 3),
    ("spot", "phong"): (0.1 + (0.2 + 0.05) / 3, 0.2 + (0.1 + 0.05) / 3, (0.4 + 0.05) / 3),
    ("spot", "blinn"): (0.1 + (0.2 + 0.15) / 3, 0.2 + (0.1 + 0.15) / 3, (0.4 + 0.15) / 3),
}


def test_eye_space_is_world_space():
    draw_list = prepare(quad_scene([LIGHTS["directional"]]))
    np.testing.assert_allclose(draw_list.view, np.eye(4), atol=1e-15)


@pytest.mark.parametrize("specular", ("phong", "blinn"))
@pytest.mark.parametrize("kind", LIGHTS)
def test_centre_pixel_by_hand(kind: str, specular: str):
    image = render_reference(quad_scene([LIGHTS[kind]], specular=specular))
    np.testing.assert_allclose(image[CENTRE], HAND_CENTRE[(kind, specular)], rtol=0, atol=1e-12)


@pytest.mark.parametrize("specular", ("phong", "blinn"))
@pytest.mark.parametrize("kind", LIGHTS)
def test_phong_mode_every_pixel(kind: str, specular: str):
    """Per pixel: the scalar formula at each pixel centre's surface point with the plane's normal."""
    image = render_reference(quad_scene([LIGHTS[kind]], specular=specular))
    expected = np.array([[scalar_model(surface_point(r, c), (0.0, 0.0, 1.0), [LIGHTS[kind]],
                                       blinn=specular == "blinn") for c in range(W)] for r in range(H)])
    np.testing.assert_allclose(image, expected, rtol=0, atol=1e-12)


def test_spot_cone_inside_and_outside():
    """Outside the cone only ka·Ia is left; inside, the spot factor cos(angle)^exponent applies."""
    spot = LIGHTS["spot"]
    image = render_reference(quad_scene([spot]))
    axis = _unit(spot["direction"])
    cos_cut = math.cos(math.radians(spot["cutoff"]))
    inside = outside = 0
    for r in range(H):
        for c in range(W):
            pt = surface_point(r, c)
            cos_angle = _dot(_unit(_sub(pt, spot["position"])), axis)
            if cos_angle < cos_cut - 1e-9:
                outside += 1
                np.testing.assert_array_equal(image[r, c], np.array(KA) * np.array(IA))
            elif cos_angle > cos_cut + 1e-9:
                inside += 1
                assert np.all(image[r, c] > np.array(KA) * np.array(IA) + 1e-3)
    assert inside > 20 and outside > 20


def _quad_corners() -> dict[str, tuple[float, float, float]]:
    """The plane primitive's corners after rotating 90° about X and moving to z = −DEPTH."""
    return {"a": (-4.0, 4.0, -DEPTH), "b": (-4.0, -4.0, -DEPTH), "c": (4.0, 4.0, -DEPTH), "e": (4.0, -4.0, -DEPTH)}


def _triangle_of(x: float, y: float) -> str:
    """The plane's faces are (a, b, e), below the diagonal y = −x, and (a, e, c), above it."""
    return "abe" if y < -x else "aec"


def _barycentric(pt, tri) -> tuple[float, float, float]:
    (x, y, _), ((x0, y0, _), (x1, y1, _), (x2, y2, _)) = pt, tri
    det = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
    l1 = ((x - x0) * (y2 - y0) - (x2 - x0) * (y - y0)) / det
    l2 = ((x1 - x0) * (y - y0) - (x - x0) * (y1 - y0)) / det
    return (1 - l1 - l2, l1, l2)


@pytest.mark.parametrize("specular", ("phong", "blinn"))
@pytest.mark.parametrize("kind", LIGHTS)
def test_flat_mode_lights_each_triangle_once_at_its_centroid(kind: str, specular: str):
    image = render_reference(quad_scene([LIGHTS[kind]], specular=specular, mode="flat"))
    corners = _quad_corners()
    colour = {}
    for name in ("abe", "aec"):
        centroid = tuple(sum(corners[v][i] for v in name) / 3 for i in range(3))
        colour[name] = scalar_model(centroid, (0.0, 0.0, 1.0), [LIGHTS[kind]], blinn=specular == "blinn")
    checked = 0
    for r in range(H):
        for c in range(W):
            x, y, _ = surface_point(r, c)
            if abs(x + y) < 1e-9:
                continue
            np.testing.assert_allclose(image[r, c], colour[_triangle_of(x, y)], rtol=0, atol=1e-12)
            checked += 1
    assert checked > W * H * 0.9
    assert np.abs(colour["abe"] - colour["aec"]).max() > 1e-3, "the two triangles should differ in colour"


@pytest.mark.parametrize("specular", ("phong", "blinn"))
@pytest.mark.parametrize("kind", LIGHTS)
def test_gouraud_mode_interpolates_clamped_vertex_colours(kind: str, specular: str):
    """The quad is parallel to the image plane, so perspective-correct weights are the planar barycentrics."""
    image = render_reference(quad_scene([LIGHTS[kind]], specular=specular, mode="gouraud"))
    corners = _quad_corners()
    vertex = {k: np.clip(scalar_model(p, (0.0, 0.0, 1.0), [LIGHTS[kind]], blinn=specular == "blinn"), 0, 1)
              for k, p in corners.items()}
    for r in range(H):
        for c in range(W):
            pt = surface_point(r, c)
            name = _triangle_of(pt[0], pt[1])
            weights = _barycentric(pt, [corners[v] for v in name])
            expected = sum(wt * vertex[v] for wt, v in zip(weights, name))
            np.testing.assert_allclose(image[r, c], expected, rtol=0, atol=1e-12)


def test_gouraud_clamps_vertex_colours_before_interpolating():
    """With a light of intensity 3 some vertex colours exceed 1; OpenGL clamps them first, then interpolates."""
    light = {"type": "directional", "direction": [-0.6, -0.3, -1.0], "color": [3.0, 3.0, 3.0]}
    image = render_reference(quad_scene([light], mode="gouraud"))
    corners = _quad_corners()
    lights = [light]
    raw = {k: scalar_model(p, (0.0, 0.0, 1.0), lights) for k, p in corners.items()}
    assert max(v.max() for v in raw.values()) > 1.2
    unclamped_differs = False
    for r in range(H):
        for c in range(W):
            pt = surface_point(r, c)
            name = _triangle_of(pt[0], pt[1])
            weights = _barycentric(pt, [corners[v] for v in name])
            clamped = sum(wt * np.clip(raw[v], 0, 1) for wt, v in zip(weights, name))
            np.testing.assert_allclose(image[r, c], clamped, rtol=0, atol=1e-12)
            unclamped = sum(wt * raw[v] for wt, v in zip(weights, name))
            unclamped_differs |= bool(np.abs(unclamped - clamped).max() > 0.05)
    assert unclamped_differs


def test_ambient_mode_is_ka_times_ia_everywhere():
    image = render_reference(quad_scene([LIGHTS["point"]], mode="ambient"))
    np.testing.assert_array_equal(image, np.broadcast_to(np.array(KA) * np.array(IA), image.shape))


@pytest.mark.parametrize("specular", ("phong", "blinn"))
@pytest.mark.parametrize("target", [(8, 29), (22, 6), (15, 20)])
def test_specular_peak_is_at_the_mirror_pixel(target: tuple[int, int], specular: str):
    """A point light placed on the mirror ray of one pixel centre: e·r = 1 (and n·h = 1) exactly there."""
    row, col = target
    pt = surface_point(row, col)
    incoming = _unit(pt)
    mirrored = (incoming[0], incoming[1], -incoming[2])
    light = {"type": "point", "position": [p + 1.5 * m for p, m in zip(pt, mirrored)]}
    image = render_reference(quad_scene([light], ka=(0, 0, 0), kd=(0, 0, 0), ks=(1, 1, 1), shininess=50.0,
                                        specular=specular))
    peak = np.unravel_index(np.argmax(image[:, :, 0]), (H, W))
    assert peak == (row, col)
    assert image[row, col, 0] == pytest.approx(1.0, abs=1e-12)
    neighbours = image[row - 1:row + 2, col - 1:col + 2, 0].copy()
    neighbours[1, 1] = 0.0
    assert neighbours.max() < 1.0 - 1e-4


@pytest.mark.parametrize("mode", ("flat", "gouraud", "phong"))
@pytest.mark.parametrize("degrees", (0.0, 30.0, 45.0, 60.0, 75.0, 89.0, 90.0, 120.0, 180.0))
def test_lamberts_cosine_law(degrees: float, mode: str):
    """kd = 1, I = 1, no ambient or specular: radiance is max(0, cos θ) on every pixel."""
    t = math.radians(degrees)
    light = {"type": "directional", "direction": [-math.sin(t), 0.0, -math.cos(t)]}
    image = render_reference(quad_scene([light], ka=(0, 0, 0), kd=(1, 1, 1), ks=(0, 0, 0), mode=mode))
    np.testing.assert_allclose(image, max(0.0, math.cos(t)), rtol=0, atol=1e-12)


SCENE_FILES = sorted((ROOT / "scenes").glob("*.toml")) + sorted((ROOT / "tests" / "scenes").glob("*.toml"))


@pytest.mark.parametrize("path", SCENE_FILES, ids=[p.stem for p in SCENE_FILES])
def test_scenes_render_without_nan(path: Path):
    scene = load_scene(path)
    for mode in MODES:
        for specular in ("phong", "blinn"):
            image, owner = render_draw_list(prepare(scene, mode=mode, specular=specular, size=(96, 72)),
                                        return_coverage=True)
            assert np.isfinite(image).all(), f"{path.name}, {mode}, {specular}: NaN or Inf in the reference"
            assert (owner >= 0).any()


@pytest.mark.parametrize("mode", MODES)
def test_light_on_the_surface_and_zero_exponent_stay_finite(mode: str):
    """A point light exactly on a pixel's surface point (d = 0, l undefined) and p = 0 (0⁰ = 1)."""
    light = {"type": "point", "position": list(CENTRE_POINT), "attenuation": [0.0, 0.0, 1.0]}
    image = render_reference(quad_scene([light], shininess=0.0, mode=mode))
    assert np.isfinite(image).all()
