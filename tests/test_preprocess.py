"""The lab's preprocessing against the driver's rules: what it resolves, what it leaves to the compiler, what it refuses.

Each program is checked against its files independently of the code under test: following the `#line`
markers as the compiler does, every line of the composed text must be the line of the file it claims to be.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from shading_lab.errors import ShaderError
from shading_lab.features import Features
from shading_lab.shader_source import LINE_BASE, compose

VERSION = "#version 330 core\n"


def _write(folder: Path, files: dict[str, str]) -> None:
    for name, text in files.items():
        (folder / name).write_text(text, encoding="utf-8")


def _compose(folder: Path, files: dict[str, str], defines: dict[str, int] | None = None,
             main: str = "a.frag") -> tuple[str, tuple[Path, ...]]:
    _write(folder, files)
    return compose(folder / main, defines or {}, (folder,))


def numbered_lines(text: str, files: tuple[Path, ...]) -> list[tuple[Path, int, str]]:
    """(file, line, text) of every composed line after the first `#line`, numbered as the compiler numbers them;
    asserts that each is that file's line."""
    out, number, started = [], 0, False
    sources = {p: p.read_text(encoding="utf-8").splitlines() for p in files}
    for raw in text.splitlines():
        m = re.fullmatch(r"#line (\d+) (\d+)", raw)
        if m:
            number, started = int(m.group(1)), True
            index, line = divmod(number, LINE_BASE)
            assert index == int(m.group(2))
            continue
        if started:
            index, line = divmod(number, LINE_BASE)
            assert sources[files[index]][line - 1] == raw, (files[index], line)
            out.append((files[index], line, raw))
        number += 1
    return out


def _code(text: str) -> list[str]:
    """The composed lines after #version and the lab's defines, without #line markers."""
    lines = text.splitlines()
    first = next((i for i, line in enumerate(lines) if line.startswith("#line")), len(lines))
    return [line for line in lines[first:] if not line.startswith("#line")]


# -- what the lab leaves to the compiler -----------------------------------------------------------

def test_a_users_own_define_and_ifdef_go_to_the_compiler(tmp_path: Path):
    src = VERSION + "#define MY_TINT 1\n#ifdef MY_TINT\nvec3 tint = vec3(1.0);\n#else\nvec3 tint = vec3(0.0);\n#endif\n"
    text, files = _compose(tmp_path, {"a.frag": src})
    assert _code(text) == ["#define MY_TINT 1", "#ifdef MY_TINT", "vec3 tint = vec3(1.0);", "#else",
                           "vec3 tint = vec3(0.0);", "#endif"]
    numbered_lines(text, files)


def test_a_group_with_any_user_condition_goes_whole_to_the_compiler(tmp_path: Path):
    src = VERSION + ("#if USE_SPECULAR\nfloat a;\n#elif defined(MY_X)\nfloat b;\n#else\nfloat c;\n#endif\n"
                     "#if defined(MY_X) && NUM_DIR_LIGHTS > 0\nfloat d;\n#endif\n"
                     "#if NUM_DIR_LIGHTS + NUM_POINT_LIGHTS > 0\nfloat e;\n#endif\n")
    text, files = _compose(tmp_path, {"a.frag": src}, {"NUM_DIR_LIGHTS": 1})
    assert _code(text) == src.splitlines()[1:]
    numbered_lines(text, files)


def test_lab_groups_nested_in_a_compiler_group_are_still_resolved(tmp_path: Path):
    src = VERSION + "#ifdef MY_X\n#ifdef USE_SPECULAR\nfloat spec;\n#else\nfloat none;\n#endif\n#endif\n"
    text, files = _compose(tmp_path, {"a.frag": src}, {"USE_SPECULAR": 1})
    assert _code(text) == ["#ifdef MY_X", "float spec;", "#endif"]
    numbered_lines(text, files)


# -- comments and continuations --------------------------------------------------------------------

def test_directives_inside_block_comments_are_comment(tmp_path: Path):
    src = VERSION + "/* an old idea:\n#if NUM_SPOT_LIGHTS > 0\n#endif\n#else\n*/\nfloat kept;\n/* #endif */ float also;\n"
    text, files = _compose(tmp_path, {"a.frag": src})
    assert "float kept;" in text and "float also;" in text
    assert "#if NUM_SPOT_LIGHTS > 0" in text  # as part of the comment, printed as written
    numbered_lines(text, files)


def test_a_directive_spread_over_lines_by_a_comment_or_backslash_is_one_directive(tmp_path: Path):
    src = VERSION + ("#if NUM_DIR_LIGHTS > 0 /* lights\n  */ && defined(USE_SPECULAR)\nfloat one;\n#endif\n"
                     "#if NUM_DIR_LIGHTS > 0 \\\n  && defined(USE_SPECULAR)\nfloat two;\n#endif\n")
    on, files = _compose(tmp_path, {"a.frag": src}, {"NUM_DIR_LIGHTS": 1, "USE_SPECULAR": 1})
    off, _ = _compose(tmp_path, {"a.frag": src}, {"NUM_DIR_LIGHTS": 1})
    assert _code(on) == ["float one;", "float two;"] and _code(off) == []
    numbered_lines(on, files)


