"""The exact surfaces on the GPU (shaders/exact.frag) against truth.py's float64 ray caster, within the derived bound."""

from __future__ import annotations

import numpy as np
import pytest

from support.scenes import make_scene
from shading_lab.compare import coverage_edges
from support.exact_bound import exact_bound
from shading_lab.errorview.exact import ExactSurfaces
from shading_lab.draw_list import prepare

# one xdist worker runs the whole module (./lab test: --dist loadgroup), so its shared fixtures are built once
pytestmark = pytest.mark.xdist_group("exact_surfaces")

SIZE = [96, 72]
MATERIAL = {"ka": [0.2, 0.2, 0.3], "kd": [0.5, 0.6, 0.7], "ks": [0.6, 0.5, 0.4], "shininess": 30.0}
LIGHTS = {
    "directional": [{"type": "directional", "direction": [-0.5, -0.6, -0.7], "color": [1.0, 0.95, 0.9]}],
    "point": [{"type": "point", "position": [2.0, 2.0, 2.0], "color": [0.8, 0.8, 0.8], "attenuation": [1.0, 0.1, 0.02]}],
    "spot": [{"type": "spot", "position": [0.0, 3.0, 1.0], "direction": [0.0, -1.0, -0.3], "cutoff": 30.0,
              "exponent": 4.0, "color": [0.9, 0.9, 0.9]}],
}
OBJECTS = {
    "ellipsoid": {"primitive": "icosphere", "translate": [0.2, 0.1, -0.3], "scale": [1.0, 0.6, 1.3], "rotate": [20, 30, 10]},
    "uv_sphere_far": {"primitive": "uv_sphere", "radius": 0.7, "translate": [300.0, 0.0, -400.0]},
    "torus_tilted": {"primitive": "torus", "rotate": [60, 10, 0], "scale": [1.2, 1.0, 0.8]},
    "plane": {"primitive": "plane", "size": [3.0, 2.0], "rotate": [10, 0, 5], "translate": [0.0, -0.5, 0.0]},
    "cube": {"primitive": "cube", "size": 1.5, "rotate": [20, 35, 0]},
}
CAMERA = {"position": [0.3, 1.2, 4.0], "target": [0.0, 0.0, 0.0], "fov_y": 40.0}
CAMERAS = {"uv_sphere_far": {"position": [300.3, 1.2, -396.0], "target": [300.0, 0.0, -400.0], "fov_y": 40.0}}
"""Far from the origin the model-view is composed in float64 and only the short eye-space offset reaches float32."""


def _scene(objects: list[dict], lights: list[dict], camera: dict = CAMERA, render: dict | None = None):
    return make_scene({"render": {"size": SIZE, "background": [0.0, 0.0, 0.0], **(render or {})},
                       "camera": camera, "ambient": {"color": [0.2, 0.2, 0.2]}, "lights": lights,
                       "objects": [{**o, "material": MATERIAL} for o in objects]})


@pytest.fixture(scope="module")
def exact(egl_renderer):
    surfaces = ExactSurfaces(egl_renderer)
    yield surfaces
    surfaces.release()


def _check(exact, egl_renderer, scene, specular: str = "phong", max_mismatch: int = 6) -> None:
    draw_list = prepare(scene, mode="phong", specular=specular)
    egl_renderer.make_current()
    image, covered = exact.render(draw_list)
    truth, truth_covered, bound = exact_bound(draw_list)
    both = covered & truth_covered
    assert both.any()
    err = np.abs(image[both].astype(np.float64) - truth[both])
    over = err > bound[both]
    assert not over.any(), f"{np.count_nonzero(over)} pixels over the bound; worst {err.max():.3g}"
    mismatch = covered ^ truth_covered
    assert np.count_nonzero(mismatch) <= max_mismatch
    assert not (mismatch & ~coverage_edges(truth_covered)).any(), "a coverage mismatch away from the silhouette"
    assert np.all(np.isfinite(image))


@pytest.mark.parametrize("obj", OBJECTS)
@pytest.mark.parametrize("light", LIGHTS)
@pytest.mark.parametrize("specular", ["phong", "blinn"])
def test_exact_surface_matches_float64_truth(exact, egl_renderer, obj, light, specular):
    _check(exact, egl_renderer, _scene([OBJECTS[obj]], LIGHTS[light], CAMERAS.get(obj, CAMERA)), specular)


@pytest.mark.slow
def test_several_objects_occlude_each_other(exact, egl_renderer):
    objects = [{"primitive": "icosphere", "radius": 0.6, "translate": [0.3, 0.2, 0.8]},
               {"primitive": "torus", "rotate": [70, 0, 0]},
               {"primitive": "cube", "size": 0.8, "translate": [-0.9, -0.4, -0.5]},
               {"primitive": "plane", "size": 4.0, "translate": [0.0, -0.8, 0.0]}]
    _check(exact, egl_renderer, _scene(objects, LIGHTS["directional"] + LIGHTS["point"] + LIGHTS["spot"]),
           max_mismatch=20)


