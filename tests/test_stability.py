"""The stability catalogue: every stiff or extreme case renders with no NaN/Inf, repeatably, and within
the bound derived from measured float32 errors, in every mode, both specular variants and both backends; the
guards are what makes that so; mesh hygiene is reported on load; `study stability` writes its report.

The bound (shading_lab/numerics.py, docs/numerics.md) is TAU·(1+|R|) + S·expm1(p·eps) + the spread of
the reference under input nudges of EPS_INPUT; tests below show it is not vacuous (small deliberate errors break it).
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from shading_lab.errors import MeshError, MeshReport
from shading_lab.features import Features
from shading_lab.draw_list import prepare
from shading_lab.meshes import build_mesh, clear_mesh_cache
from shading_lab.image import save_png, to_8bit
from shading_lab.numerics import EPS_S, TAU, Expected, expected
from shading_lab.paths import SHADER_DIR
from shading_lab.reference import lighting
from shading_lab.reference.render import render_draw_list
from shading_lab.scene import MODES, SceneObject
from shading_lab.study.stability.catalogue import CASE_NOTES, CATALOGUE_DIR, SPECULARS, Case, catalogue
from shading_lab.study.stability.eps import (LOBE_EXPONENTS, POW_EXPONENTS, measure_pow_error, measure_rendered_eps,
                                             with_exponent)
from shading_lab.study.stability.evaluate import evaluate, gpu_image
from shading_lab.study.stability.mesh_cases import MESHES
from shading_lab.study.stability.report import THUMBNAIL_SCALE, VISIBLE, thumbnail

# one xdist worker runs the whole module (./lab test: --dist loadgroup), so its shared fixtures are built once
pytestmark = pytest.mark.xdist_group("stability")

DATA = Path(__file__).parent / "data" / "extreme"

ISSUE_CASES = {
    "p = 0": "specular_p0", "p = 1": "specular_p1", "p = 1000": "specular_p1000", "p = 1e5": "specular_p1e5",
    "p = 1e6": "specular_p1e6", "grazing light": "grazing", "light exactly at a surface point": "light_on_surface",
    "light inside a closed object": "light_inside", "light behind the camera": "light_behind_camera",
    "spot cone edge exactly on a vertex": "spot_edge_on_vertex", "cutoff 0": "spot_cutoff_0",
    "cutoff 90": "spot_cutoff_90", "kc = 0 at d -> 0": "attenuation_kc0", "zero-area triangles": "zero_area_faces",
    "sliver triangles": "sliver_triangles", "duplicate vertices": "duplicate_vertices",
    "vertex shared by opposite faces": "opposite_faces",
    "supplied normals of zero or non-unit length": "supplied_normals",
    "non-uniform scale 1000:1": "scale_1000_to_1", "negative scale": "negative_scale",
    "huge coordinates": "huge_distance", "tiny coordinates": "tiny", "near 1e-4, far 1e5": "depth_range",
    "HDR intensities": "hdr", "zero intensities": "zero_intensity",
    "back faces from inside, one-sided": "inside_one_sided", "back faces from inside, two-sided": "inside_two_sided",
}
"""The stability catalogue, case by case, and the test that covers each (NaN/Inf meshes are rejected: tested below)."""


@pytest.fixture(scope="session")
def cases(tmp_path_factory) -> dict[str, Case]:
    return {c.name: c for c in catalogue(tmp_path_factory.mktemp("extreme-meshes"))}


@pytest.fixture(scope="session")
def expected_cache() -> dict:
    """Reference images and bounds, shared by the two backends."""
    return {}


@pytest.fixture(scope="session")
def first_images() -> dict:
    """The first backend's GPU image per (case, mode, specular) and the GL renderer that drew it."""
    return {}