def test_an_unterminated_block_comment_is_an_error(tmp_path: Path):
    with pytest.raises(ShaderError, match=r"a\.frag:3: this /\* comment is never closed"):
        _compose(tmp_path, {"a.frag": VERSION + "float a;\n/* begin\n#ifdef USE_SPECULAR\nfloat b;\n#endif\n"})


# -- malformed directives --------------------------------------------------------------------------

@pytest.mark.parametrize("body, line, message", [
    ("float a;\n#else\n", 3, "#else without an #if"),
    ("float a;\n#endif\n", 3, "#endif without an #if"),
    ("#elif NUM_DIR_LIGHTS > 0\n", 2, "#elif without an #if"),
    ("float a;\n#ifdef USE_SPECULAR\nfloat b;\n", 3, "#ifdef is never closed"),
    ("#if NUM_DIR_LIGHTS > 0\n#ifdef MY_X\n#endif\n", 2, "#if is never closed"),
    ("#ifdef MY_X\n#else\n#elif NUM_DIR_LIGHTS > 0\n#endif\n", 4, "#elif after the #else of line 3"),
    ("#if NUM_DIR_LIGHTS\n#else\n#else\n#endif\n", 4, "#else after the #else of line 3"),
    ("#if NUM_DIR_LIGHTS > 0 &&\n#endif\n", 2, "the condition cannot be read"),
    ("#if (USE_SPECULAR\n#endif\n", 2, "the condition cannot be read"),
    ("#if\n#endif\n", 2, "the condition cannot be read"),
    ("#if USE_SPECULAR @ 1\n#endif\n", 2, "the condition cannot be read"),
    ("#ifdef\n#endif\n", 2, "#ifdef needs exactly one macro name"),
    ("#ifdef USE_SPECULAR USE_BLINN\n#endif\n", 2, "#ifdef needs exactly one macro name"),
    ("#ifdef MY_X\n#endif junk\n", 3, "#endif takes nothing after it"),
    ("#define USE_SPECULAR 1\n", 2, "USE_SPECULAR is one of the lab's feature defines"),
    ("#undef NUM_DIR_LIGHTS\n", 2, "NUM_DIR_LIGHTS is one of the lab's feature defines"),
    ("#line 7\n", 2, "#line is not allowed"),
    ('#include <blocks.glsl>\n', 2, "a file name in double quotes"),
    ("#ifdef MY_X\n#version 330 core\n#endif\n", 3, "#version inside a conditional"),
    pytest.param("#ifdef MY_X\n" * 65 + "#endif\n" * 65, 66, "nested deeper than 64 levels", id="deep-groups"),
    pytest.param("#if " + "(" * 5000 + "1" + ")" * 5000 + "\n#endif\n", 2, "nests too deeply", id="deep-parens"),
])
def test_malformed_directives_name_file_and_line(tmp_path: Path, body: str, line: int, message: str):
    with pytest.raises(ShaderError, match=rf"a\.frag:{line}: .*{re.escape(message)}"):
        _compose(tmp_path, {"a.frag": VERSION + body}, {"NUM_DIR_LIGHTS": 1})


def test_errors_in_an_included_file_name_that_file_and_its_line(tmp_path: Path):
    files = {"a.frag": VERSION + '// the stage\n#include "inc.glsl"\n', "inc.glsl": "float a;\n\n#endif\n"}
    with pytest.raises(ShaderError, match=r"inc\.glsl:3: #endif without an #if"):
        _compose(tmp_path, files)


def test_malformed_lab_conditions_are_errors_even_in_dropped_branches(tmp_path: Path):
    src = VERSION + "#ifdef USE_BLINN\n#if NUM_DIR_LIGHTS >\n#endif\n#endif\n"
    with pytest.raises(ShaderError, match=r"a\.frag:3: "):
        _compose(tmp_path, {"a.frag": src})


# -- includes inside conditionals ------------------------------------------------------------------

def test_an_include_in_a_dropped_branch_does_not_hide_a_later_one(tmp_path: Path):
    files = {"a.frag": VERSION + '#if NUM_SPOT_LIGHTS > 0\n#include "inc.glsl"\n#endif\n#include "inc.glsl"\n'
                                 "void main() { helper(); }\n",
             "inc.glsl": "void helper() {}\n"}
    text, used = _compose(tmp_path, files, {"NUM_SPOT_LIGHTS": 0})
    assert text.count("void helper() {}") == 1
    assert [p.name for p in used] == ["a.frag", "inc.glsl"]
    numbered_lines(text, used)


def test_an_include_in_a_dropped_branch_is_not_read(tmp_path: Path):
    files = {"a.frag": VERSION + '#ifdef USE_BLINN\n#include "missing.glsl"\n#endif\nvoid main() {}\n'}
    text, used = _compose(tmp_path, files)
    assert [p.name for p in used] == ["a.frag"] and "missing" not in text


