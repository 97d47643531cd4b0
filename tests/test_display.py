"""What `render`, a scene, a mode sheet and `grid` show in a notebook (`_repr_png_`), and that the image is still an array.

Every PNG is checked against the file the command line writes for the same scene (`render -o x.png`, `render --mode
... -o`, `grid -o`: the 8-bit target and the CLI's own path), and the gamma against the formula of docs/architecture.md
applied by the test to `render -o x.npy`, so no expectation comes from the display code under test.
"""

from __future__ import annotations

import io
import json
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import shading_lab
from shading_lab.cli import main
from shading_lab.display import PREVIEW_WIDTH, ModeImages, Picture, Radiance, scene_png
from shading_lab.errors import LabError
from shading_lab.scene import load_scene

ROOT = Path(__file__).resolve().parent.parent
SCENE = ROOT / "scenes/default.toml"
W, H = 64, 48
BRIGHT = {"render.size": [W, H], "lights[0].color": [1.5, 1.4, 1.3]}
"""The default scene, small, with a light bright enough that the PNG's clamp matters."""
GAMMA = {**BRIGHT, "render.gamma": 2.2}
SHININESS = "objects[0].material.shininess"


def _scene(values: dict = BRIGHT):
    return load_scene(SCENE).with_values(values)


def _sets(values: dict = BRIGHT) -> list[str]:
    """The same changes as `--set` arguments for the command line."""
    return [a for path, value in values.items() for a in ("--set", f"{path}={json.dumps(value)}")]


def _decode(png: bytes | None) -> np.ndarray:
    assert isinstance(png, bytes) and png.startswith(b"\x89PNG\r\n\x1a\n"), "a PNG was expected"
    image = Image.open(io.BytesIO(png))
    assert image.mode == "RGB"
    return np.asarray(image)


def _cli_png(tmp_path: Path, *argv: str) -> np.ndarray:
    out = tmp_path / "cli.png"
    assert main([*argv, "-o", str(out)]) == 0
    return np.asarray(Image.open(out).convert("RGB"))


@pytest.mark.parametrize("values", [BRIGHT, GAMMA], ids=["no-gamma", "gamma-2.2"])
def test_a_render_shows_the_png_render_writes(tmp_path, values):
    image = shading_lab.render(_scene(values))
    shown = _decode(image._repr_png_())
    assert np.array_equal(shown, _cli_png(tmp_path, "render", str(SCENE), *_sets(values)))
    assert main(["render", str(SCENE), *_sets(values), "-o", str(tmp_path / "r.npy")]) == 0
    radiance = np.load(tmp_path / "r.npy").astype(np.float64)
    assert radiance.max() > 1.0, "the light is bright enough that clamping matters"
    exponent = 1.0 / 2.2 if "render.gamma" in values else 1.0
    assert np.array_equal(shown, np.round(np.clip(radiance, 0.0, 1.0) ** exponent * 255.0).astype(np.uint8))


def test_the_gamma_changes_what_is_shown(tmp_path):
    plain = _decode(shading_lab.render(_scene(BRIGHT))._repr_png_())
    with_gamma = _decode(shading_lab.render(_scene(GAMMA))._repr_png_())
    mid = (plain > 20) & (plain < 200)
    assert mid.sum() > 100 and (with_gamma[mid].astype(int) > plain[mid]).all(), "gamma 2.2 lifts the mid-tones"


def test_the_render_stays_an_array_and_views_keep_the_gamma(tmp_path):
    image = shading_lab.render(_scene(GAMMA))
    assert isinstance(image, np.ndarray) and image.dtype == np.float32 and image.shape == (H, W, 3)
    assert image.gamma == 2.2
    crop = image[4:20, 8:40]
    assert isinstance(crop, Radiance) and crop.gamma == 2.2
    assert np.array_equal(_decode(crop._repr_png_()), _decode(image._repr_png_())[4:20, 8:40])
    assert pickle.loads(pickle.dumps(image)).gamma == 2.2 and image.copy().gamma == 2.2
    assert type(image - image) is np.ndarray and type(image.max()) is np.float32, "arithmetic gives plain data"
    doubled = image.copy()
    doubled *= 2
    assert isinstance(doubled, Radiance) and np.array_equal(doubled, np.asarray(image) * 2)
    assert image[:, :, 0]._repr_png_() is None, "one channel is no RGB image: shown as text"