def _write_failure(folder: Path, name: str, gpu: np.ndarray, exp: Expected) -> None:
    delta = np.abs(np.nan_to_num(gpu, nan=1e9) - exp.reference)
    save_png(folder / f"{name}-gpu.png", thumbnail(gpu))
    save_png(folder / f"{name}-reference.png", to_8bit(exp.reference))
    save_png(folder / f"{name}-over-bound.png", to_8bit(np.repeat((delta > exp.bound).any(-1, keepdims=True), 3, -1)))


def test_catalogue_covers_the_issue_and_every_scene_is_described(cases) -> None:
    files = {p.stem for p in CATALOGUE_DIR.glob("*.toml")}
    assert set(cases) == set(CASE_NOTES) == files | set(MESHES)
    assert set(ISSUE_CASES.values()) <= set(cases)
    for case in cases.values():
        w, h = case.scene.render.size
        assert 64 <= w <= 128 and 64 <= h <= 128, case.name


@pytest.mark.parametrize("name", list(CASE_NOTES))
def test_case_is_finite_repeatable_and_within_its_bound(renderer, cases, expected_cache, first_images, name,
                                                         artifact_dir) -> None:
    """No NaN/Inf anywhere, |GPU − reference| ≤ bound at every pixel and channel, and bit-identical on a second
    draw — and in a second context (the other backend) whenever that runs the same GL implementation."""
    failures = []
    gl = renderer.ctx.info["GL_RENDERER"] + renderer.ctx.info["GL_VERSION"]
    for mode in MODES:
        for specular in SPECULARS:
            outcome = evaluate(renderer, cases[name], mode, specular, expected_cache)
            result = outcome.result
            if not result.ok:
                failures.append(f"{mode}/{specular}: {result.nonfinite} NaN/Inf px, {result.over} px over the bound "
                                f"(max |Δ| {result.max_abs:.3g}), repeatable: {result.repeatable}")
                _write_failure(artifact_dir, f"{mode}-{specular}", outcome.gpu, outcome.expected)
            earlier = first_images.setdefault((name, mode, specular), (gl, renderer.backend, outcome.gpu))
            if earlier[0] == gl and earlier[1] != renderer.backend and not np.array_equal(earlier[2], outcome.gpu):
                failures.append(f"{mode}/{specular}: differs from the {earlier[1]} image of the same GL renderer")
    assert not failures, f"{name} on {renderer.backend}: " + "; ".join(failures) + f" (images in {artifact_dir})"


GUARDED_CASES = ("specular_p0", "light_on_surface", "attenuation_kc0", "zero_intensity")


def test_guards_matter(renderer, cases, expected_cache) -> None:
    """Without the guards (USE_GUARDS dropped) the GPU gives NaN/Inf or a visible error on these cases; with them
    every pixel is finite and within the bound. The NumPy twin without guards yields NaN on three of them."""
    broken = {}
    for name in GUARDED_CASES:
        for mode in ("flat", "gouraud", "phong"):
            result = evaluate(renderer, cases[name], mode, "phong", expected_cache).result
            assert result.ok, result
            if result.unguarded_nonfinite or result.unguarded_max > VISIBLE:
                broken.setdefault(name, []).append(mode)
    assert set(broken) >= {"specular_p0", "light_on_surface", "attenuation_kc0"}, broken
    for name in ("specular_p0", "light_on_surface", "zero_intensity"):
        unguarded = render_draw_list(prepare(cases[name].scene, mode="phong", guards=False))
        assert not np.isfinite(unguarded).all(), name


