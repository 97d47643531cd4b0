"""The live error view (everything on the GPU) against the headless error map of the same images."""

from __future__ import annotations

import numpy as np
import pytest

from support.scenes import make_scene
from shading_lab.errorview.errormap import error_map
from shading_lab.errorview.heatmap import heatmap
from shading_lab.errorview.gpu_map import LiveErrorView
from shading_lab.draw_list import prepare

MATERIAL = {"ka": [0.2, 0.25, 0.6], "kd": [0.25, 0.35, 0.85], "ks": [0.6, 0.6, 0.6], "shininess": 40.0}
LIGHTS = [{"type": "directional", "direction": [-0.5, -0.6, -0.7], "color": [1.0, 0.95, 0.9]},
          {"type": "point", "position": [0.4, 1.5, 0.8], "color": [0.8, 0.8, 0.8]}]


def _scene(obj: dict | list[dict], size=(120, 90), render: dict | None = None):
    objects = obj if isinstance(obj, list) else [obj]
    return make_scene({"render": {"size": list(size), "background": [0.05, 0.05, 0.05], **(render or {})},
                       "camera": {"position": [0.0, 0.6, 4.0], "target": [0.0, 0.0, 0.0], "fov_y": 40.0},
                       "ambient": {"color": [0.25, 0.25, 0.28]}, "lights": LIGHTS,
                       "objects": [{**o, "material": MATERIAL} for o in objects]})


OVERLAPPING = [{"primitive": "icosphere", "subdivisions": 2, "radius": 0.6, "translate": [0.3, 0.2, 0.8]},
               {"primitive": "torus", "translate": [-0.2, 0.0, -0.4], "rotate": [60, 0, 0]},
               {"primitive": "plane", "size": 4.0, "translate": [0.0, -0.8, 0.0]}]
APART = [{"primitive": "icosphere", "subdivisions": 2, "radius": 0.5, "translate": [-1.0, 0.0, 0.0]},
         {"primitive": "cube", "size": 0.6, "translate": [1.0, 0.0, 0.0], "rotate": [20, 30, 0]}]


@pytest.fixture(scope="module")
def live(egl_renderer):
    view = LiveErrorView(egl_renderer)
    yield view
    view.release()


@pytest.mark.parametrize("obj, mode, target, render", [
    ({"primitive": "icosphere", "subdivisions": 2}, "gouraud", "truth", None),
    ({"primitive": "torus"}, "flat", "truth", {"size": [100, 70]}),
    ({"primitive": "icosphere", "subdivisions": 1}, "gouraud", "truth", {"gamma": 2.2}),
    ({"primitive": "teapot", "subdivisions": 3}, "gouraud", "phong", None),
    (OVERLAPPING, "flat", "truth", {"size": [140, 100]}),
    (APART, "gouraud", "truth", {"size": [160, 80]}),
])
def test_live_map_matches_the_headless_map(egl_renderer, live, obj, mode, target, render):
    scene = _scene(obj, render=render)
    draw_list = prepare(scene, mode=mode)
    live.draw(draw_list, target, scale=24.0)
    figures = live.figures()
    picture = live.read_heatmap()
    headless = error_map(egl_renderer, draw_list, target, exact=live.exact if target == "truth" else None)
    expected = headless.figures
    assert figures.compared_pixels == expected.compared_pixels > 1000
    assert figures.silhouette_mismatch == expected.silhouette_mismatch
    assert figures.rmse_8bit == pytest.approx(expected.rmse_8bit, rel=1e-4, abs=1e-4)
    assert figures.max_8bit == pytest.approx(expected.max_8bit, abs=1e-3)
    assert expected.max_8bit > 1.0
    delta = np.abs(picture.astype(np.int16) - heatmap(headless, scale=24.0)).max()
    assert delta <= 2, f"live heatmap differs from the headless one by {delta}/255"


def test_live_truth_is_the_float64_truth_within_half_a_level(egl_renderer, live):
    draw_list = prepare(_scene({"primitive": "icosphere", "subdivisions": 3}), mode="phong")
    live.draw(draw_list, "truth")
    figures = live.figures()
    exact64 = error_map(egl_renderer, draw_list, "truth").figures
    assert abs(figures.rmse_8bit - exact64.rmse_8bit) <= 0.5 and abs(figures.max_8bit - exact64.max_8bit) <= 0.5


def test_live_refuses_the_reference(live):
    with pytest.raises(ValueError, match="live error view"):
        live.draw(prepare(_scene({"primitive": "icosphere"})), "reference")


def test_error_view_block_layout_matches_the_compiled_program(live):
    from shading_lab.shader_abi import ERROR_VIEW, layout

    assert live.program["ErrorView"].size == layout(ERROR_VIEW)[1]


@pytest.mark.parametrize("mode, target", [("gouraud", "phong"), ("flat", "truth")])
def test_a_frame_after_another_at_the_same_size_leaves_nothing_of_it(egl_renderer, live, mode, target):
    """Only depth is cleared, and only in the objects' region: a frame whose objects moved (the region with them)
    is still the headless map, pixel for pixel, with nothing left of the frame before."""
    before = _scene({**APART[0], "translate": [-1.6, 0.4, 0.0]}, size=(160, 80))
    live.draw(prepare(before, mode=mode), target, scale=24.0)
    scene = _scene(APART, size=(160, 80))
    draw_list = prepare(scene, mode=mode)
    live.draw(draw_list, target, scale=24.0)
    headless = error_map(egl_renderer, draw_list, target, exact=live.exact if target == "truth" else None)
    assert live.figures().compared_pixels == headless.figures.compared_pixels
    assert np.abs(live.read_heatmap().astype(np.int16) - heatmap(headless, scale=24.0)).max() <= 2


def test_phong_against_itself_is_a_map_of_zeros(egl_renderer, live):
    """Phong against Phong draws Phong once and compares it with itself: every pixel it covers is compared, and
    the map is the headless one (zeros, and the background around them)."""
    draw_list = prepare(_scene({"primitive": "teapot", "subdivisions": 3}), mode="phong")
    live.draw(draw_list, "phong", scale=24.0)
    figures = live.figures()
    headless = error_map(egl_renderer, draw_list, "phong")
    assert figures.compared_pixels == headless.figures.compared_pixels > 1000
    assert figures.rmse_8bit == figures.max_8bit == 0.0 and figures.silhouette_mismatch == 0
    assert np.abs(live.read_heatmap().astype(np.int16) - heatmap(headless, scale=24.0)).max() <= 2


def test_a_target_the_driver_refuses_half_way_leaves_none_of_the_others_held(egl_renderer, monkeypatch):
    """The third of the live view's targets fails (as a size the driver refuses would): the two made before it
    are released at once, not held until the view is released."""
    import shading_lab.errorview.gpu_map as gpu_map
    from shading_lab.errors import ContextError

    made: list = []

    class Failing(gpu_map.RenderTarget):
        def __init__(self, *args, **kwargs):
            if len(made) == 2:
                raise ContextError("refused, as planted")
            super().__init__(*args, **kwargs)
            made.append(self)

    view = LiveErrorView(egl_renderer)
    try:
        monkeypatch.setattr(gpu_map, "RenderTarget", Failing)
        with pytest.raises(ContextError, match="as planted"):
            view.draw(prepare(_scene({"primitive": "icosphere", "subdivisions": 1}), mode="gouraud"), "phong")
        assert len(made) == 2 and all(t.count() == 0 for t in made), [t.count() for t in made]
    finally:
        monkeypatch.undo()
        view.release()
