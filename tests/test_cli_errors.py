"""Every row of docs/errors.md, run through the real command line.

Each case writes a bad input, runs `shading-lab render` in a subprocess and checks the exit code, that
the message is one paragraph naming what docs/errors.md says it names, that no traceback is printed,
and that nothing was written: an output file that existed before is byte-for-byte untouched and no
temporary file is left beside it. Row ids (E01, ...) are the ids in docs/errors.md.

Rows about the shaders run the same `cli.main` with `shading_lab.paths.SHADER_DIR` pointed at a
broken copy of `shaders/` (set before the CLI imports anything that reads it); rows about the GL
stack set the environment variables that glcontext and `gpu/context.py` read to find their libraries
(see docs/errors.md, "How the GL rows are simulated").
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import pytest
from test_check_cli import CHECK_ROWS
from test_hostile_commands import HOSTILE_ROWS as COMMAND_ROWS
from test_hostile_files import HOSTILE_ROWS as FILE_ROWS
from test_hostile_limits import HOSTILE_ROWS as LIMIT_ROWS
from test_outputs import OUTPUT_ROWS
from test_window_projector import WINDOW_ROWS
from test_exercise_view import VIEW_ROWS

ROOT = Path(__file__).resolve().parent.parent

BASE = """\
[render]
size = [32, 24]

[camera]
position = [0.0, 0.0, 4.0]

[[lights]]
type = "directional"
direction = [0.0, 0.0, -1.0]

[[objects]]
primitive = "icosphere"
subdivisions = 1
[objects.material]
kd = [0.7, 0.7, 0.7]
"""
MESH_SCENE = BASE.replace('primitive = "icosphere"\nsubdivisions = 1', 'mesh = "model.{ext}"')
PREVIOUS = b"the previous output, which must survive\n"

WRAPPER = ("import sys, pathlib, shading_lab.paths as paths, shading_lab.scene.limits as scene\n"
           "paths.SHADER_DIR = pathlib.Path(sys.argv[1]) if sys.argv[1] != '-' else paths.SHADER_DIR\n"
           "scene.MAX_SIZE = int(sys.argv[2])\n"
           "from shading_lab.cli import main\n"
           "sys.exit(main(sys.argv[3:]))\n")


@dataclass
class Case:
    """One row: the files to write, the command's arguments and environment, and what stderr must hold."""

    expect: list[str]
    scene: str | bytes | None = BASE
    files: dict[str, bytes | str] = field(default_factory=dict)
    args: list[str] = field(default_factory=list)
    output: str = "out.png"
    env: dict[str, str] = field(default_factory=dict)
    shaders: Callable[[Path], None] | None = None
    max_size: int | None = None
    rc: int = 2
    paragraph: bool = True


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert text.count(old) == 1, f"{path.name} no longer holds {old!r}"
    path.write_text(text.replace(old, new))


def _break_compile(shaders: Path) -> None:
    _edit(shaders / "lighting.glsl", "float n_dot_l = dot(N, L);", "float n_dot_l = dot(N, L) + undefined_thing;")


def _break_link(shaders: Path) -> None:
    _edit(shaders / "phong.frag", "in vec3 v_normal;", "in vec4 v_normal;")
    _edit(shaders / "phong.frag", "safe_normalize(v_normal)", "safe_normalize(v_normal.xyz)")


def _escape_include(shaders: Path) -> None:
    target = os.path.relpath("/etc/passwd", shaders)
    _edit(shaders / "phong.frag", '#include "lighting.glsl"', f'#include "lighting.glsl"\n#include "{target}"')


def _stray_endif(shaders: Path) -> None:
    with (shaders / "phong.frag").open("a") as f:
        f.write("#endif\n")


def _line_of(path: Path, needle: str) -> int:
    return next(i for i, line in enumerate(path.read_text().splitlines(), 1) if needle in line)


