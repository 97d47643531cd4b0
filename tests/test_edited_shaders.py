"""Every command renders with an edited copy of the shaders (`--shaders DIR` or $SHADING_LAB_SHADER_DIR),
so a student's change to lighting.glsl is seen by `render`, checked by `compare` and its errors are mapped
to the copy's file:line."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

ROOT = Path(__file__).resolve().parent.parent
DIFFUSE = "color += material_kd.rgb * I * max(0.0, n_dot_l);"
ENV = "SHADING_LAB_SHADER_DIR"

SCENE = """
[render]
size = [160, 120]
background = [0.0, 0.0, 0.0]
mode = "phong"

[camera]
position = [0.0, 0.0, 4.0]
target = [0.0, 0.0, 0.0]
fov_y = 40.0

[ambient]
color = [0.2, 0.2, 0.2]

[[lights]]
type = "directional"
direction = [{dx}, 0.0, 0.0]
color = [1.0, 1.0, 1.0]

[[objects]]
primitive = "icosphere"
subdivisions = 4
[objects.material]
ka = [0.2, 0.2, 0.2]
kd = [0.8, 0.8, 0.8]
ks = [0.0, 0.0, 0.0]
shininess = 10.0
"""
"""A sphere lit from its left side only (light travelling +x): its right half has n·l < 0. No specular, so
the diffuse term is all that lights it."""


def _run(*args: str, env: dict | None = None, cwd: Path) -> subprocess.CompletedProcess:
    """The CLI as a user runs it, from `cwd` (a test folder: the package comes from the environment)."""
    full = {k: v for k, v in os.environ.items() if k != ENV}
    full.update(env or {})
    return subprocess.run([sys.executable, "-m", "shading_lab.cli", *args], capture_output=True, text=True,
                          timeout=300, env=full, cwd=cwd)


def _copy(tmp_path: Path, name: str, edit: tuple[str, str] | None = None) -> Path:
    folder = tmp_path / name
    shutil.copytree(ROOT / "shaders", folder)
    if edit is not None:
        lighting = folder / "lighting.glsl"
        text = lighting.read_text()
        assert edit[0] in text
        lighting.write_text(text.replace(edit[0], edit[1]))
    return folder


@pytest.fixture
def setup(tmp_path: Path):
    scene = tmp_path / "side-lit.toml"
    scene.write_text(SCENE.format(dx=1.0))
    flipped = tmp_path / "other-side.toml"
    flipped.write_text(SCENE.format(dx=-1.0))
    good = _copy(tmp_path, "shaders-good")
    planted = _copy(tmp_path, "shaders-abs", (DIFFUSE, DIFFUSE.replace("max(0.0, n_dot_l)", "abs(n_dot_l)")))
    return tmp_path, scene, flipped, good, planted


def _png(path: Path) -> np.ndarray:
    return np.asarray(Image.open(path).convert("RGB")).astype(int)


@pytest.mark.slow
def test_compare_finds_a_planted_bug_and_its_diff_shows_where(setup):
    tmp, scene, flipped, good, planted = setup
    ok = _run("compare", str(scene), "--shaders", str(good), "--out", str(tmp / "good-out"), cwd=tmp)
    assert ok.returncode == 0, ok.stdout + ok.stderr
    bad = _run("compare", str(scene), "--shaders", str(planted), "--out", str(tmp / "bad-out"), cwd=tmp)
    assert bad.returncode == 1, bad.stdout + bad.stderr
    assert "phong: max |Δ|" in bad.stdout and "over tolerance" in bad.stdout

    # Where n·l < 0, found without the lab's reference or the planted copy: the pixels the *opposite* light
    # (direction -x) lights beyond the ambient term, rendered with the shipped shaders.
    lit = _run("render", str(scene), "-o", str(tmp / "lit.png"), cwd=tmp)
    assert lit.returncode == 0, lit.stderr
    other = _run("render", str(flipped), "-o", str(tmp / "other.png"), cwd=tmp)
    assert other.returncode == 0, other.stderr
    ambient_level = round(0.2 * 0.2 * 255)
    back = _png(tmp / "other.png")[:, :, 0] > ambient_level + 8
    front = _png(tmp / "lit.png")[:, :, 0] > ambient_level + 2

    h, w = back.shape  # diff.png: the heatmap at the top left, its legend underneath
    diff = _png(tmp / "bad-out" / "phong" / "diff.png")[:h, :w]
    red = (diff[:, :, 0] == 255) & (diff[:, :, 1] == 0) & (diff[:, :, 2] == 0)
    assert red.sum() > 0.25 * back.sum() > 0
    assert not (red & front).any(), "the planted bug changes nothing where n·l > 0"
    assert red[back].mean() > 0.8, "most of the n·l < 0 half is marked over tolerance"
    good_diff = _png(tmp / "good-out" / "phong" / "diff.png")[:h, :w]
    assert not ((good_diff[:, :, 0] == 255) & (good_diff[:, :, 1] == 0) & (good_diff[:, :, 2] == 0)).any()


@pytest.mark.slow
def test_render_and_the_variable_use_the_edited_copy(setup):
    tmp, scene, _, good, planted = setup
    for name, args, env in (("shipped", (), None), ("good", ("--shaders", str(good)), None),
                            ("planted", ("--shaders", str(planted)), None), ("env", (), {ENV: str(planted)}),
                            ("flag-wins", ("--shaders", str(good)), {ENV: str(planted)})):
        result = _run("render", str(scene), "-o", str(tmp / f"{name}.png"), *args, env=env, cwd=tmp)
        assert result.returncode == 0, (name, result.stderr)
    shipped = _png(tmp / "shipped.png")
    assert np.array_equal(shipped, _png(tmp / "good.png"))
    assert np.array_equal(shipped, _png(tmp / "flag-wins.png"))
    planted_img = _png(tmp / "planted.png")
    assert np.abs(planted_img - shipped).max() > 40, "the planted bug lights the far side"
    assert np.array_equal(planted_img, _png(tmp / "env.png"))

    result = _run("compare", str(scene), "--out", str(tmp / "env-out"), env={ENV: str(planted)}, cwd=tmp)
    assert result.returncode == 1, result.stdout + result.stderr
    printed = _run("shader", str(scene), env={ENV: str(planted)}, cwd=tmp)
    assert printed.returncode == 0 and "abs(n_dot_l)" in printed.stdout, printed.stderr
    assert "abs(n_dot_l)" not in _run("shader", str(scene), cwd=tmp).stdout


@pytest.mark.parametrize("command", [
    ("render", "{scene}", "-o", "{tmp}/x.png"),
    ("compare", "{scene}", "--out", "{tmp}/cmp"),
    ("bench", "{scene}", "--frames", "1", "--cold", "0"),
    ("study", "error-vs-time", "--scene", "{scene}", "--quick", "--no-plot", "--out", "{tmp}/ev"),
])
def test_a_broken_copy_is_exit_2_with_its_file_and_line(setup, command):
    tmp, scene, _, _, _ = setup
    broken = _copy(tmp, "shaders-copy", ("float n_dot_l = dot(N, L);", "float n_dot_l = dot(N, L)"))
    line = next(i for i, text in enumerate((broken / "lighting.glsl").read_text().splitlines(), 1)
                if "float n_dot_l = dot(N, L)" in text)
    args = [a.format(scene=scene, tmp=tmp) for a in command]
    for how, extra, env in (("flag", ["--shaders", str(broken)], None), ("env", [], {ENV: str(broken)})):
        result = _run(*args, *extra, env=env, cwd=tmp)
        assert result.returncode == 2, (how, result.stdout, result.stderr)
        assert "Traceback" not in result.stderr
        assert re.search(rf"shaders-copy/lighting\.glsl:({line}|{line + 1})\b", result.stderr), (how, result.stderr)


def test_a_folder_that_is_not_a_shader_copy_is_refused(tmp_path: Path):
    scene = tmp_path / "s.toml"
    scene.write_text(SCENE.format(dx=1.0))
    (tmp_path / "empty").mkdir()
    for folder, words in ((tmp_path / "missing", "is not a folder"), (tmp_path / "empty", "lacks ambient.frag")):
        result = _run("render", str(scene), "-o", str(tmp_path / "x.png"), "--shaders", str(folder), cwd=tmp_path)
        text = " ".join(result.stderr.split())
        assert result.returncode == 2 and words in text and "cp -r" in text and "(--shaders)" in text, text
        result = _run("render", str(scene), "-o", str(tmp_path / "x.png"), env={ENV: str(folder)}, cwd=tmp_path)
        text = " ".join(result.stderr.split())
        assert result.returncode == 2 and words in text and f"${ENV}" in text, text


def test_every_command_offers_shaders_and_shader_says_its_default_stage() -> None:
    from shading_lab.cli import COMMANDS, build_parser

    helps = {}
    for command in COMMANDS:
        if command == "lobe":
            continue  # lobe plots the NumPy lighting function; it runs no GLSL
        sub = next(a for a in build_parser(command)._actions if a.dest == "command").choices[command]
        if command == "study":
            sub = next(a for a in sub._actions if a.dest == "study").choices["error-vs-time"]
        helps[command] = " ".join(sub.format_help().split())
        assert "--shaders DIR" in helps[command] and f"${ENV}" in helps[command], command
    assert "which stage to print (default: fragment)" in helps["shader"]
