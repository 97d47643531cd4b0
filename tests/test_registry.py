"""One registry of shading modes (shading_lab/modes.py): every part of the lab reads it, so a mode is one entry
plus its GLSL; and one program identity: the renderer's key and its one failure cache, which the window uses."""

from __future__ import annotations

import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from shading_lab import modes
from shading_lab.errors import LabError, ShaderError
from shading_lab.features import Features, features_of
from shading_lab.gpu.renderer import Renderer
from support.scenes import make_scene

ROOT = Path(__file__).resolve().parent.parent

NORMALS_VERT = """#version 330 core
// Debug mode: the eye-space normal as a colour.
#include "blocks.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;

out vec3 v_normal;

void main() {
    v_normal = mat3(normal_matrix) * in_normal;
    gl_Position = projection * (modelview * vec4(in_position, 1.0));
}
"""
NORMALS_FRAG = """#version 330 core
in vec3 v_normal;

layout(location = 0) out vec4 frag_color;

const float HALF = 0.5;

void main() {
    frag_color = vec4(normalize(v_normal) * HALF + HALF, 1.0);
}
"""
NORMALS = modes.Mode("normals", "normals", "5", "the eye-space normal as a colour",
                     {"vertex": "normals.vert", "fragment": "normals.frag"},
                     layout=modes.POSITION_NORMAL, lit=False, evaluated_at=None, overlay_normals="vertex")
SCENE = {"render": {"size": [96, 72], "background": [0, 0, 0]}, "camera": {"position": [0, 0, 4], "fov_y": 40},
         "lights": [{"type": "directional", "direction": [0, 0, -1]}], "objects": [{"primitive": "icosphere"}]}


def test_the_scene_loader_knows_the_registered_modes() -> None:
    from shading_lab.scene import MODES

    assert MODES == modes.names() == ("ambient", "flat", "gouraud", "phong")


def test_every_entry_names_shipped_files_and_a_reference_evaluation_point() -> None:
    from shading_lab.reference.render import EVALUATORS

    assert set(EVALUATORS) == set(modes.EVALUATION_POINTS)
    for entry in modes.REGISTRY:
        assert all((ROOT / "shaders" / f).is_file() for f in entry.stages.values()), entry.name
    assert modes.reference_names() == modes.names()
    assert modes.lit_names() == ("flat", "gouraud", "phong")
    from shading_lab.study.bare import BARE_MODES

    assert BARE_MODES == modes.names(), "the bench's baseline has a program for every mode"
    with pytest.raises(ValueError, match="unknown mode 'nope'; known: ambient, flat, gouraud, phong"):
        modes.mode("nope")
    with pytest.raises(ValueError, match="layout"):
        replace(NORMALS, layout="position+colour")


def test_an_unlit_entry_compiles_without_lights() -> None:
    from shading_lab.shader_source import program_key, program_sources

    lit = Features(num_dir=2, num_point=1, attenuation=True, blinn=True)
    unlit = Features(diffuse=False, specular=False)
    assert program_key("ambient", lit) == program_key("ambient", Features()) == ("ambient", unlit)
    assert program_key("phong", lit) == ("phong", lit)
    text = "".join(s.text for s in program_sources("ambient", lit).values())
    assert "#define NUM_DIR_LIGHTS 0" in text and "USE_DIFFUSE" not in text and "#define USE_AMBIENT 1" in text