def test_the_bound_is_not_vacuous(renderer, cases, expected_cache) -> None:
    """Small deliberate errors exceed the bound: p 1 % too large at the highlight, one light 1 % too bright,
    and the unguarded pow(0, 0)."""
    case = cases["specular_p1000"]
    draw_list = prepare(case.scene, mode="phong")
    key = (case.name, "phong", "phong")
    exp = expected_cache.get(key) or expected_cache.setdefault(key, expected(draw_list))

    def over(f) -> int:
        gpu = gpu_image(renderer, f)
        return int(np.count_nonzero((np.abs(gpu - exp.reference) > exp.bound).any(-1)))

    sharper = tuple(dataclasses.replace(it, material=dataclasses.replace(it.material, shininess=1010.0))
                    for it in draw_list.items)
    assert over(dataclasses.replace(draw_list, items=sharper)) > 0
    brighter = (dataclasses.replace(draw_list.lights[0], color=draw_list.lights[0].color * 1.01), *draw_list.lights[1:])
    assert over(dataclasses.replace(draw_list, lights=brighter)) > 0
    assert over(draw_list) == 0
    assert evaluate(renderer, cases["specular_p0"], "phong", "phong", expected_cache).result.unguarded_max > VISIBLE


@pytest.mark.parametrize("variant", SPECULARS)
def test_measured_pow_error_follows_the_model(renderer, variant) -> None:
    """The fragment probe's float32 max(0, s)^p against float64: |Δ| ≤ expm1(p·EPS_S) + TAU and the implied
    relative error of s below EPS_S at every p; 0^0 exactly 1 (p = 0 has no error at all); the part pow itself
    makes, measured on the very s the lighting include raised to the power p, within the whole error."""
    rows = measure_pow_error(renderer, variant=variant)
    assert [r.p for r in rows] == list(POW_EXPONENTS)
    for r in rows:
        assert r.max_abs <= math.expm1(r.p * EPS_S) + TAU, r
        assert r.pow_only <= r.max_abs, r
        if r.p >= 100:
            assert 0 < r.eps <= EPS_S, r
    assert rows[0].max_abs == 0.0


@pytest.mark.slow
def test_bound_holds_across_p_in_rendered_images(egl_renderer, cases) -> None:
    """The p term measured by rendering: the plane-and-sphere scene at p = 1e3 ... 1e6, lit modes, both variants."""
    worst = 0.0
    for p in LOBE_EXPONENTS:
        scene = with_exponent(cases["specular_p1"].scene, p)
        for mode in ("flat", "gouraud", "phong"):
            for specular in SPECULARS:
                draw_list = prepare(scene, mode=mode, specular=specular)
                exp = expected(draw_list)
                ratio = float((np.abs(gpu_image(egl_renderer, draw_list) - exp.reference) / exp.bound).max())
                assert ratio <= 1.0, (p, mode, specular, ratio)
                worst = max(worst, ratio)
    assert worst > 0.05, "the bound is far looser than the errors it should describe"


@pytest.mark.slow
def test_rendered_eps_is_below_eps_s(egl_renderer, cases) -> None:
    """eps measured in rendered specular images (interpolation included) stays below EPS_S, the constant the
    bound uses, in Gouraud and Phong mode with both variants."""
    worst = measure_rendered_eps(egl_renderer, [cases["specular_p1"], cases["hdr"]], exponents=(1e3, 1e5))
    assert {k for k in worst} == {(m, s) for m in ("gouraud", "phong") for s in SPECULARS}
    for (mode, specular), (eps, case, p) in worst.items():
        assert 0 < eps <= EPS_S, (mode, specular, eps, case, p)


# --- the defined answers, in both twins ---------------------------------------------------------------


def _glsl_constant(name: str) -> float:
    text = (SHADER_DIR / "lighting.glsl").read_text(encoding="utf-8")
    m = re.search(rf"const float {name} = ([0-9.eE+-]+);", text)
    assert m, name
    return float(m.group(1))


def test_the_twins_share_their_guard_constants() -> None:
    for name in ("MIN_LENGTH_SQUARED", "MIN_ATTENUATION_DENOMINATOR", "FLOAT32_MIN_NORMAL"):
        assert float(np.float32(_glsl_constant(name))) == float(np.float32(getattr(lighting, name))), name


