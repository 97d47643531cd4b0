"""GLSL composition without a GPU: includes, defines, dead-code removal, and compiler-log mapping."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from shading_lab.errors import ShaderError
from shading_lab.features import Features
from shading_lab.glsl_preprocess import lab_condition
from shading_lab.modes import names as mode_names
from shading_lab.shader_source import LINE_BASE, StageSource, compose, program_sources
from support.scenes import make_scene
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
    d = {"NUM_DIR_LIGHTS": 2, "NUM_POINT_LIGHTS": 0, "USE_GUARDS": 1}

    def holds(expr: str) -> bool:
        evaluate = lab_condition("if", expr, "x.glsl:1")
        assert evaluate is not None, expr
        return evaluate(d)

    assert holds("NUM_DIR_LIGHTS > 0 || NUM_POINT_LIGHTS > 0")
    assert not holds("NUM_POINT_LIGHTS > 0 && NUM_DIR_LIGHTS > 0")
    assert holds("defined(USE_GUARDS) && !defined(USE_BLINN)")
    assert holds("(NUM_DIR_LIGHTS == 2)")
    assert holds("0x2 == NUM_DIR_LIGHTS && 010 == 8")
    assert holds("NUM_POINT_LIGHTS < 1 == 1")
    assert lab_condition("if", "__import__('os')", "x.glsl:1") is None


def test_line_markers_are_exact_after_resolved_groups(tmp_path: Path):
    (tmp_path / "a.frag").write_text("#version 330 core\n#ifdef USE_BLINN\nx\n#else\ny\n#endif\nz\n")
    text, _ = compose(tmp_path / "a.frag", {}, (tmp_path,))
    assert text.splitlines() == ["#version 330 core", "#line 5 0", "y", "#line 7 0", "z"]


# -- no dead helpers, and what is printed is what compiles ------------------------------------------

FEATURE_SPREAD = [
    Features(),
    Features(num_dir=1),
    Features(num_dir=1, specular=False),
    Features(num_dir=1, diffuse=False, blinn=True),
    Features(num_dir=2, ambient=False, guards=False),
    Features(num_point=1, attenuation=True),
    Features(num_point=2, specular=False, attenuation=True, two_sided=True),
    Features(num_spot=1),
    Features(num_spot=1, specular=False, diffuse=False),
    Features(num_spot=2, attenuation=True, blinn=True, guards=False),
    Features(num_dir=1, num_point=1, num_spot=1, attenuation=True, two_sided=True),
    Features(num_dir=1, num_point=1, ambient=False, diffuse=False, specular=False),
    Features(num_point=1, diffuse=False, specular=False, attenuation=True),
    Features(num_dir=3, num_point=2, num_spot=2, blinn=True, attenuation=True, two_sided=True, guards=False),
]
_DEFINITION = re.compile(r"^[ \t]*(?:[A-Za-z_]\w*[ \t]+)+([A-Za-z_]\w*)[ \t]*\([^;{}]*\)\s*\{", re.M)


def _functions(text: str) -> dict[str, str]:
    """Every function defined in a program, name -> body, found by brace matching."""
    out = {}
    for m in _DEFINITION.finditer(text):
        depth, at = 1, m.end()
        while depth:
            depth += {"{": 1, "}": -1}.get(text[at], 0)
            at += 1
        out[m.group(1)] = text[m.end():at]
    return out


def _reachable(text: str) -> set[str]:
    bodies = _functions(text)
    seen, todo = set(), ["main"]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        todo.extend(other for other in bodies if re.search(rf"\b{other}\s*\(", bodies[name]))
    return seen


@pytest.mark.parametrize("mode", mode_names())
def test_every_function_printed_is_called_from_main(mode: str):
    for features in FEATURE_SPREAD:
        for stage, src in program_sources(mode, features).items():
            defined = set(_functions(src.text))
            assert "main" in defined
            assert defined <= _reachable(src.text), (mode, stage, features, defined - _reachable(src.text))


def test_a_scene_without_specular_prints_no_pow_helper():
    scene = make_scene({"lights": [{"type": "directional"}],
                        "objects": [{"primitive": "cube", "material": {"ks": [0, 0, 0]}}]})
    for mode in ("flat", "gouraud", "phong"):
        text = _all_text(mode, features_of(scene))
        assert "safe_pow" not in text and "FLOAT32_MIN_NORMAL" not in text, mode
        assert "safe_normalize" in text and "direct_term" in text
    ambient = _all_text("ambient", features_of(scene))
    for name in ("shade(", "direct_term", "safe_normalize", "safe_pow", "MIN_LENGTH_SQUARED"):
        assert name not in ambient


@pytest.mark.parametrize("mode", mode_names())
def test_every_printed_line_is_the_line_its_number_names(mode: str):
    from tests.test_preprocess import numbered_lines

    for features in FEATURE_SPREAD:
        for src in program_sources(mode, features).values():
            assert len(numbered_lines(src.text, src.files)) > 3


def test_programs_for_every_mode_and_a_spread_of_features_compile(egl_renderer):
    from shading_lab.gpu.programs import compile_program

    egl_renderer.make_current()
    for mode in mode_names():
        for features in FEATURE_SPREAD:
            compile_program(egl_renderer.ctx, program_sources(mode, features)).release()


def test_unused_functions_go_with_their_comment_but_indirect_uses_keep_them(tmp_path: Path):
    (tmp_path / "a.frag").write_text(VERSION_AND_HELPERS)
    text, _ = compose(tmp_path / "a.frag", {}, (tmp_path,))
    for gone in ("unused", "Nobody calls", "UNUSED_CONSTANT", "chain_a", "chain_b", "CHAIN_CONSTANT", "never_called"):
        assert gone not in text, gone
    for kept in ("float in_user_group()", "float by_macro_f()", "const float KEPT", "float callee_of_unnamed()"):
        assert kept in text, kept
    with_specular, _ = compose(tmp_path / "a.frag", {"USE_SPECULAR": 1}, (tmp_path,))
    for kept in ("float chain_a()", "float chain_b()", "CHAIN_CONSTANT"):
        assert kept in with_specular, kept


VERSION_AND_HELPERS = """#version 330 core
// Nobody calls this one.
float unused() { return 1.0; }
const float UNUSED_CONSTANT = 2.0;
const float KEPT = 3.0;
const float CHAIN_CONSTANT = 4.0;
float in_user_group() { return KEPT; }
float by_macro_f() { return 1.0; }
#define by_macro by_macro_f()
#ifdef MY_FLAG
float flagged = in_user_group();
#endif
float chain_b() { return CHAIN_CONSTANT; }
float chain_a() { return chain_b(); }
float callee_of_unnamed() { return 1.0; }
float never_called() { return callee_of_unnamed(); }
void main() {
    float x = by_macro;
#ifdef USE_SPECULAR
    x += chain_a();
#endif
}
"""
