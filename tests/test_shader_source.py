"""GLSL composition without a GPU: includes, defines, dead-code removal, and compiler-log mapping."""

from __future__ import annotations

from pathlib import Path

import pytest

from shading_lab.errors import ShaderError
from shading_lab.features import Features
from shading_lab.modes import names as mode_names
from shading_lab.shader_source import (LINE_BASE, StageSource, _eval_condition, compose,
                                       program_sources, strip_inactive)
from tests.conftest import make_scene
from shading_lab.features import features_of


def _all_text(mode: str, features: Features) -> str:
    return "\n".join(s.text for s in program_sources(mode, features).values())


def test_directional_only_scene_compiles_no_point_or_spot_code():
    scene = make_scene({"lights": [{"type": "directional"}], "objects": [{"primitive": "cube"}]})
    for mode in mode_names():
        text = _all_text(mode, features_of(scene))
        for word in ("SpotLight", "spot_lights", "PointLight", "point_lights", "attenuation(", "cone"):
            assert word not in text, (mode, word)
    assert "dir_lights[NUM_DIR_LIGHTS]" in _all_text("phong", features_of(scene))


def test_zero_ks_scene_compiles_no_specular_code():
    scene = make_scene({"lights": [{"type": "point", "position": [0, 2, 0]}],
                        "objects": [{"primitive": "cube", "material": {"ks": [0, 0, 0]}}]})
    for mode in mode_names():
        text = _all_text(mode, features_of(scene))
        assert "safe_pow(s," not in text and "material_ks.rgb *" not in text, mode
    with_ks = make_scene({"lights": [{"type": "point", "position": [0, 2, 0]}], "objects": [{"primitive": "cube"}]})
    assert "material_ks.rgb *" in _all_text("phong", features_of(with_ks))


def test_blinn_and_phong_variants_differ_only_where_they_should():
    base = Features(num_dir=1)
    phong = program_sources("phong", base)["fragment"].text
    blinn = program_sources("phong", Features(num_dir=1, blinn=True))["fragment"].text
    assert "2.0 * n_dot_l * N - L" in phong and "safe_normalize(L + V)" not in phong
    assert "safe_normalize(L + V)" in blinn and "2.0 * n_dot_l * N - L" not in blinn


def test_defines_follow_version_and_lighting_is_included_once():
    src = program_sources("flat", Features(num_dir=2, num_spot=1))
    for stage in src.values():
        lines = stage.text.splitlines()
        assert lines[0] == "#version 330 core"
    geom = src["geometry"].text
    assert "#define NUM_DIR_LIGHTS 2" in geom and "#define NUM_SPOT_LIGHTS 1" in geom
    assert geom.count("vec3 shade(vec3 P, vec3 N, vec3 V)") == 1
    assert geom.count("uniform Object") == 1


def test_unknown_define_is_an_error(tmp_path: Path):
    (tmp_path / "a.vert").write_text("#version 330 core\nvoid main() {}\n")
    with pytest.raises(ValueError, match="unknown shader feature"):
        compose(tmp_path / "a.vert", {"NUM_SPOTLIGHTS": 1}, (tmp_path,))


def test_include_cycle_and_escape_are_errors(tmp_path: Path):
    (tmp_path / "a.vert").write_text('#version 330 core\n#include "b.glsl"\n')
    (tmp_path / "b.glsl").write_text('#include "c.glsl"\n')
    (tmp_path / "c.glsl").write_text('#include "b.glsl"\n')
    with pytest.raises(ShaderError, match="cycle"):
        compose(tmp_path / "a.vert", {}, (tmp_path,))
    (tmp_path / "d.vert").write_text('#version 330 core\n#include "../../etc/passwd"\n')
    with pytest.raises(ShaderError, match="inside the shader folders"):
        compose(tmp_path / "d.vert", {}, (tmp_path,))


def test_line_markers_map_compiler_messages_to_files(tmp_path: Path):
    (tmp_path / "a.frag").write_text('#version 330 core\n// one\n#include "inc.glsl"\nvoid main() {}\n')
    (tmp_path / "inc.glsl").write_text("// first\n// second\nfloat f = broken;\n")
    text, files = compose(tmp_path / "a.frag", {}, (tmp_path,))
    src = StageSource("fragment", text, files)
    mesa = src.map_message(f"0:{1 * LINE_BASE + 3}(11): error: `broken' undeclared")
    assert mesa.startswith(f"{tmp_path / 'inc.glsl'}:3(11)")
    nvidia = src.map_message(f"1({1 * LINE_BASE + 3}) : error C1008: undefined variable")
    assert nvidia.startswith(f"{tmp_path / 'inc.glsl'}:3")


def test_condition_evaluator_is_a_parser_not_eval():
    d = {"A": 2, "B": 0, "C": 1}
    assert _eval_condition("A > 0 || B > 0", d)
    assert not _eval_condition("B > 0 && A > 0", d)
    assert _eval_condition("defined(C) && !defined(D)", d)
    assert _eval_condition("(A == 2)", d)
    with pytest.raises(ValueError):
        _eval_condition("__import__('os')", d)


def test_strip_inactive_keeps_line_numbers_exact():
    text = "#version 330 core\n#line 2 0\n#ifdef X\nx\n#else\ny\n#endif\nz\n"
    out = strip_inactive(text, {}).splitlines()
    assert out == ["#version 330 core", "#line 2 0", "#line 5 0", "y", "#line 7 0", "z"]