@pytest.fixture
def normals_mode(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A fifth mode registered for this test only: one entry, and its GLSL in a copy of the shaders."""
    shaders = tmp_path / "shaders-normals"
    shutil.copytree(ROOT / "shaders", shaders)
    (shaders / "normals.vert").write_text(NORMALS_VERT)
    (shaders / "normals.frag").write_text(NORMALS_FRAG)
    monkeypatch.setattr(modes, "REGISTRY", (*modes.REGISTRY, NORMALS))
    return shaders


def test_a_new_entry_renders_from_the_cli_and_is_offered_everywhere(normals_mode: Path, tmp_path: Path,
                                                                    capsys: pytest.CaptureFixture) -> None:
    from shading_lab.cli import build_parser, main
    from shading_lab.window.panels import compare_title, panels
    from shading_lab.window.keys import action_for_key, help_text
    from shading_lab.window.state import ViewState, transitions

    scene = tmp_path / "sphere.toml"
    scene.write_text('[render]\nsize = [96, 72]\nbackground = [0, 0, 0]\n[camera]\nposition = [0, 0, 4]\n'
                     '[[lights]]\ntype = "directional"\ndirection = [0, 0, -1]\n[[objects]]\nprimitive = "icosphere"\n'
                     'subdivisions = 4\n')
    for command in ("render", "compare", "shader", "view"):
        sub = next(a for a in build_parser(command)._actions if a.dest == "command").choices[command]
        assert "normals" in next(a for a in sub._actions if a.dest == "mode").choices, command

    out = tmp_path / "normals.png"
    assert main(["render", str(scene), "--mode", "normals", "--shaders", str(normals_mode), "-o", str(out)]) == 0
    image = np.asarray(Image.open(out)).astype(int)
    # The sphere's centre faces the camera, n = (0, 0, 1) -> (0.5, 0.5, 1.0); its right edge n ≈ (1, 0, 0).
    assert np.abs(image[36, 48] - (128, 128, 255)).max() <= 3, image[36, 48]
    row = image[36]
    right = np.nonzero(row.sum(axis=1))[0].max()
    assert row[right][0] > 230 and abs(row[right][1] - 128) <= 12, row[right]

    sheet = tmp_path / "all.png"
    assert main(["render", str(scene), "--mode", "all", "--shaders", str(normals_mode), "-o", str(sheet)]) == 0
    assert Image.open(sheet).size[0] == 5 * 96 + 4 * 4
    capsys.readouterr()

    assert main(["shader", str(scene), "--mode", "normals", "--shaders", str(normals_mode)]) == 0
    assert "normalize(v_normal) * HALF + HALF" in capsys.readouterr().out

    assert main(["compare", str(scene), "--mode", "normals", "--shaders", str(normals_mode),
                 "--out", str(tmp_path / "cmp")]) == 2
    err = " ".join(capsys.readouterr().err.split())
    assert "mode 'normals' has no NumPy reference" in err and "ambient, flat, gouraud, phong" in err
    assert not (tmp_path / "cmp").exists()
    assert main(["compare", str(scene), "--mode", "all", "--shaders", str(normals_mode), "--size", "48x36",
                 "--out", str(tmp_path / "cmp-all")]) == 0, "'all' compares the modes the reference renders"
    assert sorted(p.name for p in (tmp_path / "cmp-all").iterdir()) == ["ambient", "flat", "gouraud", "phong"]

    assert action_for_key()["5"] == "mode_normals" and "normals mode: the eye-space normal" in help_text()
    assert "(ambient → flat → Gouraud → Phong → normals)" in help_text()
    assert transitions()["mode_normals"](ViewState()).mode == "normals"
    assert transitions()["next_mode"](ViewState(mode="phong")).mode == "normals"
    assert transitions()["next_mode"](ViewState(mode="normals")).mode == "ambient"
    grid = panels((300, 200), True, "phong")
    assert [m for m, _ in grid] == list(modes.names()) and compare_title() == "compare (ambient flat gouraud / phong normals)"
    assert all(0 <= x and x + w <= 300 and 0 <= y and y + h <= 200 for _, (x, y, w, h) in grid)
    assert len({(x, y) for _, (x, y, _, _) in grid}) == 5


def test_the_reference_refuses_a_mode_without_an_evaluation_point(normals_mode: Path) -> None:
    from shading_lab.reference.render import render_reference

    with pytest.raises(LabError, match="mode 'normals' has no NumPy reference"):
        render_reference(make_scene(SCENE), mode="normals")


def test_the_lab_modes_keep_their_window_keys_and_compare_grid() -> None:
    from shading_lab.window.panels import compare_title, panels
    from shading_lab.window.keys import action_for_key

    assert [action_for_key()[k] for k in "1234"] == [f"mode_{m}" for m in modes.names()]
    assert panels((200, 100), True, "phong") == [("ambient", (0, 50, 100, 50)), ("flat", (100, 50, 100, 50)),
                                                 ("gouraud", (0, 0, 100, 50)), ("phong", (100, 0, 100, 50))]
    assert compare_title() == "compare (ambient flat / gouraud phong)"


# ------------------------------------------------------------------------------------------------
# One program identity, one failure cache


def test_programs_are_shared_by_key_and_a_failure_is_remembered_until_forgotten(tmp_path: Path) -> None:
    shaders = tmp_path / "shaders"
    shutil.copytree(ROOT / "shaders", shaders)
    lighting = shaders / "lighting.glsl"
    good = lighting.read_text()
    scene = make_scene(SCENE)
    with Renderer(backend="egl", shader_dir=shaders) as renderer:
        assert renderer.program("ambient", features_of(scene)) is renderer.program("ambient", Features())
        lighting.write_text(good.replace("float n_dot_l = dot(N, L);", "float n_dot_l = dot(N, L)"))
        with pytest.raises(ShaderError, match="lighting.glsl:") as first:
            renderer.program("phong", features_of(scene))
        lighting.write_text(good)
        with pytest.raises(ShaderError) as again:
            renderer.program("phong", features_of(scene))
        assert str(again.value) == str(first.value), "answered from the failure cache, not compiled again"
        renderer.forget_failures()
        assert renderer.program("phong", features_of(scene)) is not None
        lighting.write_text("broken")
        renderer.clear_programs()
        with pytest.raises(ShaderError, match=r"lighting\.glsl:1\(1\): error"):
            renderer.program("phong", features_of(scene))


def test_the_window_keeps_no_program_keys_or_failures_of_its_own() -> None:
    """The window asks the renderer (`Renderer.program`) and keeps nothing keyed by program."""
    source = (ROOT / "shading_lab" / "window" / "app.py").read_text()
    for name in ("_broken", "ProgramKey", "mode_features", "program_key"):
        assert name not in source, name
