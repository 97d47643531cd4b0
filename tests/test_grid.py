"""`shading-lab grid`: every panel against `render --set` of the same cell, the sheet's headers, the NPY with its
sidecar JSON, the mode axis, and bad `--vary` values refused (exit 2, the loader's message) before any drawing.

The expected panels come from `render --set` (one image per cell, its own Renderer and code path), so they do
not come from the grid code under test.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from shading_lab.cli import main
from shading_lab.figures import grid as grid_module
from shading_lab.figures.grid import BACKGROUND, GAP, header_heights, split_top_level

W, H = 40, 30
SCENE = f"""\
[render]
size = [{W}, {H}]
mode = "phong"

[camera]
position = [0.3, 1.5, 3.5]

[[lights]]
type = "point"
position = [1.5, 2.5, 2.0]
color = [1.0, 0.9, 0.8]

[[objects]]
primitive = "uv_sphere"
[objects.material]
kd = [0.3, 0.4, 0.8]
ks = [0.7, 0.7, 0.7]
shininess = 40.0
"""
SHININESS = "objects[0].material.shininess"
COLOR = "lights[0].color"


@pytest.fixture
def scene(tmp_path: Path) -> Path:
    path = tmp_path / "sweep.toml"
    path.write_text(SCENE)
    return path


def _cli(*argv: str) -> int:
    return main([str(a) for a in argv])


def _render(scene: Path, out: Path, *options: str) -> np.ndarray:
    assert _cli("render", scene, *options, "-o", out) == 0
    return np.load(out) if out.suffix == ".npy" else np.asarray(Image.open(out).convert("RGB"))


def _panels_of_sheet(sheet: np.ndarray, rows: int, cols: int) -> np.ndarray:
    """Cut the panels out of a sheet by the documented layout: header strips on top and on the left."""
    top = header_heights(H)[1]
    left = sheet.shape[1] - (cols * W + (cols - 1) * GAP)
    return np.stack([np.stack([sheet[top + r * (H + GAP):top + r * (H + GAP) + H,
                                     left + c * (W + GAP):left + c * (W + GAP) + W] for c in range(cols)])
                     for r in range(rows)])


def test_values_split_at_top_level_commas_only():
    assert split_top_level("[1,0,0],[0, 1,0]") == ["[1,0,0]", "[0, 1,0]"]
    assert split_top_level("1, 10,100") == ["1", "10", "100"]
    assert split_top_level("'a,b',{x = 1, y = 2}") == ["'a,b'", "{x = 1, y = 2}"]


def test_1d_sheet_panels_equal_render_set(scene, tmp_path):
    values = ["1", "10", "100"]
    assert _cli("grid", scene, "--vary", f"{SHININESS}={','.join(values)}", "-o", tmp_path / "g.png") == 0
    sheet = np.asarray(Image.open(tmp_path / "g.png").convert("RGB"))
    panels = _panels_of_sheet(sheet, 1, 3)
    for c, v in enumerate(values):
        expected = _render(scene, tmp_path / f"r{c}.png", "--set", f"{SHININESS}={v}")
        np.testing.assert_array_equal(panels[0, c], expected)
    assert not np.array_equal(panels[0, 0], panels[0, 2])


def test_2d_npy_panels_equal_render_set(scene, tmp_path):
    shininess, colors = ["2", "50"], ["[1, 0.2, 0.2]", "[0.2,1,0.2]", "[0.2, 0.2, 1]"]
    assert _cli("grid", scene, "--vary", f"{SHININESS}={','.join(shininess)}",
                "--vary", f"{COLOR}={','.join(colors)}", "-o", tmp_path / "g.npy") == 0
    panels = np.load(tmp_path / "g.npy")
    assert panels.shape == (2, 3, H, W, 3) and panels.dtype == np.float32
    for r, p in enumerate(shininess):
        for c, color in enumerate(colors):
            expected = _render(scene, tmp_path / f"r{r}{c}.npy", "--set", f"{SHININESS}={p}", "--set",
                               f"{COLOR}={color}")
            np.testing.assert_array_equal(panels[r, c], expected)


def test_2d_sheet_panels_equal_render_set(scene, tmp_path):
    assert _cli("grid", scene, "--vary", f"{SHININESS}=3,300", "--vary", f"{COLOR}=[1,0.5,0.5],[0.5,0.5,1]",
                "--specular", "blinn", "-o", tmp_path / "g.png") == 0
    panels = _panels_of_sheet(np.asarray(Image.open(tmp_path / "g.png").convert("RGB")), 2, 2)
    expected = _render(scene, tmp_path / "r.png", "--specular", "blinn", "--set", f"{SHININESS}=300",
                       "--set", f"{COLOR}=[0.5,0.5,1]")
    np.testing.assert_array_equal(panels[1, 1], expected)


def test_sheet_has_header_strips_with_text(scene, tmp_path):
    assert _cli("grid", scene, "--vary", f"{SHININESS}=1,10", "--mode", "gouraud,phong", "-o",
                tmp_path / "g.png") == 0
    sheet = np.asarray(Image.open(tmp_path / "g.png").convert("RGB"))
    top = header_heights(H)[1]
    left = sheet.shape[1] - (2 * W + GAP)
    assert sheet.shape[0] == top + 2 * H + GAP and left > 2 * GAP
    line = top // 3
    inked = lambda region: bool((np.abs(region.astype(int) - BACKGROUND).sum(axis=-1) > 100).any())  # noqa: E731
    assert inked(sheet[:line]), "the title line is empty"
    assert inked(sheet[line:2 * line, left:]), "the column path is not drawn"
    for c in range(2):
        x = left + c * (W + GAP)
        assert inked(sheet[2 * line:top, x:x + W]), f"column {c}'s value is not drawn"
    for r in range(2):
        y = top + r * (H + GAP)
        assert inked(sheet[y:y + H, :left]), f"row {r}'s header is not drawn"


def test_title_names_mode_specular_and_the_one_p(scene):
    from shading_lab.scene import load_scene

    base = load_scene(scene)
    one_p = grid_module.build_grid(base, [grid_module.parse_vary(f"{COLOR}=[1,1,1],[1,0,0]")], [None])
    assert grid_module.title(one_p, "s.toml", None) == "s.toml · phong mode · phong specular · p = 40"
    sweep_p = grid_module.build_grid(base, [grid_module.parse_vary(f"{SHININESS}=1,2")], ["flat", "gouraud"])
    assert grid_module.title(sweep_p, "s.toml", "blinn") == "s.toml · modes by row · blinn specular"


def test_npy_sidecar_json(scene, tmp_path):
    assert _cli("grid", scene, "--vary", f"{COLOR}=[1,0,0],[0,1,0]", "--mode", "flat,gouraud,phong",
                "--size", "20x16", "-o", tmp_path / "g.npy") == 0
    assert np.load(tmp_path / "g.npy").shape == (3, 2, 16, 20, 3)
    data = json.loads((tmp_path / "g.json").read_text())
    assert data["shape"] == [3, 2, 16, 20, 3]
    assert data["rows"] == {"path": "mode", "values": ["flat", "gouraud", "phong"]}
    assert data["columns"] == {"path": COLOR, "values": [[1, 0, 0], [0, 1, 0]]}
    assert data["modes"] == [["flat"] * 2, ["gouraud"] * 2, ["phong"] * 2]
    assert data["specular"] == ["phong"]


def test_mode_axis_is_one_row_per_mode(scene, tmp_path):
    assert _cli("grid", scene, "--vary", f"{SHININESS}=5,500", "--mode", "gouraud,flat", "-o",
                tmp_path / "g.npy") == 0
    panels = np.load(tmp_path / "g.npy")
    assert panels.shape[:2] == (2, 2)
    for r, mode in enumerate(("gouraud", "flat")):
        expected = _render(scene, tmp_path / f"{mode}.npy", "--mode", mode, "--set", f"{SHININESS}=500")
        np.testing.assert_array_equal(panels[r, 1], expected)


def test_2d_sweep_with_several_modes_is_refused(scene, tmp_path, capsys):
    code = _cli("grid", scene, "--vary", f"{SHININESS}=1,2", "--vary", f"{COLOR}=[1,1,1]", "--mode", "flat,phong",
                "-o", tmp_path / "g.png")
    assert code == 2 and "one mode" in capsys.readouterr().err
    assert not (tmp_path / "g.png").exists()


@pytest.fixture
def no_drawing(monkeypatch):
    from shading_lab.gpu import renderer

    def refuse(*args, **kwargs):
        raise AssertionError("a Renderer was made before the --vary values were checked")

    monkeypatch.setattr(renderer.Renderer, "__init__", refuse)


@pytest.mark.parametrize("vary, first_bad", [
    (f"{SHININESS}=10,-1", f"{SHININESS}=-1"),
    ("objects[0].material.shinines=10,20", "objects[0].material.shinines=10"),
    ("lights[3].color=[1,1,1],[1,0,0]", "lights[3].color=[1,1,1]"),
])
def test_bad_vary_value_gives_the_loaders_message_before_drawing(scene, tmp_path, capsys, no_drawing, vary,
                                                                 first_bad):
    code = _cli("grid", scene, "--vary", vary, "-o", tmp_path / "g.npy")
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    assert not list(tmp_path.glob("g.*"))
    assert _cli("render", scene, "--set", first_bad, "-o", tmp_path / "r.png") == 2
    expected = capsys.readouterr().err
    assert " ".join(err.replace("--vary", "--set").split()) == " ".join(expected.split())


def test_value_that_is_not_toml_is_refused(scene, tmp_path, capsys, no_drawing):
    assert _cli("grid", scene, "--vary", f"{SHININESS}=1,[2", "-o", tmp_path / "g.png") == 2
    err = capsys.readouterr().err
    assert "--vary" in err and "is not a TOML value" in err and not (tmp_path / "g.png").exists()


def test_progress_counts_every_panel(scene):
    from shading_lab.scene import load_scene

    class Count:
        steps = 0

        def step(self, what: str = "") -> None:
            self.steps += 1

    count = Count()
    grid = grid_module.build_grid(load_scene(scene), [grid_module.parse_vary(f"{SHININESS}=1,2,3")], ["flat", "phong"])
    grid_module.render_grid(grid, eight_bit=True, size=(8, 6), progress=count)
    assert count.steps == 6