def test_torus_seen_through_its_hole(exact, egl_renderer):
    """From straight above the centre rays pass through the hole: the hole stays background, the ring matches."""
    above = {"position": [0.0, 4.0, 0.0], "target": [0.0, 0.0, 0.0], "up": [0.0, 0.0, -1.0], "fov_y": 40.0}
    scene = _scene([{"primitive": "torus"}], LIGHTS["point"], camera=above)
    _check(exact, egl_renderer, scene)
    image, covered = exact.render(prepare(scene))
    h, w = covered.shape
    assert not covered[h // 2 - 2:h // 2 + 2, w // 2 - 2:w // 2 + 2].any()


@pytest.mark.parametrize("height", [0.0, 0.35, 0.3499])
def test_torus_grazing_rays(exact, egl_renderer, height):
    """Edge-on (rays graze the tube's top and bottom and the inner rims) and with the eye at the tube's top, where
    every ray towards the far side is near-tangent."""
    camera = {"position": [0.0, height, 5.0], "target": [0.0, height, 0.0], "fov_y": 30.0}
    _check(exact, egl_renderer, _scene([{"primitive": "torus"}], LIGHTS["directional"], camera=camera), max_mismatch=12)


def test_back_faces_and_two_sided(exact, egl_renderer):
    """Inside a sphere with two-sided lighting the back faces are drawn, with the normal flipped as the truth does."""
    inside = {"position": [0.0, 0.0, 0.0], "target": [0.0, 0.0, -1.0], "fov_y": 60.0, "near": 0.01}
    scene = _scene([{"primitive": "icosphere", "radius": 2.0}], LIGHTS["point"], camera=inside,
                   render={"two_sided": True})
    _check(exact, egl_renderer, scene)


def test_inside_a_closed_surface_one_sided_shows_nothing(exact, egl_renderer):
    """One-sided, a closed mesh is drawn with back faces culled: from inside the sphere or the cube nothing shows."""
    inside = {"position": [0.1, 0.0, 0.0], "target": [0.0, 0.0, -1.0], "fov_y": 60.0, "near": 0.01}
    for obj in ({"primitive": "icosphere", "radius": 2.0}, {"primitive": "cube", "size": 3.0}):
        draw_list = prepare(_scene([obj], LIGHTS["point"], camera=inside))
        assert draw_list.items[0].cull_back
        egl_renderer.make_current()
        _, covered = exact.render(draw_list)
        _, truth_covered, _ = exact_bound(draw_list)
        assert not covered.any() and not truth_covered.any()


def test_surface_block_layout_matches_the_compiled_program(exact, egl_renderer):
    from shading_lab.features import Features
    from shading_lab.shader_abi import SURFACE, layout

    egl_renderer.make_current()
    prog, _ = exact._program(Features(num_dir=1, num_point=1, num_spot=1), "torus")
    assert prog["Surface"].size == layout(SURFACE)[1]


@pytest.mark.parametrize("obj", OBJECTS)
def test_scissor_rectangle_holds_the_whole_surface(obj):
    """Each object's full-screen triangle is scissored to a rectangle: it must hold every pixel the truth covers."""
    from shading_lab.errorview.exact import screen_rectangle
    from shading_lab.truth import render_truth

    draw_list = prepare(_scene([OBJECTS[obj]], LIGHTS["directional"], CAMERAS.get(obj, CAMERA)))
    x, y, w, h = screen_rectangle(draw_list, draw_list.items[0], (0, 0, *draw_list.size))
    covered = render_truth(draw_list).covered[::-1]
    inside = np.zeros_like(covered)
    inside[y:y + h, x:x + w] = True
    assert covered.any() and not (covered & ~inside).any()
    if obj == "uv_sphere_far":
        assert w * h < covered.size / 2


def test_scissor_rectangle_is_the_viewport_when_the_bound_reaches_the_near_plane():
    from shading_lab.errorview.exact import screen_rectangle

    inside = {"position": [0.0, 0.0, 0.0], "target": [0.0, 0.0, -1.0], "fov_y": 60.0, "near": 0.01}
    draw_list = prepare(_scene([{"primitive": "icosphere"}], LIGHTS["point"], camera=inside))
    assert screen_rectangle(draw_list, draw_list.items[0], (2, 3, 50, 40)) == (2, 3, 50, 40)


@pytest.mark.parametrize("obj", OBJECTS)
def test_proxy_polygon_loses_no_pixel(exact, egl_renderer, obj, monkeypatch):
    """The rays cast in the polygon around each bounding sphere give the image cast over the whole viewport."""
    import shading_lab.errorview.exact as exact_module

    draw_list = prepare(_scene([OBJECTS[obj]], LIGHTS["directional"], CAMERAS.get(obj, CAMERA)))
    egl_renderer.make_current()
    polygon = exact_module.proxy_polygon(draw_list, draw_list.items[0], (0, 0, *draw_list.size))
    image, covered = exact.render(draw_list)
    monkeypatch.setattr(exact_module, "proxy_polygon", lambda *_: exact_module.FULL_SCREEN)
    whole, whole_covered = exact.render(draw_list)
    assert covered.sum() > 100 and np.array_equal(covered, whole_covered) and np.array_equal(image, whole)
    assert len(polygon) == exact_module.PROXY_SIDES
