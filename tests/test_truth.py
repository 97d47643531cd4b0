"""The analytic ground truth on its own: hand-computed pixels of the exact sphere, torus and plane."""

from __future__ import annotations

import math

import numpy as np
import pytest

from support.scenes import make_scene
from shading_lab.errors import LabError
from shading_lab.draw_list import prepare
from shading_lab.truth import cast, eye_rays, render_truth, truth_image

KA, KD, KS, P = (0.2, 0.1, 0.05), (0.5, 0.6, 0.7), (0.3, 0.25, 0.2), 12.0
IA, I = (0.4, 0.3, 0.2), (0.9, 0.8, 1.0)
FOV = 40.0
CAMERA_Z = 4.0


def _scene(obj: dict, lights: list[dict], size=(101, 101), camera: dict | None = None, render: dict | None = None):
    return make_scene({
        "render": {"size": list(size), "background": [0.0, 0.0, 0.0], **(render or {})},
        "camera": camera or {"position": [0.0, 0.0, CAMERA_Z], "target": [0.0, 0.0, 0.0], "fov_y": FOV},
        "ambient": {"color": list(IA)},
        "lights": lights,
        "objects": [{**obj, "material": {"ka": list(KA), "kd": list(KD), "ks": list(KS), "shininess": P}}],
    })


def _model(n_dot_l: float, e_dot_r: float, att: float = 1.0) -> np.ndarray:
    """R = ka·Ia + att·[kd·I·n·l + ks·I·(e·r)^p], by hand."""
    ka, kd, ks, ia, i = (np.array(v) for v in (KA, KD, KS, IA, I))
    return ka * ia + att * (kd * i * n_dot_l + ks * i * e_dot_r ** P)


SPHERE = {"primitive": "icosphere", "subdivisions": 0, "radius": 1.0}
HEAD_ON = [{"type": "directional", "direction": [0.0, 0.0, -1.0], "color": list(I)}]


def test_centre_pixel_of_a_head_on_sphere_is_the_formula():
    truth = truth_image(_scene(SPHERE, HEAD_ON))
    # Pixel 50 of 101 has its centre on the axis: the ray meets the sphere at (0, 0, 1), n = e = l = (0, 0, 1).
    np.testing.assert_allclose(truth.radiance[50, 50], _model(1.0, 1.0), rtol=0, atol=1e-12)
    np.testing.assert_allclose(truth.hits.position[50, 50], [0.0, 0.0, -(CAMERA_Z - 1.0)], atol=1e-12)
    np.testing.assert_allclose(truth.hits.normal[50, 50], [0.0, 0.0, 1.0], atol=1e-12)


def test_centre_pixel_under_an_oblique_light():
    lights = [{"type": "directional", "direction": [-1.0, 0.0, -1.0], "color": list(I)}]
    truth = truth_image(_scene(SPHERE, lights))
    # l = (1, 0, 1)/√2, n = e = (0, 0, 1): n·l = 1/√2, r = 2(n·l)n − l = (−1, 0, 1)/√2, e·r = 1/√2.
    c = 1.0 / math.sqrt(2.0)
    np.testing.assert_allclose(truth.radiance[50, 50], _model(c, c), rtol=0, atol=1e-12)


def test_silhouette_radius_in_pixels():
    size = (160, 120)
    truth = truth_image(_scene(SPHERE, HEAD_ON, size=size))
    w, h = size
    # Angular radius asin(1/4); the image's half height spans tan(fov/2).
    r_px = (h / 2) * math.tan(math.asin(1.0 / CAMERA_Z)) / math.tan(math.radians(FOV / 2))
    # Row h/2 − 1 has its centre half a pixel above the axis: it is a chord at height 0.5 px (projected).
    y = h // 2 - 1
    dy = abs(y + 0.5 - h / 2)
    half = math.sqrt(r_px ** 2 - dy ** 2)
    x = np.arange(w) + 0.5 - w / 2
    assert np.min(np.abs(np.abs(x) - half)) > 1e-3, "a pixel centre lies on the silhouette; pick another size"
    expected = np.abs(x) < half
    np.testing.assert_array_equal(truth.covered[y], expected)
    area = np.count_nonzero(truth.covered)
    assert abs(area - math.pi * r_px ** 2) <= 2 * math.pi * r_px


def test_rays_pass_through_pixel_centres():
    proj = prepare(_scene(SPHERE, HEAD_ON, size=(4, 2))).projection
    rays = eye_rays(proj, (4, 2))
    t = math.tan(math.radians(FOV / 2))
    # Pixel (0, 0) is the top-left: centre at NDC (−3/4, +1/2); aspect 2.
    np.testing.assert_allclose(rays[0, 0], [-0.75 * 2 * t, 0.5 * t, -1.0], atol=1e-12)
    np.testing.assert_allclose(rays[1, 3], [0.75 * 2 * t, -0.5 * t, -1.0], atol=1e-12)