CASES: dict[str, Case] = {
    # --- the scene file itself
    "E01": Case(["missing.toml", "no such scene file"], scene=None),
    "E02": Case(["scene.toml, line 2", "is not UTF-8"], scene=b'[render]\nmode = "ph\xe9ong"\n'),
    "E03": Case(["scene.toml, line 2", "is not valid TOML (Invalid value at column 8)"],
                scene="[render]\nmode = phong\n"),
    "E04": Case(["scene.toml, line 2", "nested more than 64 deep"],
                scene="[render]\nsize = " + "[" * 70 + "1" + "]" * 70 + "\n"),
    # --- keys
    "E05": Case(["scene.toml, line 3", "key 'render.sise' = [32, 24]", "is not a key of [render]",
                 "did you mean 'size'?", "the keys of [render] are: background,"],
                scene=BASE.replace("size = [32, 24]", "size = [32, 24]\nsise = [32, 24]")),
    "E06": Case(["scene.toml, line 14", "key 'objects[0].shininess' = 40",
                 "is not a key of an object with primitive = \"icosphere\"", "belongs in [objects.material]"],
                scene=BASE.replace("subdivisions = 1", "subdivisions = 1\nshininess = 40")),
    "E07": Case(["scene.toml, line 10", "key 'lights[0].position' = [1, 2, 3]", "not a key of a directional light",
                 "only point and spot lights have it"],
                scene=BASE.replace("direction = [0.0, 0.0, -1.0]",
                                   "direction = [0.0, 0.0, -1.0]\nposition = [1, 2, 3]")),
    "E08": Case(["scene.toml, line 7", "[[lights]] number 1 ('lights[0]') has no key 'type'",
                 "'directional', 'point', 'spot'"],
                scene=BASE.replace('type = "directional"\n', "")),
    "E09": Case(["scene.toml, line 11", "'objects[0]' needs exactly one of mesh", "but has both"],
                scene=BASE.replace("subdivisions = 1", 'subdivisions = 1\nmesh = "model.obj"')),
    # --- types and choices
    "E10": Case(["scene.toml, line 2", "key 'render.mode' is 3", "one of 'ambient', 'flat', 'gouraud', 'phong'"],
                scene=BASE.replace("size = [32, 24]", "mode = 3")),
    "E11": Case(["scene.toml, line 2", "key 'render.mode' is \"gourad\"", "did you mean 'gouraud'?"],
                scene=BASE.replace("size = [32, 24]", 'mode = "gourad"')),
    "E12": Case(["scene.toml, line 5", "key 'camera.fov_y' is \"wide\"", "a number was expected"],
                scene=BASE.replace("position = [0.0, 0.0, 4.0]", 'fov_y = "wide"')),
    "E13": Case(["scene.toml, line 2", "key 'render.size' is [32]", "[width, height], two integers from 1 to 16384"],
                scene=BASE.replace("size = [32, 24]", "size = [32]")),
    # --- ranges
    "E14": Case(["scene.toml, line 15", "key 'objects[0].material.kd[1]' is -0.1",
                 "a colour component of 0 or more was expected"],
                scene=BASE.replace("kd = [0.7, 0.7, 0.7]", "kd = [0.7, -0.1, 0.7]")),
    "E15": Case(["scene.toml, line 16", "key 'objects[0].material.shininess' is -4", "a number of 0 or more"],
                scene=BASE + "shininess = -4\n"),
    "E16": Case(["scene.toml, line 5", "key 'camera.fov_y' is 180", "strictly between 0 and 180"],
                scene=BASE.replace("position = [0.0, 0.0, 4.0]", "fov_y = 180")),
    "E17": Case(["scene.toml, line 5", "key 'camera.near' is 0", "a number greater than 0 was expected"],
                scene=BASE.replace("position = [0.0, 0.0, 4.0]", "near = 0")),
    "E18": Case(["scene.toml, line 6", "key 'camera.far' is 0.5", "must lie beyond the near plane (1)"],
                scene=BASE.replace("position = [0.0, 0.0, 4.0]", "near = 1.0\nfar = 0.5")),
    "E19": Case(["scene.toml, line 2", "key 'render.size[0]' is 20000", "an integer from 1 to 16384 (pixels)"],
                scene=BASE.replace("size = [32, 24]", "size = [20000, 24]")),
    "E20": Case(["argument --size", "'20000x24'", "must lie in 1..16384"], args=["--size", "20000x24"],
                paragraph=False),
    "E21": Case(["an image of 16385x24 pixels is larger than this OpenGL", "GL_MAX_RENDERBUFFER_SIZE = 16384",
                 "GL_MAX_VIEWPORT_DIMS = 16384x16384", "at most 16384x16384"],
                scene=BASE.replace("size = [32, 24]", "size = [16385, 24]"), max_size=32768),
    "E22": Case(["scene.toml, line 5", "key 'camera.position[0]' is nan", "a finite number was expected"],
                scene=BASE.replace("position = [0.0, 0.0, 4.0]", "position = [nan, 0.0, 4.0]")),
    "E23": Case(["scene.toml, line 5", "key 'camera.position[2]' is 1e300", "magnitude at most 1e+15"],
                scene=BASE.replace("position = [0.0, 0.0, 4.0]", "position = [0.0, 0.0, 1e300]")),
    "E24": Case(["scene.toml, line 5", "key 'camera.position' is [0.0, 0.0, 0.0]",
                 "a position different from the target [0.0, 0.0, 0.0] (the default)"],
                scene=BASE.replace("position = [0.0, 0.0, 4.0]", "position = [0.0, 0.0, 0.0]")),
    "E25": Case(["scene.toml, line 6", "key 'camera.up' is [0.0, 0.0, 2.0]", "not parallel to the viewing direction"],
                scene=BASE.replace("position = [0.0, 0.0, 4.0]", "position = [0.0, 0.0, 4.0]\nup = [0.0, 0.0, 2.0]")),
    "E26": Case(["scene.toml, line 13", "'torus' with major_segments = 4096, minor_segments = 4096 would have "
                 "33,554,432 triangles", "at most 2,000,000"],
                scene=BASE.replace('primitive = "icosphere"\nsubdivisions = 1',
                                   'primitive = "torus"\nmajor_segments = 4096\nminor_segments = 4096')),
    # --- mesh files
    "E27": Case(["scene.toml, line 12", "key 'objects[0].mesh' is \"model.obj\"", "an existing mesh file",
                 "there is no file", "relative to the scene file's folder"],
                scene=MESH_SCENE.format(ext="obj")),
    "E28": Case(["scene.toml, line 12", "key 'objects[0].mesh' is \"model.obj\"", "a readable mesh file",
                 "cannot be read (Input/output error)"],
                scene=MESH_SCENE.format(ext="obj"), files={"model.obj": "->/proc/self/mem"}),
    "E29": Case(["scene.toml, line 12", "key 'objects[0].mesh' is \"model.obj\"", "is empty"],
                scene=MESH_SCENE.format(ext="obj"), files={"model.obj": b""}),
    "E30": Case(["scene.toml, line 12", "key 'objects[0].mesh' is \"model.fbx\"", "ending in .obj, .stl, .ply, .off"],
                scene=MESH_SCENE.format(ext="fbx"), files={"model.fbx": b"x"}),
    "E31": Case(["scene.toml, line 12", "key 'objects[0].mesh' = \"model.ply\"", "model.ply",
                 "could not be read as PLY data", "a triangle mesh in OBJ, STL, PLY, OFF or GLB format"],
                scene=MESH_SCENE.format(ext="ply"), files={"model.ply": b"ply\nformat ascii 1.0\nelement vertex 3\n"
                                                                        b"property float x\nend_header\n1\n"}),
    "E32": Case(["scene.toml, line 12", "key 'objects[0].mesh' = \"model.obj\"", "contains no triangles"],
                scene=MESH_SCENE.format(ext="obj"), files={"model.obj": "v 0 0 0\nv 1 0 0\nv 0 1 0\n"}),
    "E33": Case(["scene.toml, line 12", "key 'objects[0].mesh' = \"model.obj\"", "NaN or infinity", "vertex 2"],
                scene=MESH_SCENE.format(ext="obj"), files={"model.obj": "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"}),
    "E34": Case(["scene.toml, line 12", "key 'objects[0].mesh' = \"model.obj\"", "reaches 1e+300",
                 "magnitude at most 1e+15"],
                scene=MESH_SCENE.format(ext="obj"), files={"model.obj": "v 0 0 0\nv 1e300 0 0\nv 0 1 0\nf 1 2 3\n"}),
    # --- output
    "E35": Case(["out.jpg", "must end in .png (8-bit image) or .npy (float32 radiance)"], output="out.jpg"),
    "E36": Case(["out.png", "is a folder; an output file name was expected"], output="out.png/"),
    # --- the GL stack
    "E37": Case(["no headless OpenGL 3.3 core context could be created with EGL or OSMesa",
                 "EGL: the library /nonexistent/libEGL.so.1 could not be loaded", "apt-get install libegl1",
                 "OSMesa: libOSMesa could not be loaded", "apt-get install libosmesa6",
                 "GLCONTEXT_LINUX_LIBEGL=/nonexistent/libEGL.so.1"],
                env={"GLCONTEXT_LINUX_LIBEGL": "/nonexistent/libEGL.so.1",
                     "SHADING_LAB_LIBOSMESA": "/nonexistent/libOSMesa.so.8"}),
    "E38": Case(["could be created with EGL", "EGL found no device to render on", "libegl-mesa0"],
                args=["--backend", "egl"], env={"__EGL_VENDOR_LIBRARY_FILENAMES": "/nonexistent/vendor.json"}),
    "E39": Case(["could be created with EGL", "EGL gave OpenGL 3.1", "OpenGL 3.3 core is needed",
                 "update Mesa", "MESA_GL_VERSION_OVERRIDE=3.1"],
                args=["--backend", "egl"], env={"MESA_GL_VERSION_OVERRIDE": "3.1", "GLCONTEXT_GLVERSION": "310"}),
    "E40": Case(["could be created with OSMesa", "OSMesa offers no OpenGL 3.3 core context", "update Mesa"],
                args=["--backend", "osmesa"], env={"MESA_GL_VERSION_OVERRIDE": "3.1"}),
    "E50": Case(["could be created with OSMesa", "libOSMesa could not be loaded", "apt-get install libosmesa6",
                 "Mesa 25.1 removed OSMesa", "'--backend egl'"],
                args=["--backend", "osmesa"], env={"SHADING_LAB_LIBOSMESA": "/nonexistent/libOSMesa.so.8"}),
    "E51": Case(["could be created with OSMesa", "crashed the driver (killed by SIGSEGV",
                 "tried in a child process", "GALLIUM_DRIVER=zink names a Gallium driver",
                 "unset GALLIUM_DRIVER, or set it to llvmpipe"],
                args=["--backend", "osmesa"], env={"GALLIUM_DRIVER": "zink"}),
    "E52": Case(["could be created with OSMesa", "crashed the driver (killed by SIGSEGV", "tried in a child process",
                 "unset the Mesa settings named below", "MESA_GLSL_VERSION_OVERRIDE=100"],
                args=["--backend", "osmesa"], env={"MESA_GLSL_VERSION_OVERRIDE": "100"}),
    "E41": Case(["GLSL program failed to build", "fragment stage:",
                 f"shaders/lighting.glsl:{_line_of(ROOT / 'shaders/lighting.glsl', 'float n_dot_l = dot(N, L);')}(",
                 "undefined_thing"],
                shaders=_break_compile, paragraph=False),
    "E42": Case(["GLSL program failed to build", "linking", "shaders/phong.vert + ", "shaders/phong.frag:",
                 "v_normal", "vec3", "vec4"],
                shaders=_break_link, paragraph=False),
    "E43": Case(["shaders/phong.frag", "etc/passwd", "names no file inside the shader folders",
                 "includes may only reach files there"],
                shaders=_escape_include),
    "E44": Case([f"shaders/phong.frag:{len((ROOT / 'shaders/phong.frag').read_text().splitlines()) + 1}: ",
                 "#endif without an #if, #ifdef or #ifndef before it"],
                shaders=_stray_endif),
    "E45": Case(["scene.toml: objects[0] is the mesh file", "model.obj", "the analytic ground truth knows only",
                 "needs the exact surface of every object", "'--error phong' works for any mesh"],
                scene=MESH_SCENE.format(ext="obj"), files={"model.obj": "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"},
                args=["--error", "truth"]),
    # --- warnings: the image is written, the warning goes to stderr
    "W01": Case(["warning:", "scene.toml, line 15", "key 'objects[0].material.kd'",
                 "a coefficient above 1 reflects more light than arrives"],
                scene=BASE.replace("kd = [0.7, 0.7, 0.7]", "kd = [1.5, 0.7, 0.7]"), rc=0),
    "W02": Case(["warning:", "scene.toml, line 3", "key 'render.background'", "clamped to 1 in the PNG"],
                scene=BASE.replace("size = [32, 24]", "size = [32, 24]\nbackground = [2.0, 0.0, 0.0]"), rc=0),
    "W03": Case(["warning:", "key 'objects'", "the scene has no objects"],
                scene=BASE[:BASE.index("[[objects]]")], rc=0),
    "W04": Case(["warning:", "scene.toml, line 5", "key 'camera.near'", "far/near = 1e+07"],
                scene=BASE.replace("position = [0.0, 0.0, 4.0]", "near = 0.00001\nfar = 100.0"), rc=0),
}


