"""Every GPU image against the NumPy reference: all modes × light types × specular variants × scenes × backends.

The tolerance is the lab's one (`shading_lab.compare.TOLERANCE`, docs/compare.md). Scenes are the shipped
`scenes/*.toml` (globbed, so new lecture scenes join the matrix) plus the test-only ones in
`tests/scenes/`. Each scene is rendered with its own lights and, in turn, with one light of each type
placed from its camera, at a modest size so the whole matrix stays quick on llvmpipe. A failing
comparison writes gpu.png, reference.png and diff.png into the folder its message names.
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

from shading_lab.compare import (MAX_COVERAGE_MISMATCH_SHARE, TOLERANCE, Comparison, compare_draw_list, compare_images,
                                 compared_mask, gpu_pass, reference_pass)
from shading_lab.draw_list import prepare
from shading_lab.figures.diff_image import write_images
from shading_lab.scene import MODES, Light, Scene, load_scene

ROOT = Path(__file__).resolve().parent.parent
SHIPPED_SCENES = sorted((ROOT / "scenes").glob("*.toml"))
TEST_SCENES = sorted((Path(__file__).parent / "scenes").glob("*.toml"))
SCENES = SHIPPED_SCENES + TEST_SCENES
REQUIRED_TEST_SCENES = {"near_plane", "shared_edges", "small_triangles", "supplied_normals"}
SIZE = (128, 96)
LIGHTINGS = ("scene", "directional", "point", "spot")
SPECULARS = ("phong", "blinn")
MIN_COMPARED_SHARE = 0.03
"""A comparison must hold at least this share of the image to its tolerance, or it proves little."""
MIN_LIT_SHARE = 0.05
"""At least this share of the compared pixels must receive direct light in Phong mode (per pixel, so a
light between vertices still counts); the other modes use the same scene and light."""


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def placed_light(scene: Scene, kind: str) -> Light:
    """One light of `kind` above and to the right of the camera, aimed at its target.

    The point light is attenuated to 1 at the target; the spot's cone is narrower than the view, so
    its edge crosses the image.
    """
    cam = scene.camera
    eye, target = np.array(cam.position), np.array(cam.target)
    forward = _unit(target - eye)
    right = _unit(np.cross(forward, cam.up))
    up = np.cross(right, forward)
    dist = float(np.linalg.norm(target - eye))
    position = eye + dist * (0.7 * right + 0.9 * up + 0.3 * forward)
    direction = target - position
    d = float(np.linalg.norm(direction))
    color = (1.0, 0.95, 0.9)
    if kind == "directional":
        return Light("directional", color=color, direction=tuple(direction))
    attenuation = (0.5, 0.25 / d, 0.25 / (d * d))
    if kind == "point":
        return Light("point", color=color, position=tuple(position), attenuation=attenuation)
    return Light("spot", color=color, position=tuple(position), direction=tuple(direction),
                 attenuation=attenuation, cutoff=0.3 * cam.fov_y, exponent=6.0)


@lru_cache(maxsize=None)
def variant(path: Path, lighting: str, specular: str) -> Scene:
    """The scene at `path` with its own lights or one placed light, and the chosen specular term."""
    scene = load_scene(path)
    if lighting != "scene":
        scene = dataclasses.replace(scene, lights=(placed_light(scene, lighting),))
    return scene.with_render(specular=specular, size=SIZE)


def _ambient_only(c: Comparison, scene: Scene) -> np.ndarray:
    """Per-pixel ka·Ia of the object the reference shows: what a pixel receiving no direct light holds."""
    ka = np.array([obj.material.ka for obj in scene.objects])
    return ka[np.maximum(c.reference_owner, 0)] * np.array(scene.ambient)


def test_matrix_holds_the_shipped_and_test_scenes():
    names = {p.stem for p in TEST_SCENES}
    assert REQUIRED_TEST_SCENES <= names, f"missing test scenes: {REQUIRED_TEST_SCENES - names}"
    assert len(SHIPPED_SCENES) >= 1 and len(SCENES) >= 5


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("specular", SPECULARS)
@pytest.mark.parametrize("lighting", LIGHTINGS)
@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
def test_gpu_matches_reference(renderer, artifact_dir, path: Path, lighting: str, specular: str, mode: str):
    scene = variant(path, lighting, specular)
    c = compare_draw_list(renderer, prepare(scene, mode=mode))
    if not c.passed:
        folder = artifact_dir / f"{path.stem}-{lighting}-{specular}-{mode}-{renderer.backend}"
        write_images(c, folder)
        pytest.fail(f"{path.name}, {lighting} light(s), {specular} specular, {mode} mode on {renderer.backend}: "
                    f"{'; '.join(c.failures())} ({TOLERANCE.describe()}). Images: {folder}")
    compared = c.compared_pixels
    assert compared >= MIN_COMPARED_SHARE * c.pixels, (
        f"only {compared} of {c.pixels} pixels were compared: the test scene shows too little")
    if mode == "phong":
        lit = np.abs(c.reference - _ambient_only(c, scene)).max(axis=2) > 1 / 255
        lit_compared = int(np.count_nonzero(lit & c.colour_mask))
        assert lit_compared >= MIN_LIT_SHARE * compared, (
            f"{path.name} with {lighting} light(s): only {lit_compared} of {compared} compared pixels receive "
            "direct light, too few to test the shading")


# --- the comparison itself: each rule of the tolerance can fail -----------------------------------------


def _disc(h: int = 40, w: int = 48, radius: float = 14.0) -> np.ndarray:
    yy, xx = np.mgrid[0:h, 0:w]
    return (yy - h / 2 + 0.5) ** 2 + (xx - w / 2 + 0.5) ** 2 < radius * radius


def _synthetic(cover: np.ndarray, value: float = 0.4) -> tuple[np.ndarray, np.ndarray]:
    """An RGB image holding `value` (exactly 102/255) on `cover`, and its owner map."""
    image = np.where(cover[:, :, None], np.full(3, value), 0.0)
    owner = np.where(cover, 0, -1)
    return image, owner


def test_identical_images_pass_with_zero_difference():
    image, owner = _synthetic(_disc())
    c = compare_images(image.astype(np.float32), owner >= 0, image, owner)
    assert c.passed and c.max_abs_diff == 0 and c.rmse == 0 and c.coverage_mismatches == 0
    eroded = c.compared_pixels
    assert 0 < eroded < np.count_nonzero(owner >= 0)


def test_a_three_level_difference_inside_fails_and_on_the_silhouette_does_not():
    cover = _disc()
    ref, owner = _synthetic(cover)
    inside = ref.copy()
    inside[20, 24] += 3 / 255
    assert not compare_images(inside, cover, ref, owner).passed
    edge_y, edge_x = np.argwhere(cover & ~compared_mask(owner, cover))[0]
    on_edge = ref.copy()
    on_edge[edge_y, edge_x] += 40 / 255
    c = compare_images(on_edge, cover, ref, owner)
    assert c.passed and c.max_abs_diff == 0
    within = ref + 2 / 255
    within[~cover] = 0
    assert compare_images(within, cover, ref, owner).max_abs_diff == 2
    assert compare_images(within, cover, ref, owner).passed


def test_coverage_rules_edges_holes_and_budget():
    cover = _disc()
    ref, owner = _synthetic(cover)
    one = cover.copy()
    one[np.argwhere(cover)[0][0] - 1, np.argwhere(cover)[0][1]] = True
    c = compare_images(_synthetic(one)[0], one, ref, owner)
    assert c.coverage_mismatches == 1 and c.mismatches_off_edge == 0
    assert c.pixels * MAX_COVERAGE_MISMATCH_SHARE >= 1 and c.passed
    grown = cover | np.roll(cover, 1, axis=1)
    c = compare_images(_synthetic(grown)[0], grown, ref, owner)
    assert c.mismatches_off_edge == 0 and c.coverage_mismatches > MAX_COVERAGE_MISMATCH_SHARE * c.pixels
    assert not c.passed and "coverage differs" in c.failures()[0]
    holed = cover.copy()
    holed[20, 24] = False
    c = compare_images(_synthetic(holed)[0], holed, ref, owner)
    assert c.mismatches_off_edge == 1 and not c.passed
    far = cover.copy()
    far[2, 2] = True
    assert compare_images(_synthetic(far)[0], far, ref, owner).mismatches_off_edge == 1


def test_a_flat_pixel_drawn_from_the_triangle_across_an_edge_counts_as_coverage():
    h, w = 40, 40
    owner = np.zeros((h, w), int)
    triangle = np.where(np.arange(w)[None, :] < 20, 0, 1).repeat(h, axis=0)
    ref = np.where(triangle[:, :, None] == 0, np.full(3, 0.2), 0.6)
    gpu = ref.copy()
    gpu[10, 20] = 0.2
    cover = np.ones((h, w), bool)
    flat = compare_images(gpu, cover, ref, owner, triangle, mode="flat")
    assert flat.passed and flat.triangle_flips == 1 and flat.coverage_mismatches == 1
    assert not compare_images(gpu, cover, ref, owner, triangle, mode="phong").passed
    wrong = ref + 0.1
    wrong[10, 20] = 0.2 + 0.1
    assert not compare_images(wrong, cover, ref, owner, triangle, mode="flat").passed


def _flips_by_definition(gpu8, ref8, owner, triangle, candidates, tol):
    """triangle_edge_flips' docstring, pixel by pixel: a candidate whose GPU colour is the reference colour of a
    3x3 neighbour (clamped at the border) in another triangle of its object, a neighbour that itself matches."""
    h, w = owner.shape
    out = np.zeros((h, w), bool)
    for y, x in zip(*np.nonzero(candidates)):
        for ny in range(max(y - 1, 0), min(y + 1, h - 1) + 1):
            for nx in range(max(x - 1, 0), min(x + 1, w - 1) + 1):
                if owner[ny, nx] != owner[y, x] or triangle[ny, nx] == triangle[y, x]:
                    continue
                near = np.abs(gpu8[y, x].astype(int) - ref8[ny, nx]).max() <= tol
                if near and np.abs(gpu8[ny, nx].astype(int) - ref8[ny, nx]).max() <= tol:
                    out[y, x] = True
    return out


def test_triangle_edge_flips_are_those_of_their_definition():
    from shading_lab.compare import channel_max, triangle_edge_flips

    rng = np.random.default_rng(5)
    for _ in range(40):
        h, w = (int(v) for v in rng.integers(1, 14, 2))
        owner, triangle = rng.integers(-1, 2, (h, w)), rng.integers(0, 4, (h, w))
        gpu8 = rng.choice(np.array([100, 102, 105], np.uint8), (h, w, 3))  # few colours: neighbours often match
        ref8 = (gpu8 + rng.integers(-3, 4, (h, w, 3))).astype(np.uint8)
        candidates = rng.random((h, w)) < 0.6
        tol = int(rng.integers(0, 4))
        d = np.abs(gpu8.astype(np.int16) - ref8)
        assert np.array_equal(channel_max(d), d.max(axis=-1))
        got = triangle_edge_flips(gpu8, ref8, owner, triangle, candidates, tol, channel_max(d))
        assert np.array_equal(got, _flips_by_definition(gpu8, ref8, owner, triangle, candidates, tol))


def test_gpu_coverage_comes_from_the_sentinel_clear(renderer):
    scene = variant(ROOT / "scenes" / "default.toml", "scene", "phong")
    draw_list = prepare(scene, mode="ambient")
    image, coverage, _ = gpu_pass(renderer, draw_list)
    ref = reference_pass(draw_list)[0]
    assert np.array_equal(coverage, ref.owner >= 0)
    np.testing.assert_array_equal(image[~coverage], np.broadcast_to(
        np.float32(scene.render.background), image[~coverage].shape))


def test_compare_command_writes_images_and_exits_by_tolerance(tmp_path, monkeypatch, capsys):
    from shading_lab import compare as compare_module
    from shading_lab.cli import main

    args = ["compare", str(ROOT / "scenes" / "default.toml"), "--mode", "all", "--size", "96x72",
            "--backend", "egl", "--out", str(tmp_path / "ok")]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert all(f"\n{m} " in out for m in MODES) and "within tolerance" in out
    for m in MODES:
        assert {p.name for p in (tmp_path / "ok" / m).iterdir()} == {"gpu.png", "reference.png", "diff.png"}

    real = compare_module.gpu_pass

    def brighter(renderer, draw_list, warm_up=False):
        image, coverage, seconds = real(renderer, draw_list, warm_up)
        return image + np.where(coverage[:, :, None], np.float32(4 / 255), 0), coverage, seconds

    monkeypatch.setattr(compare_module, "gpu_pass", brighter)
    args[-1] = str(tmp_path / "bad")
    assert main(args[:3] + ["phong"] + args[4:]) == 1
    assert "FAIL" in capsys.readouterr().out
    assert main(["compare", str(tmp_path / "missing.toml")]) == 2