def test_torus_seen_from_the_side_and_through_its_hole():
    torus = {"primitive": "torus", "major_radius": 1.0, "minor_radius": 0.35}
    side = truth_image(_scene(torus, HEAD_ON))
    # The axis ray meets the tube's outer equator at z = R + r, facing the eye.
    np.testing.assert_allclose(side.hits.distance[50, 50], CAMERA_Z - 1.35, atol=1e-9)
    np.testing.assert_allclose(side.hits.normal[50, 50], [0.0, 0.0, 1.0], atol=1e-9)
    np.testing.assert_allclose(side.radiance[50, 50], _model(1.0, 1.0), atol=1e-9)
    above = {"position": [0.0, CAMERA_Z, 0.0], "target": [0.0, 0.0, 0.0], "up": [0.0, 0.0, -1.0], "fov_y": FOV}
    draw_list = prepare(_scene(torus, HEAD_ON, camera=above))
    top = render_truth(draw_list)
    assert not top.covered[50, 50], "the centre ray goes down the axis, through the hole"
    # On the centre row the tube is hit on both sides of the hole, at points of the torus.
    inverse = np.linalg.inv(draw_list.items[0].modelview)
    p = top.hits.position[50][top.covered[50]] @ inverse[:3, :3].T + inverse[:3, 3]
    assert len(p) > 10 and p[:, 0].min() < -1.0 < 1.0 < p[:, 0].max()
    np.testing.assert_allclose((np.hypot(p[:, 0], p[:, 2]) - 1.0) ** 2 + p[:, 1] ** 2, 0.35 ** 2, atol=1e-9)


def test_every_torus_hit_lies_on_the_torus_with_its_normal():
    torus = {"primitive": "torus", "major_radius": 1.0, "minor_radius": 0.35, "rotate": [55.0, 10.0, 20.0],
             "translate": [0.2, -0.1, 0.3]}
    scene = _scene(torus, HEAD_ON, size=(120, 90))
    draw_list = prepare(scene)
    hits = cast(draw_list)
    item = draw_list.items[0]
    inverse = np.linalg.inv(item.modelview)
    p = hits.position[hits.covered] @ inverse[:3, :3].T + inverse[:3, 3]
    ring = np.sqrt(p[:, 0] ** 2 + p[:, 2] ** 2)
    np.testing.assert_allclose((ring - 1.0) ** 2 + p[:, 1] ** 2, 0.35 ** 2, atol=1e-9)
    n_obj = hits.normal[hits.covered] @ item.modelview[:3, :3]
    n_obj /= np.linalg.norm(n_obj, axis=1, keepdims=True)
    centre = np.stack([p[:, 0] / ring, np.zeros(len(p)), p[:, 2] / ring], 1)
    expected = p - centre
    expected /= np.linalg.norm(expected, axis=1, keepdims=True)
    np.testing.assert_allclose(n_obj, expected, atol=1e-9)
    assert np.all(hits.front[hits.covered]), "with back-face culling only front faces are visible"
    assert 2000 < np.count_nonzero(hits.covered) < 120 * 90


def test_non_uniform_scale_lights_with_the_inverse_transpose():
    ellipsoid = {**SPHERE, "scale": [2.0, 1.0, 1.0], "rotate": [0.0, 30.0, 0.0]}
    draw_list = prepare(_scene(ellipsoid, HEAD_ON))
    hits = cast(draw_list)
    m = draw_list.items[0].modelview
    inverse = np.linalg.inv(m)
    p = hits.position[hits.covered] @ inverse[:3, :3].T + inverse[:3, 3]
    # Object space is the unit sphere; world space the ellipsoid x²/4 + y² + z² = 1, rotated.
    np.testing.assert_allclose(np.linalg.norm(p, axis=1), 1.0, atol=1e-12)
    assert np.count_nonzero(hits.covered) > 1000
    # The ellipsoid's gradient at the world point R·S·p is R·S⁻¹·p; in eye space (M = V·R·S) that is M·S⁻²·p.
    expected = p @ (m[:3, :3] @ np.diag([0.25, 1.0, 1.0])).T
    expected /= np.linalg.norm(expected, axis=1, keepdims=True)
    np.testing.assert_allclose(hits.normal[hits.covered], expected, atol=1e-12)


