"""One rasterization shaded many ways: `render_draw_list_detail(draw_list, fragments)` must give, bit for bit, what
rasterizing each draw list on its own gives, for every term alone, every mode and the draw lists numerics.expected
shades (S alone, the nudged R_k). The comparison is the reference's loop written out here (rasterize each item,
depth-test, shade the pixels it wins), not the code under test."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from shading_lab import numerics
from shading_lab.draw_list import DrawList, prepare
from shading_lab.modes import reference_names
from shading_lab.numerics import expected, float32_inputs, perturbed, specular_only
from shading_lab.reference.raster import rasterize
from shading_lab.reference.render import clip_positions, evaluator, rasterize_draw_list, render_draw_list_detail
from shading_lab.scene import Scene, load_scene
from support.scenes import make_scene

ROOT = Path(__file__).resolve().parent.parent
SCENES = ["scenes/teapot.toml", "scenes/spotlight.toml", "scenes/extreme/depth_range.toml",
          "scenes/extreme/inside_two_sided.toml", "scenes/extreme/negative_scale.toml", "tests/scenes/near_plane.toml",
          "tests/scenes/shared_edges.toml"]
"""All three light types, three objects, a two-sided surface seen from inside, a mirrored object and triangles cut
by the near plane."""
SIZE = (48, 36)


def hidden_behind() -> Scene:
    """A sphere drawn first, in front of part of a torus drawn after it: the depth test between items decides."""
    material = {"ka": [0.1, 0.1, 0.1], "kd": [0.6, 0.4, 0.2], "ks": [0.5, 0.5, 0.5], "shininess": 20.0}
    return make_scene({
        "render": {"size": list(SIZE)},
        "camera": {"position": [0.0, 0.0, 4.0]},
        "lights": [{"type": "point", "position": [2.0, 2.0, 3.0]}],
        "objects": [{"primitive": "icosphere", "subdivisions": 2, "translate": [0.3, 0.0, 1.0], "material": material},
                    {"primitive": "torus", "translate": [0.0, 0.0, -0.5], "material": material}],
    })


def scene_of(name: str) -> Scene:
    return hidden_behind() if name == "hidden behind" else load_scene(ROOT / name)


def rasterized_alone(draw_list: DrawList) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Image, owner and triangle of a draw list, each item rasterized for this draw list alone."""
    w, h = draw_list.size
    shade = evaluator(draw_list.mode)
    image = np.empty((h, w, 3))
    image[:] = draw_list.scene.render.background
    depth = np.full((h, w), np.inf)
    owner, triangle = np.full((h, w), -1), np.full((h, w), -1)
    for index, item in enumerate(draw_list.items):
        cov = rasterize(clip_positions(draw_list, item), (w, h), cull="back" if item.cull_back else "none")
        hit = (cov.tri >= 0) & (cov.depth < depth)
        if hit.any():
            image[hit] = shade(draw_list, item, cov, hit)
            depth[hit], owner[hit], triangle[hit] = cov.depth[hit], index, cov.tri[hit]
    return image, owner, triangle


def variants(draw_list: DrawList) -> dict[str, DrawList]:
    """The draw lists of one geometry that the grader and numerics.expected shade on one rasterization."""
    scene = draw_list.scene
    out = {"all terms": draw_list, "S alone": specular_only(draw_list)}
    for term in ("ambient", "diffuse", "specular"):
        out[term] = prepare(scene.with_render(terms=(term,)), mode=draw_list.mode, size=draw_list.size)
    out |= {f"nudged {k}": perturbed(draw_list, k) for k in (0, 5)}
    return out


@pytest.mark.parametrize("mode", reference_names())
@pytest.mark.parametrize("name", [*SCENES, "hidden behind"])
def test_shared_fragments_shade_every_term_as_its_own_rasterization(name: str, mode: str):
    draw_list = prepare(scene_of(name), mode=mode, size=SIZE)
    fragments = rasterize_draw_list(draw_list)
    assert (fragments.owner >= 0).any()
    if name == "hidden behind":
        sphere, torus = fragments.layers[0][2], fragments.layers[1][2]
        drawn_torus = fragments.layers[1][1].tri >= 0
        assert (drawn_torus & sphere & ~torus).any() and (fragments.owner == 1).any()
    for name, variant in variants(draw_list).items():
        assert fragments.fits(variant), name
        got = render_draw_list_detail(variant, fragments)
        image, owner, triangle = rasterized_alone(variant)
        assert np.array_equal(got.image, image), name
        assert np.array_equal(got.owner, owner) and np.array_equal(got.triangle, triangle), name
        assert np.array_equal(render_draw_list_detail(variant).image, image), name


def test_fragments_of_another_geometry_are_refused():
    draw_list = prepare(load_scene(ROOT / "scenes/teapot.toml"), mode="phong", size=SIZE)
    fragments = rasterize_draw_list(draw_list)
    moved = float32_inputs(draw_list)
    resized = prepare(draw_list.scene, mode="phong", size=(SIZE[0] + 1, SIZE[1]))
    for other in (moved, resized):
        assert not fragments.fits(other)
        with pytest.raises(ValueError, match="another geometry"):
            render_draw_list_detail(other, fragments)


@pytest.mark.parametrize("mode", ["phong", "flat"])
def test_the_bound_on_one_rasterization_is_the_bound_of_separate_renders(mode: str):
    """numerics.expected shades S and the nudged R_k on the reference's fragments; its bound is, bit for bit, the
    module docstring's formula over renders each rasterized alone."""
    draw_list = prepare(load_scene(ROOT / "scenes/teapot.toml"), mode=mode, size=SIZE)
    got = expected(draw_list)
    reference, owner, triangle = rasterized_alone(draw_list)
    p = numerics.specular_exponent(draw_list)
    eps = numerics.EPS_S + (numerics.flat_normal_error(draw_list, owner, triangle) if mode == "flat" else 0.0)
    lobe = np.expm1(np.minimum(p * np.asarray(eps), numerics.MAX_EXPONENT_OF_E))
    base = numerics.TAU * (1.0 + np.abs(reference)) + rasterized_alone(specular_only(draw_list))[0] * np.broadcast_to(
        lobe, reference.shape[:2])[..., None]
    spread = np.max([np.abs(rasterized_alone(perturbed(draw_list, k))[0] - reference)
                     for k in range(numerics.CONDITIONING_NUDGES)], axis=0)
    assert p > 0 and spread.any()
    assert np.array_equal(got.reference, reference)
    assert np.array_equal(got.bound, base + spread)
    assert np.array_equal(expected(draw_list, rasterize_draw_list(draw_list)).bound, got.bound)
