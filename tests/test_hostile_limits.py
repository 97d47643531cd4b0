"""Oversized requests are refused before memory runs out, a scene's triangles are
capped and its meshes built once per command, the Python API checks its arguments, and a near plane the depth
buffer cannot hold is refused instead of drawing an empty image.

`HOSTILE_ROWS` maps the rows of docs/errors.md these tests run (I40–I59) to their tests, as `OUTPUT_ROWS` does in
tests/test_outputs.py.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from support.scenes import make_scene

from shading_lab.errors import ArgumentError, BudgetError, ContextError, SceneError

ROOT = Path(__file__).resolve().parent.parent

HOSTILE_ROWS = {
    "I40": ("test_hostile_limits::test_api_refuses_a_specular_model_it_does_not_know",),
    "I41": ("test_hostile_limits::test_api_refuses_a_mode_it_does_not_know",),
    "I42": ("test_hostile_limits::test_api_refuses_sizes_outside_the_scene_files_rule",),
    "I43": ("test_hostile_limits::test_a_released_renderer_says_so_and_release_twice_is_harmless",),
    "I44": ("test_hostile_limits::test_a_near_plane_the_depth_buffer_cannot_hold_is_refused",),
    "I45": ("test_hostile_limits::test_the_scenes_primitives_are_capped_together_before_any_is_built",
            "test_hostile_limits::test_mesh_files_count_towards_the_scenes_triangles"),
    "I46": ("test_hostile_limits::test_a_scene_holds_at_most_max_objects",),
    "I47": ("test_hostile_limits::test_a_render_larger_than_memory_allows_is_refused_before_drawing",
            "test_hostile_limits::test_every_sized_command_checks_its_memory_first"),
    "I48": ("test_hostile_limits::test_a_memory_limit_that_is_not_a_size_is_a_paragraph",),
}

SPHERE = {
    "render": {"size": [64, 48], "mode": "flat"},
    "camera": {"position": [0.0, 0.0, 4.0]},
    "lights": [{"type": "directional", "direction": [0.0, 0.0, -1.0]}],
    "objects": [{"primitive": "icosphere", "subdivisions": 2}],
}


def _scene(**camera: float):
    data = {**SPHERE, "camera": {**SPHERE["camera"], **camera}}
    return make_scene(data)


# --- the Python API checks its arguments with the CLI's rules -------------------------------------------

def test_api_refuses_a_specular_model_it_does_not_know():
    """render(specular="nope") used to render Phong without a word."""
    from shading_lab.render_api import render

    with pytest.raises(ArgumentError, match=r"specular='nope': one of 'phong', 'blinn'"):
        render(_scene(), specular="nope", backend="egl")
    with pytest.raises(ArgumentError, match=r"specular=3"):
        render(_scene(), specular=3, backend="egl")


def test_api_refuses_a_mode_it_does_not_know(egl_renderer):
    from shading_lab.draw_list import prepare
    from shading_lab.render_api import render

    with pytest.raises(ArgumentError, match=r"'nope' is not a shading mode"):
        render(_scene(), mode="nope", backend="egl")
    with pytest.raises(ArgumentError, match=r"mode=\['phong', 3\]\): a mode name"):
        render(_scene(), mode=["phong", 3], backend="egl")
    with pytest.raises(ArgumentError, match=r"mode='nope': one of 'ambient', 'flat', 'gouraud', 'phong'"):
        egl_renderer.render(_scene(), mode="nope")
    with pytest.raises(ArgumentError, match="a Scene was expected"):
        prepare("scenes/default.toml")  # type: ignore[arg-type]


@pytest.mark.parametrize("size", [(0, 0), (-4, 4), (3.5, 4), (True, 4), ("64", 48), (64,), "64x48", 64,
                                  (20000, 20000)], ids=repr)
def test_api_refuses_sizes_outside_the_scene_files_rule(size, egl_renderer):
    """size=(0, 0) raised ZeroDivisionError, (-4, 4) 'a smaller image size was expected'; the message now says
    what the scene file's [render] size says."""
    from shading_lab.reference.render import render_reference

    expected = r"\(width, height\), two integers from 1 to 16384 \(pixels\), was expected"
    with pytest.raises(ArgumentError, match=expected):
        egl_renderer.render(_scene(), size=size)
    with pytest.raises(ArgumentError, match=expected):
        render_reference(_scene(), size=size)
    assert egl_renderer.render(_scene(), size=[5, 3]).shape == (3, 5, 3)
    assert egl_renderer.render(_scene(), size=(np.int64(5), 3)).shape == (3, 5, 3)