def test_a_mode_sheet_shows_the_sheet_render_writes(tmp_path):
    images = shading_lab.render(_scene(), mode="flat,phong")
    assert isinstance(images, ModeImages) and list(images) == ["flat", "phong"]
    assert all(isinstance(im, Radiance) for im in images.values())
    expected = _cli_png(tmp_path, "render", str(SCENE), *_sets(), "--mode", "flat,phong")
    assert np.array_equal(_decode(images._repr_png_()), expected)
    assert isinstance(images.sheet(), Picture) and np.array_equal(images.sheet(), expected)


def test_a_scene_shows_a_small_render_of_itself(tmp_path):
    big = load_scene(ROOT / "scenes/default.toml").with_values({"render.size": [640, 480]})
    w, h = PREVIEW_WIDTH, PREVIEW_WIDTH * 480 // 640
    shown = _decode(scene_png(big))
    assert shown.shape == (h, w, 3)
    assert np.array_equal(shown, _cli_png(tmp_path, "render", str(ROOT / "scenes/default.toml"), "--size", f"{w}x{h}"))
    assert _decode(scene_png(_scene())).shape == (H, W, 3), "a small scene is not enlarged"


_IN_IPYTHON = """
import sys
from IPython.core.interactiveshell import InteractiveShell
shell = InteractiveShell.instance()
import shading_lab
from shading_lab.display import scene_png
scene = shading_lab.load_scene(sys.argv[1])
data, _ = shell.display_formatter.format(scene)
print(hasattr(scene, "_repr_png_"), data.get("image/png") == scene_png(scene))
"""


def test_in_ipython_importing_the_lab_makes_scenes_show_themselves():
    """The Scene data class has no display method; `import shading_lab` in IPython registers one for it."""
    done = subprocess.run([sys.executable, "-c", _IN_IPYTHON, str(SCENE)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["False", "True"], done.stdout


def test_grid_from_python_shows_the_sheet_the_grid_command_writes(tmp_path):
    sheet = shading_lab.grid(SCENE, {SHININESS: [1, 10, 100]}, mode="gouraud,phong", size=(W, H))
    assert isinstance(sheet, Picture) and sheet.dtype == np.uint8
    expected = _cli_png(tmp_path, "grid", str(SCENE), "--size", f"{W}x{H}", "--vary", f"{SHININESS}=1,10,100",
                        "--mode", "gouraud,phong")
    assert np.array_equal(_decode(sheet._repr_png_()), expected)
    two = shading_lab.grid(_scene(), {SHININESS: [5, 50], "lights[0].color": [[1, 1, 1], [0.5, 0.2, 0.2]]})
    expected = _cli_png(tmp_path, "grid", str(SCENE), *_sets(), "--vary", f"{SHININESS}=5,50",
                        "--vary", "lights[0].color=[1, 1, 1],[0.5, 0.2, 0.2]")
    assert np.array_equal(two, expected)


def test_grid_from_python_refuses_bad_input_with_the_loaders_message(tmp_path):
    scene = _scene()
    with pytest.raises(LabError, match="shininess"):
        shading_lab.grid(scene, {SHININESS: [10, -1]})
    with pytest.raises(LabError, match="has no values"):
        shading_lab.grid(scene, {SHININESS: []})
    with pytest.raises(LabError, match="did you mean 'phong'"):
        shading_lab.grid(scene, {SHININESS: [1]}, mode="phongg")


def test_a_missing_notebook_package_names_the_extra(monkeypatch):
    import shading_lab.notebook as notebook

    monkeypatch.setitem(sys.modules, "jupyter_rfb", None)
    with pytest.raises(LabError, match=r"'jupyter_rfb'.*pip install 'shading-lab\[notebook\]'"):
        notebook.require("jupyter_rfb")
    monkeypatch.setitem(notebook._LAZY, "Probe", "jupyter_rfb")
    with pytest.raises(LabError, match=r"shading_lab.notebook.Probe needs .*'jupyter_rfb'.*shading-lab\[notebook\]"):
        notebook.Probe
    with pytest.raises(AttributeError):
        notebook.NoSuchThing


def test_labelled_converts_radiance_with_its_gamma_and_keeps_8bit_pixels(tmp_path):
    from shading_lab.display import labelled

    image = shading_lab.render(_scene(GAMMA))
    png = _cli_png(tmp_path, "render", str(SCENE), *_sets(GAMMA))
    sheet = labelled({"radiance": image, "png": png})
    assert isinstance(sheet, Picture)
    assert np.array_equal(sheet, shading_lab.labelled_row([png, png], ["radiance", "png"]))
