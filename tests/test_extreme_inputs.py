"""Inputs at the edge of what the loader accepts still give finite images that match the reference."""

from __future__ import annotations

import numpy as np
import pytest

from shading_lab.compare import compare_draw_list
from shading_lab.draw_list import prepare
from support.scenes import make_scene

MODES = ("ambient", "flat", "gouraud", "phong")


@pytest.mark.slow
@pytest.mark.parametrize("specular", ["phong", "blinn"])
def test_a_huge_specular_exponent_stays_finite(renderer, specular):
    """s = e·r can round to 1 + 1 ulp in float32, and (1 + ulp)^1e12 is Inf: s is clamped to [0, 1] in both twins."""
    scene = make_scene({
        "render": {"size": [257, 257], "specular": specular},
        "camera": {"position": [0, 0, 4], "fov_y": 40},
        "lights": [{"type": "point", "position": [-0.551669224532766, -0.3625123201222199, 3.6090973713409715]},
                   {"type": "spot", "position": [0, 0, 3], "direction": [0, 0, -1], "cutoff": 30, "exponent": 1e12}],
        "objects": [{"primitive": "icosphere", "subdivisions": 6, "material": {"ks": [1, 0, 1], "shininess": 1e12}}],
    })
    for mode in MODES:
        image = renderer.render(scene, mode=mode)
        assert np.isfinite(image).all(), mode


def test_flat_shading_keeps_its_normal_on_enormous_triangles(renderer):
    """|cross(b − a, c − a)|² overflows float32 for edges of 1e10; the normalize scales v by 2^-70 first."""
    scene = make_scene({
        "render": {"size": [64, 64], "mode": "flat"},
        "camera": {"position": [0, 0, 4e11], "near": 1e10, "far": 1e12},
        "lights": [{"type": "directional", "direction": [-0.3, -0.4, -1]}],
        "objects": [{"primitive": "icosphere", "subdivisions": 2, "scale": 1e11}],
    })
    result = compare_draw_list(renderer, prepare(scene))
    assert result.passed, f"flat mode against the reference: max |Δ| {result.delta.max()}/255"
    lit = renderer.render(scene)
    ambient_only = renderer.render(scene.with_render(terms=("ambient",)))
    assert np.abs(lit - ambient_only).max() > 0.3, "the diffuse term must light the sphere"