def test_api_argument_errors_are_lab_errors_and_value_errors():
    from shading_lab.errors import LabError

    assert issubclass(ArgumentError, LabError) and issubclass(ArgumentError, ValueError)
    from shading_lab.gpu.renderer import Renderer

    with pytest.raises(ArgumentError, match=r"Renderer\(target='rgba16'\)"):
        Renderer(backend="egl", target="rgba16")
    with pytest.raises(ArgumentError, match=r"Renderer\(shader_dir=3\)"):
        Renderer(backend="egl", shader_dir=3)  # type: ignore[arg-type]


def test_a_released_renderer_says_so_and_release_twice_is_harmless():
    """A released Renderer raised AttributeError about InvalidObject; release() twice raised too."""
    from shading_lab.gpu.renderer import Renderer

    scene = _scene()
    renderer = Renderer(backend="egl")
    with pytest.raises(ContextError, match="has drawn no headless image yet"):
        renderer.read()
    assert renderer.render(scene).shape == (48, 64, 3)
    renderer.release()
    renderer.release()
    for use in (lambda: renderer.render(scene), renderer.read, lambda: renderer.renderer_string,
                lambda: renderer.draw(__import__("shading_lab.draw_list").draw_list.prepare(scene))):
        with pytest.raises(ContextError, match=r"this Renderer has been released \(release\(\)"):
            use()
    with Renderer(backend="egl") as inner:
        inner.release()


# --- a near plane the 24-bit depth buffer cannot hold ---------------------------------------------------

def _coverage(image: np.ndarray, background: tuple[float, float, float]) -> np.ndarray:
    return np.abs(image - np.asarray(background, np.float32)).sum(axis=-1) > 1e-6