def _snapshot(folder: Path) -> dict[str, tuple]:
    """Every entry under the folder with its kind, bytes, inode and modification time."""
    out = {}
    for p in sorted(folder.rglob("*")):
        name = str(p.relative_to(folder))
        if p.is_symlink():
            out[name] = ("link", os.readlink(p))
        elif p.is_file():
            st = p.stat()
            out[name] = ("file", p.read_bytes(), st.st_ino, st.st_mtime_ns)
        else:
            out[name] = ("dir",)
    return out


def set_up(case: Case, folder: Path) -> list[str]:
    """Write the scene, its files, a previous output (for errors) and a broken shader copy; the command."""
    if case.scene is not None:
        scene = case.scene if isinstance(case.scene, bytes) else case.scene.encode()
        folder.joinpath("scene.toml").write_bytes(scene)
    for name, content in case.files.items():
        path = folder / name
        if isinstance(content, str) and content.startswith("->"):
            path.symlink_to(content[2:])
        else:
            path.write_bytes(content.encode() if isinstance(content, str) else content)
    output = folder / case.output
    if case.output.endswith("/"):
        output.mkdir()
    elif case.rc != 0:
        output.write_bytes(PREVIOUS)
    cli = ["render", "scene.toml" if case.scene is not None else "missing.toml", *case.args, "-o", str(output)]
    if case.shaders is None and case.max_size is None:
        return [sys.executable, "-m", "shading_lab.cli", *cli]
    shaders = "-"
    if case.shaders is not None:
        shaders = str(folder / "shaders")
        shutil.copytree(ROOT / "shaders", shaders)
        case.shaders(Path(shaders))
    from shading_lab.scene import MAX_SIZE

    return [sys.executable, "-c", WRAPPER, shaders, str(case.max_size or MAX_SIZE), *cli]