def test_plane_under_a_point_light():
    plane = {"primitive": "plane", "size": 2.0}
    light = [{"type": "point", "position": [0.0, 1.0, 0.0], "color": list(I), "attenuation": [1.0, 0.0, 1.0]}]
    above = {"position": [0.0, 3.0, 0.0], "target": [0.0, 0.0, 0.0], "up": [0.0, 0.0, -1.0], "fov_y": 60.0}
    truth = truth_image(_scene(plane, light, camera=above))
    # Centre: P = origin, n = l = e = (0, 1, 0), d = 1, att = 1/(1 + 1·1²) = 1/2.
    np.testing.assert_allclose(truth.radiance[50, 50], _model(1.0, 1.0, att=0.5), atol=1e-12)
    # The plane spans ±1 at distance 3: tan⁻¹(1/3) < 30°, so the corners of the image see the background.
    assert not truth.covered[0, 0] and not truth.covered[100, 100]
    half = 50.5 * (1.0 / 3.0) / math.tan(math.radians(30.0))
    x = np.arange(101) + 0.5 - 50.5
    np.testing.assert_array_equal(truth.covered[50], np.abs(x) <= half)


def test_culling_hides_a_closed_sphere_seen_from_inside():
    inside = {"position": [0.0, 0.0, 0.2], "target": [0.0, 0.0, -1.0], "fov_y": FOV, "near": 0.01}
    culled = truth_image(_scene(SPHERE, HEAD_ON, camera=inside))
    assert not culled.covered.any()
    open_ = truth_image(_scene(SPHERE, HEAD_ON, camera=inside, render={"cull": "none"}))
    assert open_.covered.all()
    np.testing.assert_allclose(open_.hits.distance[50, 50], 1.2, atol=1e-12)
    assert not open_.hits.front[50, 50]


def test_near_and_far_planes_clip_the_truth():
    near = {"position": [0.0, 0.0, CAMERA_Z], "target": [0.0, 0.0, 0.0], "fov_y": FOV, "near": 3.5}
    truth = truth_image(_scene(SPHERE, HEAD_ON, camera=near))
    # The front cap (distance < 3.5) is cut away; with culling the back faces behind it stay hidden.
    assert not truth.covered[50, 50]
    assert truth.covered.any()
    far = {"position": [0.0, 0.0, CAMERA_Z], "target": [0.0, 0.0, 0.0], "fov_y": FOV, "far": 2.5}
    assert not truth_image(_scene(SPHERE, HEAD_ON, camera=far)).covered.any()


def test_two_sided_lighting_flips_the_normal_of_back_faces():
    inside = {"position": [0.0, 0.0, 0.0], "target": [0.0, 0.0, -1.0], "fov_y": FOV, "near": 0.01}
    light = [{"type": "point", "position": [0.0, 0.0, 0.0], "color": list(I)}]
    truth = truth_image(_scene(SPHERE, light, camera=inside, render={"two_sided": True}))
    # From the centre every ray meets the back face at distance 1 with the flipped normal facing the eye.
    np.testing.assert_allclose(truth.radiance[50, 50], _model(1.0, 1.0), atol=1e-12)


def test_mesh_objects_have_no_truth():
    with pytest.raises(LabError, match="analytic ground truth"):
        truth_image(_scene({"primitive": "teapot", "subdivisions": 2}, HEAD_ON))


def test_truth_is_deterministic_and_independent_of_tessellation():
    a = truth_image(_scene({**SPHERE, "subdivisions": 0}, HEAD_ON)).radiance
    b = truth_image(_scene({**SPHERE, "subdivisions": 4}, HEAD_ON)).radiance
    np.testing.assert_array_equal(a, b)


def test_fine_phong_mesh_converges_to_the_truth(egl_renderer):
    """Conventions agree: a fine icosphere in Phong mode lies within a fraction of an 8-bit step of the truth."""
    from shading_lab.study.error_vs_time import SENTINEL
    from shading_lab.metrics import error_figures

    lights = [{"type": "directional", "direction": [-0.5, -0.6, -0.7], "color": list(I)},
              {"type": "point", "position": [2.0, 1.5, 2.5], "color": [0.5, 0.5, 0.5]}]
    scene = _scene({**SPHERE, "subdivisions": 6}, lights, size=(160, 120)).with_render(background=SENTINEL)
    truth = render_truth(prepare(scene))
    image = egl_renderer.render(scene, mode="phong")
    figures = error_figures(image, image[..., 0] >= 0, truth.radiance, truth.covered)
    assert figures.rmse_8bit < 0.1
    assert figures.max_8bit < 2.0
    assert figures.silhouette_mismatch <= 20