def test_a_near_plane_the_depth_buffer_cannot_hold_is_refused(tmp_path: Path):
    """near = 1e-8 drew an empty image with exit 0 (every depth rounded to the cleared 1.0)."""
    scene_file = tmp_path / "scene.toml"
    scene_file.write_text('[render]\nsize = [32, 24]\n[camera]\nposition = [0.0, 0.0, 4.0]\nnear = 1e-8\n'
                          '[[lights]]\ntype = "directional"\ndirection = [0.0, 0.0, -1.0]\n'
                          '[[objects]]\nprimitive = "icosphere"\n')
    out = tmp_path / "out.png"
    result = subprocess.run([sys.executable, "-m", "shading_lab.cli", "render", str(scene_file), "-o", str(out)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and "Traceback" not in result.stderr, result.stderr
    flat = " ".join(result.stderr.split())
    for part in ("scene.toml, line 5: key 'camera.near' is 1e-8", "the target lies 4 from the camera",
                 "4e+08 times camera.near", "beyond 1,048,576 times", "24-bit depth buffer",
                 "camera.near of at least 3.81e-06", "camera.position closer to camera.target"):
        assert part in flat, (part, result.stderr)
    assert not out.exists()
    with pytest.raises(SceneError, match="camera.near of at least"):
        _scene().with_values({"camera.near": 1e-8})


def test_the_smallest_near_plane_allowed_draws_what_a_usual_one_draws(egl_renderer):
    """At the limit (target 2^20 near-distances away) the sphere, whose far side lies beyond the target, covers
    exactly the pixels it covers with near = 0.1: the limit leaves the depth buffer enough precision. Ten times
    closer (which the loader now refuses, so the camera is replaced unchecked) the image came out partly or wholly
    empty: the refusal is what keeps the image from being silently wrong."""
    from dataclasses import replace

    from shading_lab.scene.limits import MAX_VIEW_NEAR_RATIO

    usual = _scene()
    background = usual.render.background
    expected = _coverage(egl_renderer.render(usual), background)
    assert expected.sum() > 500
    limit = _scene(near=4.0 / MAX_VIEW_NEAR_RATIO, far=100.0)
    assert np.array_equal(_coverage(egl_renderer.render(limit), background), expected)
    beyond = replace(usual, camera=replace(usual.camera, near=4.0 / MAX_VIEW_NEAR_RATIO / 100))
    assert _coverage(egl_renderer.render(beyond), background).sum() < expected.sum()


def test_a_far_near_ratio_the_buffer_can_hold_still_only_warns():
    from shading_lab.errors import SceneWarning

    with pytest.warns(SceneWarning, match=r"far/near = 1e\+07"):
        scene = _scene(near=1e-5, far=100.0)
    assert math.isclose(scene.camera.near, 1e-5)


# --- scene-wide totals, and each mesh built once per command ----------------------------------------------

TORUS = {"primitive": "torus", "major_segments": 999, "minor_segments": 1000}


def _refuse_builds(monkeypatch) -> None:
    import shading_lab.meshes.build as build

    def no_build(*_args):
        raise AssertionError("a mesh was built before the scene's triangles were checked")

    monkeypatch.setattr(build, "build", no_build)


def test_the_scenes_primitives_are_capped_together_before_any_is_built(tmp_path: Path, monkeypatch):
    """Each torus of 2,000,000 triangles is allowed; three of them (6 M) were too, and took minutes and gigabytes."""
    from shading_lab.meshes import clear_mesh_cache
    from shading_lab.scene import load_scene

    clear_mesh_cache()
    _refuse_builds(monkeypatch)
    objects = "".join('[[objects]]\nprimitive = "torus"\nmajor_segments = 1000\nminor_segments = 1000\n'
                      for _ in range(3))
    (tmp_path / "scene.toml").write_text("[render]\nsize = [8, 8]\n" + objects)
    with pytest.raises(SceneError) as caught:
        load_scene(tmp_path / "scene.toml")
    message = str(caught.value)
    for part in ("scene.toml, line 3: [[objects]] would draw 6,000,000 triangles together",
                 "objects[0]: 2,000,000, objects[1]: 2,000,000, objects[2]: 2,000,000",
                 "at most 4,000,000 in all were expected"):
        assert part in message, message
    near_cap = make_scene({"objects": [TORUS, TORUS, {"primitive": "icosphere", "subdivisions": 1}]})
    assert len(near_cap.objects) == 3
    with pytest.raises(SceneError, match=r"would draw 4,016,480 triangles together \(objects\[0\]: 1,998,000"):
        near_cap.with_values({"objects[2].subdivisions": 5})


def test_mesh_files_count_towards_the_scenes_triangles(tmp_path: Path, monkeypatch):
    """Mesh files' triangles are known once read: prepare stops at the object that passes the total."""
    import shading_lab.scene.limits as limits
    from shading_lab.draw_list import prepare

    (tmp_path / "tri.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n")
    scene = make_scene({"objects": [{"mesh": str(tmp_path / "tri.obj"), "translate": [i, 0, 0]} for i in range(4)]})
    monkeypatch.setattr(limits, "MAX_SCENE_TRIANGLES", 5)
    with pytest.raises(SceneError, match=r"would draw at least 6 triangles together \(objects\[0\]: 2, objects\[1\]: "
                                         r"2, objects\[2\]: 2\); at most 5 in all"):
        prepare(scene)
    monkeypatch.setattr(limits, "MAX_SCENE_TRIANGLES", 8)
    assert len(prepare(scene).items) == 4


def test_a_scene_holds_at_most_max_objects(monkeypatch):
    from shading_lab.scene.limits import MAX_OBJECTS

    _refuse_builds(monkeypatch)
    with pytest.raises(SceneError, match=f"holds {MAX_OBJECTS + 1:,} objects; at most {MAX_OBJECTS:,} were expected"):
        make_scene({"objects": [{"primitive": "cube"}] * (MAX_OBJECTS + 1)})


def test_one_command_builds_each_mesh_once(tmp_path: Path, monkeypatch, capsys):
    """40 different spheres drawn in the four modes: the cache held 32 meshes, so every mode rebuilt all 40."""
    import shading_lab.meshes.build as build
    from shading_lab.cli import main
    from shading_lab.meshes import clear_mesh_cache

    clear_mesh_cache()
    built: list[tuple] = []
    real = build.build

    def counting(key, mirrored):
        built.append((key, mirrored))
        return real(key, mirrored)

    monkeypatch.setattr(build, "build", counting)
    objects = "".join(f'[[objects]]\nprimitive = "icosphere"\nsubdivisions = 0\nradius = {0.01 * (i + 1):.2f}\n'
                      f"translate = [{i % 8 - 4}, {i // 8 - 2}, -4]\n" for i in range(40))
    (tmp_path / "scene.toml").write_text("[render]\nsize = [32, 24]\n[[lights]]\ntype = 'directional'\n" + objects)
    assert main(["render", str(tmp_path / "scene.toml"), "--mode", "all", "-o", str(tmp_path / "out.png")]) == 0
    assert len(built) == len(set(built)) == 40


# --- the memory a command needs, estimated before anything is allocated ------------------------------------

MEASURE = ("import contextlib, io, sys\n"
           "from shading_lab.cli import main\n"
           "with contextlib.redirect_stdout(io.StringIO()):\n"
           "    rc = main(sys.argv[1:])\n"
           "status = open('/proc/self/status').read().split('VmHWM:')[1].split()\n"
           "print(rc, int(status[0]) * 1024)\n")
"""Runs a command and prints its exit code and peak resident memory: VmHWM, this process's own high-water mark
(ru_maxrss would keep the forking parent's peak across exec)."""
FULL = ["--set", "camera.position=[0, 0, 1.3]"]
"""The default scene's sphere filling the image: the reference's arrays are largest where every pixel is covered."""


def _peak(args: list[str], cwd: Path) -> int:
    result = subprocess.run([sys.executable, "-W", "ignore", "-c", MEASURE, *args], cwd=cwd, capture_output=True,
                            text=True, timeout=300, env={**os.environ, "PYTHONPATH": str(ROOT)})
    rc, peak = result.stdout.split()[-2:]
    assert rc == "0", result.stderr
    return int(peak)


def _with_size(args: list[str], size: str) -> list[str]:
    return [a if a != "SIZE" else size for a in args]


MEASURED = {
    "render --mode all to PNG": (["render", "SCENE", "--mode", "all", "--size", "SIZE", "-o", "o.png"],
                                 lambda size: ("image", size, 4, False)),
    "render --mode all to NPY": (["render", "SCENE", "--mode", "all", "--size", "SIZE", "-o", "o.npy"],
                                 lambda size: ("image", size, 4, True)),
    "compare, the object filling the image": (["compare", "SCENE", "--mode", "phong", "--size", "SIZE", "--out", "c",
                                               *FULL], lambda size: ("reference", size, 1)),
    "render --error reference": (["render", "SCENE", "--error", "reference", "--size", "SIZE", "-o", "e.png", *FULL],
                                 lambda size: ("reference", size, 1)),
    "grid of 2x2 panels": (["grid", "SCENE", "--vary", "objects[0].material.shininess=5,50",
                            "--vary", "render.specular=phong,blinn", "--size", "SIZE", "-o", "g.png"],
                           lambda size: ("image", size, 4, False)),
    "turntable of 6 frames": (["turntable", "SCENE", "--frames", "6", "--size", "SIZE", "-o", "t.png"],
                              lambda size: ("animation", size, 6)),
    "profile plot of one mode": (["profile", "SCENE", "--row", "3", "--mode", "phong", "--size", "SIZE", "-o", "p.png"],
                                 lambda size: ("profile", size, 1, True)),
    "profile plot of three modes": (["profile", "SCENE", "--row", "3", "--size", "SIZE", "-o", "p.png"],
                                    lambda size: ("profile", size, 3, True)),
    "profile CSV of three modes": (["profile", "SCENE", "--row", "3", "--size", "SIZE", "-o", "p.csv"],
                                   lambda size: ("profile", size, 3, False)),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(MEASURED))
def test_the_estimate_bounds_the_memory_the_command_then_uses(name: str, tmp_path: Path):
    """The peak resident memory at 768x768 minus the same command's at 8x8 (Python, the driver, the meshes) stays
    within the estimate the command checks first, and the estimate is not loose beyond use (at most 3 times)."""
    from shading_lab import budget

    args, shape = MEASURED[name]
    args = [str(ROOT / "scenes" / "default.toml") if a == "SCENE" else a for a in args]
    small, large = _peak(_with_size(args, "8x8"), tmp_path), _peak(_with_size(args, "768x768"), tmp_path)
    kind, *rest = shape((768, 768))
    if kind == "image":
        need = budget.image_need(name, *rest)
    elif kind == "profile":
        need = budget.profile_need(*rest)
    else:
        need = budget.Need(name, rest[0], budget.REFERENCE if kind == "reference" else budget.ANIMATION, rest[1])
    used = large - small
    assert used <= need.bytes <= 3 * used, (name, used, need.bytes)


def test_a_render_larger_than_memory_allows_is_refused_before_drawing(tmp_path: Path):
    """--mode all at 16384x16384 ended in MemoryError at 5.5–7 GB; with a 64 MiB limit 1024x1024 is refused alike."""
    out = tmp_path / "out.png"
    out.write_bytes(b"previous")
    result = subprocess.run([sys.executable, "-m", "shading_lab.cli", "render", str(ROOT / "scenes" / "default.toml"),
                             "--mode", "all", "--size", "1024x1024", "-o", str(out)], capture_output=True, text=True,
                            timeout=120, env={**os.environ, "SHADING_LAB_MEMORY_LIMIT": "64M"})
    assert result.returncode == 2 and "Traceback" not in result.stderr, result.stderr
    flat = " ".join(result.stderr.split())
    for part in ("render (4 panels) at 1024x1024 would need about 84 MiB of memory", "84 bytes per pixel",
                 "the limit is 64 MiB ($SHADING_LAB_MEMORY_LIMIT=64M)",
                 "the largest size of this shape that fits is 893x893", "a smaller --size"):
        assert part in flat, (part, result.stderr)
    assert out.read_bytes() == b"previous" and sorted(p.name for p in tmp_path.iterdir()) == ["out.png"]


SIZED_COMMANDS = {
    "render": ["render", "SCENE", "--size", "2048x2048", "-o", "OUT/o.png"],
    "render --error": ["render", "SCENE", "--error", "truth", "--size", "512x512", "-o", "OUT/o.png"],
    "compare": ["compare", "SCENE", "--size", "512x512", "--out", "OUT/c"],
    "grid": ["grid", "SCENE", "--vary", "objects[0].material.shininess=5,50", "--size", "1024x1024", "-o", "OUT/g.npy"],
    "turntable": ["turntable", "SCENE", "--frames", "40", "--size", "512x512", "-o", "OUT/t.png"],
    "profile": ["profile", "SCENE", "--row", "3", "--size", "2048x2048", "-o", "OUT/p.csv"],
    "bench": ["bench", "SCENE", "--frames", "1", "--cold", "0", "--size", "1024x1024"],
    "view": ["view", "SCENE", "--size", "2048x2048"],
    "study error-vs-time": ["study", "error-vs-time", "--scene", "sphere", "--quick", "--size", "512x512", "--no-plot",
                            "--out", "OUT/s"],
}


@pytest.mark.parametrize("command", list(SIZED_COMMANDS))
def test_every_sized_command_checks_its_memory_first(command: str, tmp_path: Path, monkeypatch, capsys):
    """Every command that takes a size refuses, before drawing or writing, what would pass a 32 MiB limit."""
    import shading_lab.gpu.renderer as renderer
    from shading_lab.cli import main

    def no_renderer(*_args, **_kwargs):
        raise AssertionError("a Renderer was made before the memory was checked")

    monkeypatch.setattr(renderer.Renderer, "__init__", no_renderer)
    monkeypatch.setenv("SHADING_LAB_MEMORY_LIMIT", "32M")
    args = [str(ROOT / "scenes" / "default.toml") if a == "SCENE" else a.replace("OUT", str(tmp_path))
            for a in SIZED_COMMANDS[command]]
    assert main(args) == 2
    err = " ".join(capsys.readouterr().err.split())
    assert "would need about" in err and "the limit is 32 MiB" in err and "that fits is" in err, err
    assert list(tmp_path.rglob("*.*")) == []


def test_the_python_api_checks_its_memory_first(monkeypatch):
    import shading_lab as sl

    monkeypatch.setenv("SHADING_LAB_MEMORY_LIMIT", "1M")
    with pytest.raises(BudgetError, match=r"render\(\) \(4 panels\) at 1024x1024 would need about 165 MiB"):
        sl.render(_scene(), mode="all", size=(1024, 1024), backend="egl")
    with pytest.raises(BudgetError, match=r"grid \(3 panels\) at 512x512 would need about 16 MiB"):
        sl.grid(_scene(), {"objects[0].material.shininess": [1, 10, 100]}, size=(512, 512), backend="egl")


def test_a_memory_limit_that_is_not_a_size_is_a_paragraph(capsys, monkeypatch):
    from shading_lab.cli import main

    monkeypatch.setenv("SHADING_LAB_MEMORY_LIMIT", "lots")
    assert main(["render", str(ROOT / "scenes" / "default.toml"), "-o", "never.png"]) == 2
    assert "$SHADING_LAB_MEMORY_LIMIT='lots': a number of bytes above 0" in capsys.readouterr().err


def test_the_largest_size_that_fits_is_the_largest():
    from shading_lab import budget

    need = budget.image_need("render", (4000, 3000), 4, npy=False)
    limit = 10 * 2**20
    w, h = need.largest_size(limit)
    assert budget.Need("r", (w, h), need.rate, 4).bytes <= limit
    assert budget.Need("r", (w + 1, h + 1), need.rate, 4).bytes > limit
    assert abs(w / h - 4 / 3) < 0.01
    assert budget.parse_bytes("1.5G") == 3 * 2**29 and budget.parse_bytes("2048") == 2048


def test_the_limit_is_a_share_of_what_is_available(monkeypatch):
    from shading_lab import budget

    monkeypatch.delenv("SHADING_LAB_MEMORY_LIMIT", raising=False)
    monkeypatch.setattr(budget, "available_memory", lambda: 10 * 2**30)
    limit, source = budget.memory_limit()
    assert limit == int(budget.MEMORY_SHARE * 10 * 2**30) and "80% of the 10.0 GiB available now" in source