def test_numpy_guards_give_the_documented_answers() -> None:
    np.testing.assert_array_equal(lighting.safe_pow(np.array([0.0, 0.0, 0.5, 1e-30]), np.array([0.0, 3.0, 0.0, 2.0])),
                                  [1.0, 0.0, 1.0, 0.0])
    assert lighting.safe_pow(np.array([0.5]), 1e6)[0] == 0.0
    assert lighting.safe_pow(np.array([0.5]), 125.0)[0] == 0.5 ** 125
    assert lighting.safe_pow(np.array([0.5]), 127.0)[0] == 0.0
    np.testing.assert_array_equal(lighting.safe_normalize(np.zeros((2, 3))), np.zeros((2, 3)))
    np.testing.assert_allclose(lighting.safe_normalize(np.array([[3e-10, 0.0, 4e-10]])), [[0.6, 0.0, 0.8]])
    features = Features(attenuation=True)
    assert lighting.attenuation(np.array([0.0, 0.0, 1.0]), np.array([0.0, 1e-4, 2.0]), features).tolist() == [
        1e6, 1e6, 0.25]


# --- mesh hygiene -------------------------------------------------------------------------------------------


def _load(name: str, normals: str = "average"):
    return build_mesh(SceneObject(mesh=(DATA / name).resolve(), normals=normals))


@pytest.mark.parametrize("name, normals, expected", [
    ("degenerate.obj", "average", ["3 degenerate (zero-area) faces dropped (2 with a repeated vertex, "
                                   "1 with collinear corners)", "1 duplicate vertex", "winding consistent",
                                   "normals recomputed (average)"]),
    ("flipped.obj", "average", ["no degenerate faces", "winding inconsistent on 1 edge",
                                "2 vertices with a zero average normal took an adjacent face's normal"]),
    ("sliver.obj", "average", ["1 sliver face (height < 1e-05 of the longest edge) kept"]),
    ("normals.obj", "file", ["1 supplied normal of zero length replaced by averages",
                             "2 supplied normals not of unit length rescaled"]),
    ("normals.obj", "average", ["normals recomputed (average) instead of the supplied ones"]),
    ("clean.obj", "average", ["no degenerate faces", "winding consistent", "normals recomputed (average)"]),
])
def test_hygiene_report(name: str, normals: str, expected: list[str]) -> None:
    report = "; ".join(_load(name, normals).report)
    for item in expected:
        assert item in report, (item, report)


def test_hygiene_results() -> None:
    mesh = _load("degenerate.obj")
    assert mesh.faces.tolist() == [[0, 1, 2], [0, 2, 3]]
    normals = _load("normals.obj", "file").normals
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0)
    np.testing.assert_allclose(normals[0], [0.0, 0.0, 1.0])
    np.testing.assert_allclose(normals[3], [0.0, 0.6, 0.8])


def test_hygiene_is_told_once_per_mesh_and_only_when_there_is_news(recwarn) -> None:
    clear_mesh_cache()
    _load("degenerate.obj")
    _load("degenerate.obj", "angle")
    _load("clean.obj")
    told = [str(w.message) for w in recwarn if issubclass(w.category, MeshReport)]
    assert len(told) == 1
    assert re.search(r"degenerate\.obj: 3 degenerate", told[0])


@pytest.mark.parametrize("name, normals, where", [
    ("nan_vertex.obj", "average", "vertex 3: (nan, 1, 0)"),
    ("inf_vertex.obj", "average", "vertex 2: (1, -inf, 0)"),
    ("nan_normal.obj", "file", "normal 4: (nan, 0, 1)"),
])
def test_nan_and_inf_in_mesh_data_are_rejected(name: str, normals: str, where: str) -> None:
    with pytest.raises(MeshError) as err:
        _load(name, normals)
    message = str(err.value)
    assert name in message and "NaN or infinity" in message and where in message and "rejected" in message