def _needs_osmesa(case: Case) -> bool:
    return "osmesa" in case.args and "SHADING_LAB_LIBOSMESA" not in case.env


@pytest.mark.parametrize("row", [pytest.param(r, marks=pytest.mark.osmesa) if _needs_osmesa(CASES[r]) else r
                                 for r in sorted(CASES)])
def test_error_row(row: str, tmp_path: Path):
    """docs/errors.md row `row`: exit code, message and (for errors) nothing written."""
    case = CASES[row]
    folder = tmp_path / "work"
    folder.mkdir()
    command = set_up(case, folder)
    before = _snapshot(folder)
    result = subprocess.run(command, cwd=folder, env={**os.environ, **case.env}, capture_output=True, text=True,
                            timeout=120)
    stderr = result.stderr
    assert result.returncode == case.rc, f"exit {result.returncode}\n{stderr}"
    assert "Traceback" not in stderr, stderr
    flat = " ".join(stderr.split())
    for expected in case.expect:
        assert " ".join(expected.split()) in flat, f"{expected!r} not in:\n{stderr}"
    if case.rc == 0:
        assert (folder / case.output).stat().st_size > 0 and "wrote" in result.stdout
        return
    assert result.stdout == "", result.stdout
    assert _snapshot(folder) == before, "the command wrote, removed or changed a file"
    if case.paragraph:
        errors = [line for line in stderr.splitlines() if not line.startswith("shading-lab: warning:")]
        assert errors and errors[0].startswith("shading-lab: error: "), stderr
        assert all(line.strip() for line in errors), f"the message is not one paragraph:\n{stderr}"
        assert not any(line.startswith("shading-lab: error:") for line in errors[1:]), stderr


