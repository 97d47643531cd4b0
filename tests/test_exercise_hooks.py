"""Exercise hooks (shading_lab.exercises.hooks, docs/exercises.md "Shader composition"): the shipped shaders mark
the pieces a harness replaces; composing fills them with the harness's `NAME.hook.glsl` and keeps every line
number, so compiler messages name the shipped file's line, the hook file's or the student's."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from shading_lab.errors import ExerciseError, ShaderError
from shading_lab.exercises import load_exercise
from shading_lab.exercises.compose import compose, read_submission, solution
from shading_lab.exercises.hooks import HookError, fill, find_hooks
from shading_lab.paths import SHADER_DIR

ROOT = Path(__file__).resolve().parent.parent
EXERCISES = ROOT / "exercises"
TEXT = """a
// exercise-hook: here
b
    // exercise-hook: piece begin
#ifdef X
c
#endif
    // exercise-hook: piece end
d"""


def test_points_and_regions_are_found_and_filled_keeping_the_line_numbers():
    hooks = find_hooks(TEXT, "t.glsl")
    assert {n: (h.first, h.last) for n, h in hooks.items()} == {"here": (1, 1), "piece": (3, 7)}
    out = fill(TEXT, hooks, {"here", "piece"}).split("\n")
    assert out == ["a", '#include "here.hook.glsl"', "b", '#include "piece.hook.glsl"', "", "", "", "", "d"]
    assert fill(TEXT, hooks, {"here"}).split("\n")[3:] == TEXT.split("\n")[3:]


@pytest.mark.parametrize("text,message", [
    ("// exercise-hook: Bad Name", "t.glsl:1: '// exercise-hook: Bad Name' is not a hook marker"),
    ("// exercise-hook: x begin\nq\n// exercise-hook: y end", "t.glsl:3: the hook 'x' begun on line 1 is not ended"),
    ("// exercise-hook: x end", "t.glsl:1: '// exercise-hook: x end' without its begin marker"),
    ("// exercise-hook: x begin\nq", "t.glsl:1: the hook 'x' is never ended"),
    ("// exercise-hook: x\n// exercise-hook: x", "t.glsl:2: the hook 'x' is marked twice (first on line 1)"),
    ("#ifdef A\n// exercise-hook: x begin\n#endif\n// exercise-hook: x end", "t.glsl:3: this #endif closes a group"),
    ("// exercise-hook: x begin\n#ifdef A\n// exercise-hook: x end\n#endif", "t.glsl:3: the hook 'x' ends inside"),
])
def test_a_marker_that_cannot_be_read_is_named_with_its_line(text, message):
    with pytest.raises(HookError, match="^" + message.replace("(", r"\(").replace(")", r"\)")):
        find_hooks(text, "t.glsl")


def test_every_shipped_marker_reads_and_every_harness_hook_is_marked():
    marked = {}
    for path in sorted(SHADER_DIR.iterdir()):
        for name in find_hooks(path.read_text(encoding="utf-8"), path.name):
            assert name not in marked, f"{name} in {marked.get(name)} and {path.name}"
            marked[name] = path.name
    filled = {p.name[:-len(".hook.glsl")] for p in EXERCISES.glob("*/harness/*.hook.glsl")}
    assert filled <= set(marked) and len(filled) >= 10


def test_the_composed_file_is_the_shipped_file_line_for_line_outside_its_hooks():
    """Exercise 04 fills a point and two regions of lighting.glsl: every other line stands at its shipped number."""
    exercise = load_exercise(EXERCISES / "04-attenuation-spot")
    shipped = (SHADER_DIR / "lighting.glsl").read_text().split("\n")
    composed = solution(exercise).files["lighting.glsl"].decode().split("\n")
    hooks = find_hooks("\n".join(shipped), "lighting.glsl")
    inside = {i for n in ("lighting-includes", "attenuation", "spot") for i in range(hooks[n].first, hooks[n].last + 1)}
    assert len(composed) == len(shipped)
    assert [composed[i] for i in range(len(shipped)) if i not in inside] == \
        [shipped[i] for i in range(len(shipped)) if i not in inside]
    assert composed[hooks["spot"].first] == '#include "spot.hook.glsl"'


def _full_copy(tmp_path: Path, exercise, edit=None) -> Path:
    folder = tmp_path / "copy"
    shutil.copytree(SHADER_DIR, folder)
    for f in exercise.files:
        shutil.copy(exercise.solution / f.path, folder / f.path)
    if edit:
        path = folder / "lighting.glsl"
        path.write_text(edit(path.read_text()))
    return folder


def test_a_full_copy_of_shaders_is_filled_where_it_marks_the_hooks_and_replaced_where_it_does_not(tmp_path):
    exercise = load_exercise(EXERCISES / "02-phong-specular")
    shipped_filled = solution(exercise).files["lighting.glsl"]
    marked = _full_copy(tmp_path / "a", exercise, lambda t: t.replace("// normalize(x) is", "// (edited) normalize(x) is"))
    files = compose(exercise, *read_submission(exercise, marked)).files
    assert b"(edited) normalize(x) is" in files["lighting.glsl"] and b'#include "specular.hook.glsl"' in files["lighting.glsl"]
    unmarked = _full_copy(tmp_path / "b", exercise, lambda t: "\n".join(
        line for line in t.split("\n") if "exercise-hook" not in line or "lighting-includes" in line))
    assert compose(exercise, *read_submission(exercise, unmarked)).files["lighting.glsl"] == shipped_filled


def test_a_shader_folder_without_the_markers_is_refused_naming_the_hook(tmp_path):
    exercise = load_exercise(EXERCISES / "01-ambient-diffuse")
    old = tmp_path / "old"
    shutil.copytree(SHADER_DIR, old)
    (old / "lighting.glsl").write_text((old / "lighting.glsl").read_text().replace("// exercise-hook: ambient", "//"))
    with pytest.raises(ExerciseError, match=r"harness/ambient\.hook\.glsl: fills the hook 'ambient', which no shader"):
        solution(exercise, shaders=old)


def test_compiler_messages_name_the_hook_file_and_the_shipped_line(tmp_path):
    """Exercise 02 refuses a Blinn-Phong scene with an #error in its hook file: the message names that file and
    line; an error planted below the hooks of the composed lighting.glsl names its shipped line."""
    from shading_lab.draw_list import prepare
    from shading_lab.gpu.renderer import Renderer
    from shading_lab.scene import load_scene

    exercise = load_exercise(EXERCISES / "02-phong-specular")
    scene = load_scene(exercise.checks[0].scene_path)
    folder = solution(exercise).write(tmp_path / "composed")
    with Renderer(backend="egl", shader_dir=folder) as renderer:
        with pytest.raises(ShaderError, match=r"specular\.hook\.glsl:2\b(.|\n)*exercise 02 is Phong's specular term"):
            renderer.draw(prepare(scene.with_render(specular="blinn"), mode="phong", size=(16, 12)))
    lighting = folder / "lighting.glsl"
    lines = lighting.read_text().split("\n")
    line = max(i for i, text in enumerate(lines) if text == "    return color;") + 1
    assert (SHADER_DIR / "lighting.glsl").read_text().split("\n")[line - 1] == "    return color;"
    lines[line - 1] = "    return colour;"
    lighting.write_text("\n".join(lines))
    with Renderer(backend="egl", shader_dir=folder) as renderer:
        with pytest.raises(ShaderError, match=rf"lighting\.glsl:{line}\b"):
            renderer.draw(prepare(scene, mode="phong", size=(16, 12)))