def test_an_include_in_a_group_the_compiler_decides_is_refused(tmp_path: Path):
    files = {"a.frag": VERSION + '#ifdef MY_DEBUG\n#ifdef USE_SPECULAR\n#include "inc.glsl"\n#endif\n#endif\n',
             "inc.glsl": "void helper() {}\n"}
    with pytest.raises(ShaderError, match=r"a\.frag:4: #include inside '#ifdef MY_DEBUG' \(line 2\)"):
        _compose(tmp_path, files, {"USE_SPECULAR": 1})
    # in a branch the lab drops, the same include is harmless
    _compose(tmp_path, files, {})


# -- fuzzing: only ShaderError ever escapes, and every line stays where it says -------------------

_FRAGMENTS = [
    "#if NUM_DIR_LIGHTS > 0", "#ifdef USE_SPECULAR", "#ifndef USE_BLINN", "#if MY_X", "#ifdef MY_X", "#if",
    "#elif NUM_SPOT_LIGHTS", "#elif MY_X", "#elif", "#else", "#endif", "#else junk", "#define MY_X 1",
    "#define USE_SPECULAR", "#undef MY_X", "/*", "*/", "/* #endif */", "// #else", "float a;", "void f() {",
    "}", "void main() { f(); }", '#include "inc.glsl"', '#include "nope.glsl"', "#include", "#if (",
    "#if defined", "#if defined(USE_GUARDS) || !(NUM_POINT_LIGHTS >= 2)", "\\", "x \\", "#line 3", "#", "  #  if 1",
    "#if 1 /* open", '"', "#if 0x", "#if 09", "#if NUM_DIR_LIGHTS + 1", "#version 330 core", "#pragma x", "\t",
]
_LINES = st.lists(st.one_of(st.sampled_from(_FRAGMENTS), st.text(alphabet="#/*\\\"(){}; \tifdeln01_AXUSE", max_size=12)),
                  max_size=14)


@pytest.fixture(scope="module")
def fuzz_dir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fuzz")


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(main=_LINES, included=_LINES, defines=st.sampled_from([{}, Features().defines(),
                                                              Features(num_dir=2, num_spot=1, blinn=True).defines()]))
def test_fuzzed_directives_raise_only_shader_errors(fuzz_dir: Path, main: list[str], included: list[str],
                                                    defines: dict[str, int]):
    files = {"a.frag": VERSION + "\n".join(main) + "\n", "inc.glsl": "\n".join(included) + "\n"}
    try:
        text, used = _compose(fuzz_dir, files, defines)
    except ShaderError as exc:
        assert str(exc).strip()
        return
    numbered_lines(text, used)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.sampled_from(["NUM_DIR_LIGHTS", "USE_SPECULAR", "defined", "MY_X", "0", "7", "0x1f", "(", ")",
                                 "!", "&&", "||", "==", "!=", "<", ">=", "+", "@", "1u", "08"]), max_size=8))
def test_fuzzed_conditions_evaluate_pass_or_raise_shader_errors(tokens: list[str]):
    from shading_lab.glsl_preprocess import lab_condition

    try:
        evaluate = lab_condition("if", " ".join(tokens), "a.frag:2")
    except ShaderError:
        return
    if evaluate is not None:
        assert evaluate({"NUM_DIR_LIGHTS": 1}) in (True, False)


# -- through the command line: exit 2, one paragraph naming file:line, no traceback ---------------

_WRAPPER = ("import sys, pathlib, shading_lab.paths as paths\n"
            "paths.SHADER_DIR = pathlib.Path(sys.argv[1])\n"
            "from shading_lab.cli import main\n"
            "sys.exit(main(sys.argv[2:]))\n")


def test_a_malformed_directive_in_an_edited_shader_is_exit_2_naming_file_and_line(tmp_path: Path):
    import shutil
    import subprocess
    import sys

    root = Path(__file__).resolve().parent.parent
    shaders = tmp_path / "shaders"
    shutil.copytree(root / "shaders", shaders)
    lighting = shaders / "lighting.glsl"
    text = lighting.read_text()
    assert text.count("vec3 ambient_term() {") == 1
    lighting.write_text(text.replace("vec3 ambient_term() {", "#else\nvec3 ambient_term() {"))
    line = lighting.read_text().splitlines().index("vec3 ambient_term() {")  # the #else just above, 1-based
    scene = tmp_path / "scene.toml"
    scene.write_text('[[lights]]\ntype = "directional"\ndirection = [0.0, 0.0, -1.0]\n\n'
                     '[[objects]]\nprimitive = "cube"\n')
    result = subprocess.run([sys.executable, "-c", _WRAPPER, str(shaders), "shader", str(scene), "--mode", "phong"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2, result.stderr
    assert f"shaders/lighting.glsl:{line}: #else without an #if" in result.stderr
    assert "Traceback" not in result.stderr and result.stdout == ""
