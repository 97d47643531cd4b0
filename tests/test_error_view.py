"""The error view (`render --error`): the map against independent computations, zeros where the mesh is exact,
the heatmap's colours, the figures shared with the study and `compare`, and the command's outputs and errors."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from support.scenes import ROOT, make_scene
from shading_lab.errorview.errormap import error_map, error_map_of
from shading_lab.errorview.exact import ExactSurfaces
from shading_lab.errorview.heatmap import heatmap
from shading_lab.palette import COLOR_BACKGROUND, COLOR_MODE_ONLY, COLOR_TARGET_ONLY, colour_scale
from shading_lab.draw_list import prepare
from shading_lab.metrics import ErrorFigures
from shading_lab.truth import render_truth

MATERIAL = {"ka": [0.2, 0.25, 0.6], "kd": [0.25, 0.35, 0.85], "ks": [0.6, 0.6, 0.6], "shininess": 40.0}
SENTINEL = -1.0


def _scene(obj: dict, lights: list[dict], size=(120, 90), camera: dict | None = None, material: dict = MATERIAL):
    return make_scene({"render": {"size": list(size), "background": [0.05, 0.05, 0.05]},
                       "camera": camera or {"position": [0.0, 0.6, 4.0], "target": [0.0, 0.0, 0.0], "fov_y": 40.0},
                       "ambient": {"color": [0.25, 0.25, 0.28]}, "lights": lights,
                       "objects": [{**obj, "material": material}]})


DIRECTIONAL = [{"type": "directional", "direction": [-0.5, -0.6, -0.7], "color": [1.0, 0.95, 0.9]}]
POINT = [{"type": "point", "position": [0.4, 1.5, 0.8], "color": [1.0, 1.0, 1.0], "attenuation": [1.0, 0.2, 0.05]}]
SPHERE = {"primitive": "icosphere", "subdivisions": 2}


def _independent(renderer, scene, mode: str, truth_radiance, truth_covered):
    """The mode drawn on its own (plain Renderer.render on a sentinel background) minus a truth rendered apart."""
    image = renderer.render(scene.with_render(background=(SENTINEL,) * 3), mode=mode)
    covered = image[..., 0] != SENTINEL
    both = covered & truth_covered
    expected = np.clip(image, 0, 1).astype(np.float64) - np.clip(truth_radiance, 0, 1)
    return both, expected * 255.0


@pytest.mark.parametrize("mode", ["flat", "gouraud", "phong"])
def test_map_against_truth_is_the_difference_of_separate_renders(egl_renderer, mode):
    scene = _scene(SPHERE, DIRECTIONAL + POINT)
    truth = render_truth(prepare(scene))
    both, expected = _independent(egl_renderer, scene, mode, truth.radiance, truth.covered)
    m = error_map(egl_renderer, prepare(scene, mode=mode), "truth")
    assert np.array_equal(np.isnan(m.difference).any(axis=2), ~both)
    assert np.abs(m.difference[both] - expected[both]).max() <= 0.5
    # The GPU's exact surfaces (the live view's truth) give the same map within the same half level.
    exact = ExactSurfaces(egl_renderer)
    try:
        live = error_map(egl_renderer, prepare(scene, mode=mode), "truth", exact=exact)
    finally:
        exact.release()
    live_both = ~np.isnan(live.difference).any(axis=2) & both
    assert np.count_nonzero(both ^ ~np.isnan(live.difference).any(axis=2)) <= 4
    assert np.abs(live.difference[live_both] - expected[live_both]).max() <= 0.5


def test_map_against_phong_and_reference(egl_renderer):
    from shading_lab.reference.render import render_draw_list

    scene = _scene(SPHERE, DIRECTIONAL)
    phong = egl_renderer.render(scene.with_render(background=(SENTINEL,) * 3), mode="phong")
    both, expected = _independent(egl_renderer, scene, "gouraud", phong, phong[..., 0] != SENTINEL)
    m = error_map(egl_renderer, prepare(scene, mode="gouraud"), "phong")
    assert np.abs(m.difference[both] - expected[both]).max() <= 0.5 and m.figures.max_8bit > 5
    reference, owner = render_draw_list(prepare(scene, mode="gouraud"), return_coverage=True)
    both, expected = _independent(egl_renderer, scene, "gouraud", reference, owner >= 0)
    m = error_map(egl_renderer, prepare(scene, mode="gouraud"), "reference")
    assert np.abs(m.difference[both] - expected[both]).max() <= 0.5 and m.figures.max_8bit < 2


def test_zero_error_where_the_mesh_is_exact(egl_renderer):
    """Phong on a plane under a point light, and flat on a cube (one colour per face: under a directional light and
    without a highlight, whose view vector changes across a face) shade the exact surface: only float32 is left."""
    above = {"position": [0.3, 3.0, 2.5], "target": [0.0, 0.0, 0.0], "fov_y": 40.0}
    plane = error_map(egl_renderer, prepare(_scene({"primitive": "plane", "size": 2.0, "subdivisions": 4}, POINT,
                                                   camera=above), mode="phong"), "truth")
    matte = {**MATERIAL, "ks": [0.0, 0.0, 0.0]}
    cube = error_map(egl_renderer, prepare(_scene({"primitive": "cube", "size": 1.2, "rotate": [25, 35, 0]},
                                                  DIRECTIONAL, material=matte), mode="flat"), "truth")
    for m in (plane, cube):
        assert m.figures.compared_pixels > 2000
        assert m.figures.max_8bit < 0.05, m.figures
    # The cube's averaged vertex normals point diagonally: Gouraud on it is far from exact.
    gouraud = error_map(egl_renderer, prepare(_scene({"primitive": "cube", "size": 1.2, "rotate": [25, 35, 0]},
                                                     DIRECTIONAL), mode="gouraud"), "truth")
    assert gouraud.figures.max_8bit > 10


def test_heatmap_colours_silhouette_mismatches_apart():
    image = np.full((4, 4, 3), 0.5)
    target = image.copy()
    target[0, 0] += 8 / 255
    covered = np.ones((4, 4), bool)
    target_covered = covered.copy()
    covered[3, 3] = covered[3, 2] = False
    target_covered[3, 1] = False
    covered[2, 3] = target_covered[2, 3] = False
    m = error_map_of(image, covered, target, target_covered, "flat", "truth")
    rgb = heatmap(m, scale=16.0)
    lut = colour_scale()
    assert tuple(rgb[3, 3]) == tuple(rgb[3, 2]) == COLOR_TARGET_ONLY
    assert tuple(rgb[3, 1]) == COLOR_MODE_ONLY
    assert tuple(rgb[2, 3]) == COLOR_BACKGROUND
    assert tuple(rgb[0, 0]) == tuple(lut[128]) and tuple(rgb[1, 1]) == tuple(lut[0])
    assert {COLOR_MODE_ONLY, COLOR_TARGET_ONLY, COLOR_BACKGROUND}.isdisjoint({tuple(c) for c in lut})
    assert m.figures.silhouette_mismatch == 3 and np.isnan(m.difference[3, 3]).all()


def test_figures_are_the_studys_for_the_same_draw_list(egl_renderer):
    """`render --error truth` measures with the study's code: the same draw list gives the same numbers, exactly."""
    from shading_lab.study.error_vs_time import SENTINEL as STUDY_SENTINEL
    from shading_lab.study.error_vs_time import SweepConfig, _point

    scene = _scene({"primitive": "torus"}, DIRECTIONAL + POINT).with_render(background=STUDY_SENTINEL)
    for mode, specular in (("gouraud", "phong"), ("flat", "blinn")):
        draw_list = prepare(scene, mode=mode, specular=specular)
        truth = render_truth(draw_list)
        row, _ = _point(egl_renderer, draw_list, truth.radiance, truth.covered,
                        SweepConfig(scenes=(), frames=1, warmup=0, reference_max_triangles=0))
        figures = error_map(egl_renderer, draw_list, "truth").figures
        assert dataclasses.asdict(figures) == {k: row[k] for k in ErrorFigures.__dataclass_fields__}