def test_generated_mesh_cases_report_what_they_contain(cases) -> None:
    """icosphere(2) has 162 vertices and 320 faces; unwelded it has 960, 798 of them duplicates; the hourglass
    apex is the one vertex whose averaged normal vanishes; the sliver strip has 8 quads of 2 faces."""
    report = {name: "; ".join(prepare(cases[name].scene).items[0].mesh.report) for name in MESHES}
    assert "3 degenerate (zero-area) faces dropped (2 with a repeated vertex, 1 with collinear corners)" in report[
        "zero_area_faces"]
    assert "16 sliver faces" in report["sliver_triangles"]
    assert "798 duplicate vertices" in report["duplicate_vertices"]
    assert "1 vertex with a zero average normal took an adjacent face's normal" in report["opposite_faces"]
    assert "3 supplied normals of zero length" in report["supplied_normals"]
    assert "8 supplied normals not of unit length" in report["supplied_normals"]


# --- the command ----------------------------------------------------------------------------------------------


def test_only_the_command_module_prints() -> None:
    """The study's library modules (and the bound in the core) return what they found; the command
    (commands/study_stability.py) prints it."""
    import ast

    import shading_lab.study.stability as package
    from shading_lab import numerics

    folder = Path(package.__file__).parent
    modules = [Path(numerics.__file__), *sorted(folder.glob("*.py"))]
    assert len(modules) >= 6
    for path in modules:
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            prints = isinstance(node, ast.Name) and node.id == "print"
            writes = isinstance(node, ast.Attribute) and node.attr in ("stdout", "stderr")
            assert not (prints or writes), f"{path.name}:{node.lineno} prints or writes to sys.stdout/stderr"


@pytest.mark.slow
def test_study_stability_command(tmp_path: Path, capsys) -> None:
    from shading_lab.cli import main

    out = tmp_path / "report"
    code = main(["study", "stability", "--out", str(out), "--case", "specular_p0", "--case", "zero_area_faces",
                 "--mode", "phong", "--mode", "flat", "--backend", "egl"])
    printed = capsys.readouterr().out
    assert code == 0, printed
    for needle in ("| phong | 1e+06 |", "| specular_p0 | phong |", "| zero_area_faces | flat |", "NaN/Inf",
                   "nan_vertex.obj: 1 of the 4 vertices contains NaN or infinity", "inf_normal.obj: 1 of the 4 supplied"):
        assert needle in printed
    report = json.loads((out / "stability.json").read_text(encoding="utf-8"))
    assert len(report["pow"]) == len(SPECULARS) * len(POW_EXPONENTS)
    over = [r for r in report["pow"] if not r["pow_only"] <= r["max_abs"]]
    assert not over, f"'of which pow itself' exceeds the whole error: {over}"
    names = sorted(p.name for p in out.iterdir())
    assert names == ["meshes", "stability-flat-unguarded.png", "stability-flat.png", "stability-phong-unguarded.png",
                     "stability-phong.png", "stability.json", "stability.md"]
    from PIL import Image

    assert Image.open(out / "stability-phong.png").size[0] >= 6 * THUMBNAIL_SCALE * 65
    assert not [p for p in out.rglob("*") if p.name.endswith(".tmp")]


def test_p1e6_shows_the_error_float32_cannot_avoid(renderer, cases, expected_cache) -> None:
    """The case named "one pixel that float32 cannot follow" does show it: its brightest pixel is off by well
    over the 8-bit tolerance yet within the bound (with the mirror point on a pixel centre float32 rounds e·r
    to exactly 1 there and the case would show nothing)."""
    case = cases["specular_p1e6"]
    draw_list = prepare(case.scene, mode="phong")
    key = (case.name, "phong", "phong")
    exp = expected_cache.get(key) or expected_cache.setdefault(key, expected(draw_list))
    off = np.abs(gpu_image(renderer, draw_list) - exp.reference)
    assert off.max() > 0.02
    assert (off <= exp.bound).all()
