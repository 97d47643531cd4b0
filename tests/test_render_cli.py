"""`shading-lab render` and `shader` as a user runs them, and the package as `pip install .` installs it."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

ROOT = Path(__file__).resolve().parent.parent
SCENES = sorted((ROOT / "scenes").glob("*.toml"))


def _run(*args: str, cwd: Path = ROOT, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "shading_lab.cli", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=120, env=env)


def test_render_writes_an_rgb_png_of_the_scene_size(tmp_path: Path):
    out = tmp_path / "default.png"
    result = _run("render", "scenes/default.toml", "-o", str(out))
    assert result.returncode == 0, result.stderr
    image = Image.open(out)
    assert image.mode == "RGB" and image.size == (640, 480)
    pixels = np.asarray(image)
    assert pixels[240, 320].sum() > 100 and tuple(pixels[0, 0]) == (20, 23, 28), "sphere in the middle, background at the corner"


@pytest.mark.osmesa
def test_flags_override_the_scene_and_npy_holds_float32_radiance(tmp_path: Path):
    out = tmp_path / "x.npy"
    result = _run("render", "scenes/default.toml", "--mode", "gouraud", "--specular", "blinn", "--size", "80x60",
                  "--backend", "osmesa", "-o", str(out))
    assert result.returncode == 0, result.stderr
    data = np.load(out)
    assert data.dtype == np.float32 and data.shape == (60, 80, 3)
    from shading_lab.render_api import render
    from shading_lab.scene import load_scene

    expected = render(load_scene(ROOT / "scenes/default.toml"), mode="gouraud", specular="blinn", size=(80, 60))
    assert np.array_equal(data, expected)


def test_mode_all_puts_four_labelled_panels_side_by_side(tmp_path: Path):
    out = tmp_path / "all.png"
    assert _run("render", "scenes/cube_faceting.toml", "--mode", "all", "--size", "120x90", "-o", str(out)).returncode == 0
    image = np.asarray(Image.open(out))
    assert image.shape[1] == 4 * 120 + 3 * 4 and image.shape[0] > 90
    panels = [image[:90, i * 124:i * 124 + 120].astype(int) for i in range(4)]
    assert all(np.abs(panels[i] - panels[i + 1]).max() > 20 for i in range(3)), "each mode looks different"


@pytest.mark.parametrize("scene", SCENES, ids=[s.stem for s in SCENES])
def test_every_shipped_scene_renders_cleanly(renderer, scene):
    from shading_lab.scene import load_scene

    loaded = load_scene(scene)
    for mode in ("ambient", "flat", "gouraud", "phong"):
        image = renderer.render(loaded, mode=mode, size=(160, 120))
        assert np.isfinite(image).all()
        covered = np.abs(image - np.array(loaded.render.background, np.float32)).max(axis=2) > 1e-6
        assert covered.mean() > 0.03, f"{scene.name} {mode}: the object should be visible"


def test_render_never_imports_glfw(tmp_path: Path):
    code = ("import sys; from shading_lab.cli import main; "
            f"rc = main(['render', 'scenes/default.toml', '--size', '32x24', '-o', r'{tmp_path / 'a.png'}']); "
            "print('glfw' in sys.modules, rc)")
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert result.stdout.split()[-2:] == ["False", "0"], result.stdout + result.stderr


def test_a_plain_render_leaves_out_what_only_other_paths_need(tmp_path: Path):
    """A cold `render` imports neither `ctypes.util` (glcontext's library lookup, which the named libraries make
    needless) nor what it brings (`shutil`, `subprocess`, `tempfile`): about 10 ms of every cold start."""
    code = ("import sys; from shading_lab.cli import main; "
            f"rc = main(['render', 'scenes/default.toml', '--size', '32x24', '-o', r'{tmp_path / 'a.png'}']); "
            "print(sorted(m for m in ('ctypes.util', 'shutil', 'subprocess', 'tempfile') if m in sys.modules), rc)")
    env = {k: v for k, v in os.environ.items() if not k.startswith("GLCONTEXT_")}
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True,
                            timeout=60, check=False)
    assert result.stdout.strip().splitlines()[-1] == "[] 0", result.stdout + result.stderr


def test_shader_command_prints_the_glsl_that_compiles():
    result = _run("shader", "scenes/default.toml", "--mode", "flat", "--stage", "geometry")
    assert result.returncode == 0
    assert result.stdout.startswith("#version 330 core\n#define NUM_DIR_LIGHTS 1")
    assert "spot_lights" not in result.stdout and "vec3 shade(" in result.stdout
    bad = _run("shader", "scenes/default.toml", "--mode", "phong", "--stage", "geometry")
    assert bad.returncode == 2 and "no geometry stage" in bad.stderr and "Traceback" not in bad.stderr


@pytest.mark.slow
def test_a_plain_pip_install_finds_its_shaders_and_scenes(tmp_path: Path):
    """Build the wheel, install it (without dependencies) into a folder, and render from elsewhere."""
    wheel_dir, target = tmp_path / "wheel", tmp_path / "site"
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
                            "-w", str(wheel_dir), str(ROOT)], capture_output=True, text=True, timeout=300)
    if build.returncode != 0 and "hatchling" in build.stderr:
        build = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheel_dir),
                                str(ROOT)], capture_output=True, text=True, timeout=300)
    assert build.returncode == 0, build.stderr
    wheel = next(wheel_dir.glob("shading_lab-*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    assert "shading_lab/_data/shaders/lighting.glsl" in names and "shading_lab/_data/scenes/default.toml" in names
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(target), str(wheel)],
                   check=True, capture_output=True, timeout=300)
    env = {**os.environ, "PYTHONPATH": str(target), "PYTHONNOUSERSITE": "1"}
    code = ("import shading_lab.paths as p, sys; from shading_lab.cli import main; "
            "print(p.SHADER_DIR); sys.exit(main(['render', str(p.DEFAULT_SCENE), '--size', '40x30', '-o', 'o.png']))")
    result = subprocess.run([sys.executable, "-I", "-c", f"import sys; sys.path.insert(0, r'{target}'); " + code],
                            cwd=tmp_path, capture_output=True, text=True, timeout=120, env=env)
    assert result.returncode == 0, result.stderr
    assert str(target) in result.stdout.splitlines()[0]
    assert (tmp_path / "o.png").is_file()


@pytest.mark.parametrize("backend", ["egl", "osmesa"])
def test_the_8bit_target_gives_the_same_bytes_as_rounding_the_float_image(backend):
    """PNGs are drawn into an RGBA8 target (a quarter of the bandwidth); GL's clamp-and-round must equal to_8bit."""
    from shading_lab.draw_list import prepare
    from shading_lab.gpu.renderer import Renderer
    from shading_lab.image import to_8bit
    from shading_lab.scene import load_scene

    with Renderer(backend=backend) as f32, Renderer(backend=backend, target="rgba8") as u8:
        for path in SCENES:
            scene = load_scene(path)
            for mode in ("ambient", "flat", "gouraud", "phong"):
                draw_list = prepare(scene, mode=mode, size=(97, 61))
                f32.draw(draw_list)
                u8.draw(draw_list)
                assert np.array_equal(to_8bit(f32.read()), u8.read_rgb8()), (path.name, mode)
    with pytest.raises(ValueError):
        Renderer(backend=backend, target="rgba16")