def test_figures_are_compares_for_the_same_draw_list(egl_renderer):
    from shading_lab.compare import compare_draw_list

    draw_list = prepare(_scene(SPHERE, DIRECTIONAL + POINT), mode="gouraud")
    assert compare_draw_list(egl_renderer, draw_list).figures == error_map(egl_renderer, draw_list, "reference").figures


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "shading_lab.cli", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=300)


def _write_scene(tmp_path: Path, obj: dict) -> Path:
    import json

    data = {"render": {"size": [80, 60]}, "camera": {"position": [0.0, 0.6, 4.0], "target": [0.0, 0.0, 0.0]},
            "lights": DIRECTIONAL, "objects": [{**obj, "material": MATERIAL}]}
    lines = []
    for table in ("render", "camera"):
        lines.append(f"[{table}]")
        lines += [f"{k} = {json.dumps(v)}" for k, v in data[table].items()]
    for light in data["lights"]:
        lines.append("[[lights]]")
        lines += [f"{k} = {json.dumps(v)}" for k, v in light.items()]
    lines.append("[[objects]]")
    lines += [f"{k} = {json.dumps(v)}" for k, v in obj.items()]
    lines.append("[objects.material]")
    lines += [f"{k} = {json.dumps(v)}" for k, v in MATERIAL.items()]
    path = tmp_path / "scene.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_cli_writes_the_heatmap_and_the_signed_npy(tmp_path):
    scene = _write_scene(tmp_path, SPHERE)
    png, npy = tmp_path / "err.png", tmp_path / "err.npy"
    done = _cli("render", str(scene), "--error", "truth", "--mode", "all", "-o", str(png), cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert [line.split(":")[0] for line in done.stdout.splitlines()[:4]] == [
        "ambient vs truth", "flat vs truth", "gouraud vs truth", "phong vs truth"]
    sheet = np.asarray(Image.open(png))
    assert sheet.shape[1] == 4 * 80 + 3 * 4 and sheet.shape[0] > 60
    done = _cli("render", str(scene), "--error", "truth", "--mode", "gouraud", "-o", str(npy), cwd=ROOT)
    assert done.returncode == 0, done.stderr
    diff = np.load(npy)
    assert diff.dtype == np.float32 and diff.shape == (60, 80, 3)
    assert np.isnan(diff[0, 0]).all() and np.isfinite(diff[30, 40]).all()
    assert f"max {np.nanmax(np.abs(diff)):.1f}" in done.stdout


def test_cli_error_scale_must_be_positive(tmp_path):
    scene = _write_scene(tmp_path, SPHERE)
    done = _cli("render", str(scene), "--error", "truth", "--error-scale", "0", "-o", str(tmp_path / "x.png"), cwd=ROOT)
    assert done.returncode == 2 and "positive number of 8-bit levels" in " ".join(done.stderr.split())


def test_cli_truth_of_an_object_without_exact_surface_names_it(tmp_path):
    scene = _write_scene(tmp_path, {"primitive": "teapot", "subdivisions": 2, "name": "pot"})
    done = _cli("render", str(scene), "--error", "truth", "-o", str(tmp_path / "x.png"), cwd=ROOT)
    assert done.returncode == 2
    message = " ".join(done.stderr.split())
    assert "objects[0] ('pot') is a 'teapot'" in message and "Traceback" not in message
    assert len(done.stderr.strip().split("\n\n")) == 1
    assert "--error phong" in message and not (tmp_path / "x.png").exists()
    done = _cli("render", str(scene), "--error", "phong", "--mode", "flat", "-o", str(tmp_path / "x.png"), cwd=ROOT)
    assert done.returncode == 0, done.stderr