def test_every_row_is_documented_and_every_documented_row_is_tested():
    """docs/errors.md and this file name the same row ids."""
    text = (ROOT / "docs" / "errors.md").read_text()
    documented = set(re.findall(r"^\|\s*([EWIO]\d\d)\s*\|", text, re.MULTILINE))
    # I01: tests/test_atomic.py; E53 (fork, Python API): tests/test_context.py; I20-I30: tests/test_hostile_files.py;
    # I40-I48: tests/test_hostile_limits.py; E54: tests/test_window_projector.py;
    # I60-I78: tests/test_hostile_commands.py; E60-E68: tests/test_check_cli.py
    tested = (set(CASES) | {"I01", "E53"} | set(OUTPUT_ROWS) | set(FILE_ROWS) | set(LIMIT_ROWS) | set(WINDOW_ROWS)
              | set(COMMAND_ROWS) | set(CHECK_ROWS) | set(VIEW_ROWS))
    assert documented == tested, (sorted(documented - tested), sorted(tested - documented))


@pytest.mark.parametrize("rows", [OUTPUT_ROWS, FILE_ROWS, LIMIT_ROWS, WINDOW_ROWS, COMMAND_ROWS, CHECK_ROWS, VIEW_ROWS],
                         ids=["outputs", "hostile files", "limits", "window", "hostile commands", "check", "view"])
def test_every_row_run_elsewhere_names_tests_that_exist(rows: dict) -> None:
    """The rows other files run (test_outputs, test_hostile_files, test_hostile_limits, test_window_projector,
    test_hostile_commands) name real tests."""
    import importlib

    for row, names in rows.items():
        for name in names:
            module, test = name.split("::")
            assert callable(getattr(importlib.import_module(module), test, None)), (row, name)
