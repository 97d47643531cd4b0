"""Scene validation in-process: every key and value checked, messages that name
file, line, key, the value as written and what was expected; scene files are data; mesh files are only
read; `#include` stays inside the shader folders. The command-line view of the same errors is
tests/test_cli_errors.py.
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

from shading_lab.errors import MeshError, SceneError, ShaderError
from shading_lab.scene import MAX_MAGNITUDE, Scene, load_scene, parse_scene
from shading_lab.scene.toml_lines import key_lines, show_value

ROOT = Path(__file__).resolve().parent.parent


def load_text(tmp_path: Path, text: str, name: str = "scene.toml") -> Scene:
    path = tmp_path / name
    path.write_text(text)
    return load_scene(path)


def error_of(tmp_path: Path, text: str) -> str:
    with pytest.raises(SceneError) as info:
        load_text(tmp_path, text)
    message = str(info.value)
    assert "\n" not in message, "a scene error is one paragraph"
    return message


# --------------------------------------------------------------------------------------------
# Lines


def test_key_lines_follow_tables_arrays_of_tables_subtables_and_dotted_keys():
    text = """\
# comment
[render]
size = [1, 2]

[[lights]]
type = "point"
[[lights]]
"type" = 'spot'
cutoff.x = 3

[[objects]]
primitive = "cube"
material = { ka = [1, 1, 1] }
[[objects]]
primitive = "plane"
[objects.material]
kd = [
  1, 2, 3,
]
shininess = 5
"""
    lines = key_lines(text)
    assert lines["render"] == 2 and lines["render.size"] == 3
    assert lines["lights[0]"] == 5 and lines["lights[0].type"] == 6
    assert lines["lights[1].type"] == 8 and lines["lights[1].cutoff.x"] == 9
    assert lines["objects[0].material"] == 13 and lines["objects[1].primitive"] == 15
    assert lines["objects[1].material"] == 16 and lines["objects[1].material.kd"] == 17
    assert lines["objects[1].material.shininess"] == 20
    assert "objects[0].material.kd" not in lines


def test_key_lines_skip_multiline_strings_and_never_fail_on_nonsense():
    text = 'name = """\n[render]\nsize = 3\n"""\nmode = "x"\n'
    lines = key_lines(text)
    assert lines == {"name": 1, "mode": 5}
    for junk in ("[[[", "]]]", "[a.]\n=", "\"unterminated = 1", "[ ]\n[[ ]]", "a.b.c. = 1", "\x00=\x00"):
        key_lines(junk)


@pytest.mark.parametrize("line", [" " * 100_000 + "b", "a" + " " * 100_000, "a." * 50_000 + "=", '"x" ' * 50_000,
                                  "[" + " " * 50_000 + "]" + " " * 50_000 + "x"])
def test_finding_lines_is_fast_on_long_lines(line: str):
    """A regular expression that backtracks took 55 s on 4,000 spaces; the scanner is linear."""
    import time

    start = time.perf_counter()
    key_lines(f"[render]\n{line}\nmode = 3\n")
    assert time.perf_counter() - start < 30, "a hang guard, not a speed test: the old regex took about a minute"


def test_an_error_in_the_second_object_points_at_the_second_objects_line(tmp_path: Path):
    text = ('[[objects]]\nprimitive = "cube"\n[objects.material]\nkd = [1, 1, 1]\n'
            '[[objects]]\nprimitive = "cube"\n[objects.material]\nkd = [1, -1, 1]\n')
    message = error_of(tmp_path, text)
    assert message.startswith(f"{tmp_path / 'scene.toml'}, line 8: key 'objects[1].material.kd[1]' is -1")


def test_values_are_shown_as_toml_writes_them():
    assert show_value("a\"b") == '"a\\"b"' and show_value(True) == "true" and show_value(-0.5) == "-0.5"
    assert show_value([1, 2.5, "x"]) == '[1, 2.5, "x"]' and show_value(float("inf")) == "inf"
    assert show_value({"a": 1}) == "a table { a = 1 }" and show_value(10**5000).startswith("an integer of about 5001")
    assert len(show_value(list(range(1000)))) <= 80 and show_value([[[[[1]]]]]) == "[[[[...]]]]"


# --------------------------------------------------------------------------------------------
# Keys


@pytest.mark.parametrize("text, expected", [
    ("[rendr]\nsize = [1, 1]\n", "key 'rendr' = a table { size = [1, 1] } is not a key of a scene file "
                                 "(its tables are [render], [camera], [ambient], [[lights]] and [[objects]]) "
                                 "(did you mean 'render'?)"),
    ("[camera]\nfov = 40\n", "key 'camera.fov' = 40 is not a key of [camera] (did you mean 'fov_y'?)"),
    ("[[lights]]\ntype = 'spot'\ncuttoff = 3\n", "key 'lights[0].cuttoff' = 3 is not a key of a spot light "
                                                 "(did you mean 'cutoff'?)"),
    ("[[lights]]\ntype = 'point'\ncutoff = 3\n", "is not a key of a point light (only spot lights have it)"),
    ("[[objects]]\nprimitive = 'cube'\nsubdivisions = 2\n",
     "key 'objects[0].subdivisions' = 2 is not a key of an object with primitive = \"cube\" "
     "(it is a parameter of icosphere, plane, teapot)"),
    ("[[objects]]\nmesh = 'm.obj'\nradius = 2\n", "is not a key of an object with mesh = \"...\" (it is a "
                                                  "parameter of the primitives icosphere, uv_sphere)"),
    ("[ambient]\ncolour = [1, 1, 1]\n", "key 'ambient.colour' = [1, 1, 1] is not a key of [ambient] "
                                        "(did you mean 'color'?)"),
    ("[render]\nka = [1, 1, 1]\n", "('ka' belongs in [objects.material])"),
])
def test_unknown_keys_suggest_the_right_one(tmp_path: Path, text: str, expected: str):
    (tmp_path / "m.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    message = error_of(tmp_path, text)
    assert expected in message, message
    assert ", line " in message


# --------------------------------------------------------------------------------------------
# Types and ranges not covered by the command-line rows


@pytest.mark.parametrize("text, expected", [
    ("[render]\ngamma = 0\n", "key 'render.gamma' is 0, but a number greater than 0 was expected"),
    ("[render]\ngamma = 1e-20\n", "a number of at least 1e-15 was expected"),
    ("[render]\nterms = 'diffuse'\n", "a list of terms from 'ambient', 'diffuse', 'specular'"),
    ("[render]\nterms = ['ambiant']\n", "key 'render.terms[0]' is \"ambiant\"", ),
    ("[render]\ntwo_sided = 1\n", "key 'render.two_sided' is 1, but true or false was expected"),
    ("[render]\ncull = 'front'\n", "one of 'auto', 'back', 'none' was expected"),
    ("[render]\nsize = [32.0, 24]\n", "key 'render.size[0]' is 32.0, but an integer from 1 to 16384"),
    ("[render]\nsize = [true, 24]\n", "key 'render.size[0]' is true"),
    ("[render]\nbackground = '#ffffff'\n", "three numbers [r, g, b], each 0 or more, were expected"),
    ("render = 3\n", "key 'render' is 3, but a table written [render] was expected"),
    ("[[render]]\nsize = [1, 1]\n", "key 'render' is [{ size = [1, 1] }], but a table written [render]"),
    ("lights = 3\n", "an array of tables, each written [[lights]], was expected"),
    ("[[lights]]\ntype = 'spot'\ncutoff = 91\n", "a cone half-angle in degrees from 0 to 90 was expected"),
    ("[[lights]]\ntype = 'spot'\nexponent = -1\n", "key 'lights[0].exponent' is -1, but a number of 0 or more"),
    ("[[lights]]\ntype = 'spot'\ndirection = [0, 0, 0]\n", "a non-zero direction was expected"),
    ("[[lights]]\ntype = 'point'\nattenuation = [0, 0, 0]\n", "not all 0"),
    ("[[lights]]\ntype = 'point'\nattenuation = [1, -0.1, 0]\n", "each 0 or more"),
    ("[[lights]]\ntype = 'laser'\n", "one of 'directional', 'point', 'spot' was expected"),
    ("[[lights]]\ntype = 'point'\ncolor = [1, 1]\n", "key 'lights[0].color' is [1, 1], but three numbers"),
    ("[[objects]]\nprimitive = 'cube'\nscale = 0\n", "scale factors other than 0 were expected"),
    ("[[objects]]\nprimitive = 'cube'\nscale = [1, 1e-20, 1]\n", "scale factors other than 0"),
    ("[[objects]]\nprimitive = 'cube'\nscale = 'big'\n", "a number or three numbers [sx, sy, sz]"),
    ("[[objects]]\nprimitive = 'torus'\nminor_radius = 2\n", "a tube radius smaller than major_radius (1)"),
    ("[[objects]]\nprimitive = 'icosphere'\nsubdivisions = 9\n", "an integer from 0 to 8 was expected"),
    ("[[objects]]\nprimitive = 'uv_sphere'\nsegments = 2\n", "an integer from 3 to 4096"),
    ("[[objects]]\nprimitive = 'plane'\nsize = [1, 2, 3]\n", "a side length or [width, depth] was expected"),
    ("[[objects]]\nprimitive = 'plane'\nsize = [1, -2]\n", "key 'objects[0].size[1]' is -2"),
    ("[[objects]]\nprimitive = 'cube'\nnormals = 'smooth'\n", "'face', 'average', 'area', 'angle', 'file'"),
    ("[[objects]]\nprimitive = 'cube'\nname = 3\n", "key 'objects[0].name' is 3, but a string was expected"),
    ("[[objects]]\nprimitive = 'cube'\nmaterial = 3\n", "a table written [objects.material] was expected"),
    ("[[objects]]\nprimitive = 'cube'\nrotate = [0, 0]\n", "three angles in degrees [x, y, z] were expected"),
    ("[[objects]]\nprimitive = 'sphere'\n", "(did you mean 'uv_sphere'?)"),
    ("[[objects]]\nname = 'x'\n", "needs exactly one of mesh = \"path\" or primitive = \"name\""),
    ('[[objects]]\nmesh = "a\\u0000.obj"\n', "a path to a mesh file (.obj, .stl, .ply, .off, .glb)"),
    ("[[objects]]\nmesh = ''\n", "a path to a mesh file"),
    ("[[objects]]\nmesh = 3\n", "key 'objects[0].mesh' is 3"),
    ("[camera]\nfov_y = 1000000000000000000000000000000000000000000\n", "magnitude at most 1e+15"),
    ("[camera]\nposition = [1e16, 0, 0]\n", "key 'camera.position[0]' is 1e16, but a number of magnitude"),
    ("[camera]\nposition = [0, 1, 4]\nup = [0, 0, 0]\n", "an up vector that is not zero"),
    ("[camera]\nnear = 500\n", "key 'camera.near' is 500, but the far plane (100) must lie beyond the near plane"),
    ("[camera]\ndate = 1979-05-27\n", "key 'camera.date' = 1979-05-27 is not a key of [camera]"),
])
def test_bad_values_name_key_value_and_expectation(tmp_path: Path, text: str, expected: str):
    message = error_of(tmp_path, text)
    assert expected in message, message
    assert message.startswith(str(tmp_path / "scene.toml"))


def test_tiny_numbers_are_read_as_zero_and_squares_cannot_underflow(tmp_path: Path):
    scene = load_text(tmp_path, "[camera]\nup = [1e-40, 1, 0]\n[[objects]]\nprimitive = 'cube'\n"
                                "translate = [1e-31, 2e-30, 0]\n")
    assert scene.camera.up == (0.0, 1.0, 0.0)
    assert scene.objects[0].translate == (0.0, 2e-30, 0.0)


def test_largest_allowed_numbers_give_finite_matrices(tmp_path: Path):
    from shading_lab.draw_list import prepare

    big = f"{MAX_MAGNITUDE:.0e}"
    scene = load_text(tmp_path, f"[camera]\nposition = [{big}, 0, {big}]\nfar = {big}\nnear = 1e9\n"
                                f"[[lights]]\ntype = 'spot'\nposition = [0, {big}, 0]\nexponent = {big}\n"
                                f"attenuation = [{big}, {big}, {big}]\n[[objects]]\nprimitive = 'cube'\n"
                                f"scale = [{big}, 1e-15, 1]\n[objects.material]\nshininess = {big}\n")
    draw_list = prepare(scene, size=(4, 4))
    assert np.isfinite(draw_list.projection).all() and np.isfinite(draw_list.items[0].normal_matrix).all()


def test_parse_scene_refuses_what_is_not_a_table():
    with pytest.raises(SceneError, match="a scene is a TOML document"):
        parse_scene([1, 2], Path("x.toml"))  # type: ignore[arg-type]
    with pytest.raises(SceneError, match="key '3' = 4 is not a key of a scene file"):
        parse_scene({3: 4}, Path("x.toml"))  # type: ignore[dict-item]


def test_scene_file_problems(tmp_path: Path):
    with pytest.raises(SceneError, match="is a folder"):
        load_scene(tmp_path)
    bad = tmp_path / "bom.toml"
    bad.write_bytes(b"\xff\xfe[render]\n")
    with pytest.raises(SceneError, match="line 1: is not UTF-8 text"):
        load_scene(bad)


# --------------------------------------------------------------------------------------------
# Warnings go to stderr, and the scene still loads


def test_warnings_are_scene_warnings_and_the_scene_loads(tmp_path: Path, capsys):
    """The library prints nothing: doubtful values are SceneWarnings naming file, line and key."""
    from shading_lab.errors import SceneWarning

    with pytest.warns(SceneWarning) as record:
        scene = load_text(tmp_path, "[render]\nbackground = [1.5, 0, 0]\n[[objects]]\nprimitive = 'cube'\n"
                                    "[objects.material]\nks = [2, 0, 0]\n")
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == "" and scene.render.background == (1.5, 0.0, 0.0)
    messages = [str(w.message) for w in record]
    assert any(m.endswith("line 2: key 'render.background': components above 1 are clamped to 1 in the PNG.")
               for m in messages)
    assert any("line 6: key 'objects[0].material.ks': a coefficient above 1" in m for m in messages)


# --------------------------------------------------------------------------------------------
# Mesh files named by a scene


OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"


def test_mesh_paths_are_relative_to_the_scene_file_and_checked_at_load(tmp_path: Path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "tri.obj").write_text(OBJ)
    scene = load_text(tmp_path, "[[objects]]\nmesh = 'meshes/tri.obj'\n", "scene.toml")
    assert scene.objects[0].mesh == (tmp_path / "meshes" / "tri.obj").resolve()
    assert scene.objects[0].origin == f"{tmp_path / 'scene.toml'}, line 2: key 'objects[0].mesh' = \"meshes/tri.obj\""
    message = error_of(tmp_path, "[[objects]]\nmesh = 'meshes'\n")
    assert "key 'objects[0].mesh' is \"meshes\", but a mesh file ending in" in message
    (tmp_path / "dir.obj").mkdir()
    assert f"{(tmp_path / 'dir.obj')} is a folder" in error_of(tmp_path, "[[objects]]\nmesh = 'dir.obj'\n")


def test_errors_found_while_reading_a_mesh_name_the_scene_line(tmp_path: Path):
    from shading_lab.draw_list import prepare

    (tmp_path / "bad.stl").write_bytes(b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0\nendloop\n")
    scene = load_text(tmp_path, "[render]\nsize = [8, 8]\n\n[[objects]]\nmesh = 'bad.stl'\n")
    with pytest.raises(MeshError) as info:
        prepare(scene)
    assert str(info.value).startswith(f"{tmp_path / 'scene.toml'}, line 5: key 'objects[0].mesh' = \"bad.stl\": ")


# --------------------------------------------------------------------------------------------
# Security


def test_scene_files_are_data_nothing_in_them_is_evaluated(tmp_path: Path):
    sentinel = tmp_path / "pwned"
    payloads = [f"__import__('os').system('touch {sentinel}')", f"$(touch {sentinel})", f"`touch {sentinel}`",
                "{{7*7}}", "${HOME}"]
    for payload in payloads:
        quoted = payload.replace("\\", "\\\\").replace('"', '\\"')
        scene = load_text(tmp_path, f'[[objects]]\nprimitive = "cube"\nname = "{quoted}"\n')
        assert scene.objects[0].name == payload
        for key in ("mode", "cull"):
            message = error_of(tmp_path, f'[render]\n{key} = "{quoted}"\n')
            assert "was expected" in message
        error_of(tmp_path, f'[[objects]]\nmesh = "{quoted}.obj"\n')
    assert not sentinel.exists()
    source = "".join(p.read_text() for p in (ROOT / "shading_lab" / "scene").glob("*.py"))
    for call in ("eval(", "exec(", "pickle", "subprocess", "os.system", "__import__"):
        assert call not in source, f"scene.py mentions {call}"


def test_mesh_and_scene_files_are_only_ever_opened_for_reading(tmp_path: Path):
    """An audit hook sees every open(): those of the scene and mesh files are all read-only."""
    from shading_lab.draw_list import prepare
    from shading_lab.meshes import clear_mesh_cache

    for ext, data in (("obj", OBJ), ("ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                            "property float y\nproperty float z\nelement face 1\n"
                                            "property list uchar int vertex_indices\nend_header\n"
                                            "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")):
        (tmp_path / f"m.{ext}").write_text(data)
    opened: list[tuple[str, object, object]] = []
    watched = {str(tmp_path / "scene.toml"), str((tmp_path / "m.obj").resolve()), str((tmp_path / "m.ply").resolve())}

    def hook(event: str, args: tuple) -> None:
        if event == "open" and str(args[0]) in watched:
            opened.append((str(args[0]), args[1], args[2]))

    (tmp_path / "scene.toml").write_text("[render]\nsize = [8, 8]\n[[objects]]\nmesh = 'm.obj'\n"
                                         "[[objects]]\nmesh = 'm.ply'\nnormals = 'file'\n")
    clear_mesh_cache()
    sys.addaudithook(hook)
    prepare(load_scene(tmp_path / "scene.toml"))
    watched.clear()
    names = {Path(name).name for name, _, _ in opened}
    assert names == {"scene.toml", "m.obj", "m.ply"}, opened
    for name, mode, flags in opened:
        if mode is not None:
            assert set(str(mode)) <= {"r", "b"}, (name, mode)
        else:
            assert flags & (os.O_WRONLY | os.O_RDWR | os.O_CREAT | os.O_TRUNC | os.O_APPEND) == 0, (name, flags)


@pytest.fixture
def shader_copy(tmp_path: Path) -> Path:
    folder = tmp_path / "shaders"
    shutil.copytree(ROOT / "shaders", folder)
    return folder


@pytest.mark.parametrize("include", ["../../etc/passwd", "../../../../../../../../etc/passwd", "/etc/passwd",
                                     "outside.glsl", "../outside.glsl"])
def test_includes_cannot_leave_the_shader_folder(shader_copy: Path, include: str):
    from shading_lab.features import Features
    from shading_lab.shader_source import program_sources

    (shader_copy.parent / "outside.glsl").write_text("vec3 stolen() { return vec3(1.0); }\n")
    os.symlink(shader_copy.parent / "outside.glsl", shader_copy / "outside.glsl")
    phong = shader_copy / "phong.frag"
    phong.write_text(phong.read_text().replace('#include "lighting.glsl"',
                                               f'#include "lighting.glsl"\n#include "{include}"'))
    with pytest.raises(ShaderError, match=r"phong\.frag: #include .* names no file inside the shader folders"):
        program_sources("phong", Features(num_dir=1), shader_copy)


def test_includes_inside_the_shader_folder_still_work(shader_copy: Path):
    from shading_lab.features import Features
    from shading_lab.shader_source import program_sources

    (shader_copy / "extra").mkdir()
    (shader_copy / "extra" / "helper.glsl").write_text("uniform float helper_value;\n")
    phong = shader_copy / "phong.frag"
    phong.write_text(phong.read_text().replace('#include "lighting.glsl"',
                                               '#include "lighting.glsl"\n#include "extra/helper.glsl"'))
    text = program_sources("phong", Features(num_dir=1), shader_copy)["fragment"].text
    assert "helper_value" in text


def test_light_counts_are_bounded_by_the_uniform_block_every_driver_supports(egl_renderer):
    """204 spotlights fill the 16 KiB block GL 3.3 guarantees (and compile); 205 are a scene error, not a link error."""
    spot = {"type": "spot", "position": [0, 0, 2], "direction": [0, 0, -1], "cutoff": 30}
    ok = parse_scene({"render": {"size": [16, 16]}, "lights": [spot] * 204, "objects": [{"primitive": "cube"}]},
                     Path("many.toml"))
    assert np.isfinite(egl_renderer.render(ok)).all()
    with pytest.raises(SceneError, match="205 lights .*at most 16384 bytes"):
        parse_scene({"lights": [spot] * 205, "objects": [{"primitive": "cube"}]}, Path("many.toml"))
