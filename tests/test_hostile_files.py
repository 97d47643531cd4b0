"""Hostile files: special files, pathological TOML, and messages a file can forge.

- Only regular files are read, each up to a stated cap: a FIFO, a device, a folder, a socket or a symlink
  loop as the scene, as a mesh, or as a file a mesh pulls in (a glTF buffer `uri`) is refused at once with
  what it is; a file a mesh pulls in must lie in the mesh's folder.
- A linear pre-scan bounds the TOML before tomllib parses it: dotted-key parts, string length, array
  length, bare-value length (a 5000-digit integer), nesting; each refusal names the line and the bound.
- Messages are printable: control, format and bidi characters from file names, keys and values are
  escaped; line numbers count as TOML counts (only '\\n'); a UTF-8 BOM is accepted; values are shown as
  written; an OBJ face index 0 is named as such; a short write of an NPY gives the system's reason.

Hang-prone cases run the CLI in a subprocess with a timeout and a memory limit, so that a regression fails
the test instead of stopping the suite or the machine.
"""

from __future__ import annotations

import json
import os
import resource
import socket
import struct
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from shading_lab.errors import MeshError, SceneError, SceneWarning
from shading_lab.meshes.files import read_mesh_file
from shading_lab.safe_files import UnusableFile, read_regular
from shading_lab.scene import load_scene
from shading_lab.scene.limits import (MAX_ARRAY_ITEMS, MAX_KEY_PARTS, MAX_MESH_BYTES, MAX_SCENE_BYTES,
                                      MAX_STRING_CHARS, MAX_VALUE_CHARS)
from shading_lab.scene.prescan import scan
from support.writes import SCENE as ATOMIC_SCENE

HOSTILE_ROWS = {
    "I20": ("test_hostile_files::test_a_fifo_as_the_scene_is_refused_at_once",
            "test_hostile_files::test_dev_zero_as_the_scene_is_refused_before_reading"),
    "I21": ("test_hostile_files::test_a_scene_larger_than_the_cap_is_refused",),
    "I22": ("test_hostile_files::test_a_fifo_or_device_as_the_mesh_is_refused_at_load",),
    "I23": ("test_hostile_files::test_a_gltf_buffer_that_is_a_fifo_is_refused_at_once",),
    "I24": ("test_hostile_files::test_a_gltf_buffer_outside_the_mesh_folder_is_refused",),
    "I25": ("test_hostile_files::test_a_dotted_key_of_40000_parts_is_refused_with_its_line",),
    "I26": ("test_hostile_files::test_a_long_string_is_refused_with_its_line",),
    "I27": ("test_hostile_files::test_a_long_array_is_refused_with_its_line",),
    "I28": ("test_hostile_files::test_a_5000_digit_integer_is_refused_with_its_line",),
    "I29": ("test_hostile_files::test_control_characters_in_a_key_cannot_reach_the_terminal",),
    "I30": ("test_hostile_files::test_an_obj_face_index_0_says_obj_counts_from_1",),
}
"""docs/errors.md's rows for hostile files and the tests here that run them (test_cli_errors checks the ids)."""

SCENE = ATOMIC_SCENE.format(w=16, h=12).replace('primitive = "torus"', "{object}")
"""A small scene whose object line (line 7) each test fills in."""
CUBE = 'primitive = "cube"'
TRIANGLE_OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
MEMORY_LIMIT = 1 << 30
"""Address space a CLI subprocess may use here: hostile input that used to grow memory fails fast instead."""


def _limit_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


def _cli(*args: str, cwd: Path, timeout: float = 60) -> subprocess.CompletedProcess:
    """`shading-lab ARGS` with a timeout and a memory limit; stderr kept raw (control characters matter here)."""
    return subprocess.run([sys.executable, "-m", "shading_lab.cli", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout, preexec_fn=_limit_memory, errors="surrogateescape")


def _refused(result: subprocess.CompletedProcess, *expected: str) -> str:
    """The checks of every docs/errors.md row: exit 2, one paragraph, no traceback, nothing written; the text."""
    stderr = result.stderr
    assert result.returncode == 2, f"exit {result.returncode}\n{stderr}"
    assert "Traceback" not in stderr and result.stdout == "", stderr
    lines = stderr.splitlines()
    assert lines and lines[0].startswith("shading-lab: error: "), stderr
    assert all(line.strip() for line in lines), f"not one paragraph:\n{stderr}"
    assert not any(line.startswith("shading-lab: error:") for line in lines[1:]), stderr
    flat = " ".join(stderr.split())
    for part in expected:
        assert part in flat, f"{part!r} not in:\n{stderr}"
    return flat


def _scene_error(path: Path, text: str | bytes) -> str:
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    with pytest.raises(SceneError) as info:
        load_scene(path)
    message = str(info.value)
    assert "\n" not in message and message.isprintable(), message
    return message


def _glb(folder: Path, name: str, uri: str, image: str | None = None) -> Path:
    """A one-triangle GLB whose buffer is the external file `uri` (written as `tri.bin` beside it), and with
    an image file `image` if given."""
    data = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32).tobytes() + np.array([0, 1, 2, 0], np.uint16).tobytes()
    header = {"asset": {"version": "2.0"}, "buffers": [{"uri": uri, "byteLength": len(data)}],
              "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                              {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
              "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                             "max": [1, 1, 0], "min": [0, 0, 0]},
                            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}],
              "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
              "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0}
    if image is not None:
        header |= {"images": [{"uri": image}], "textures": [{"source": 0}],
                   "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]}
        header["meshes"][0]["primitives"][0]["material"] = 0
    chunk = json.dumps(header).encode()
    chunk += b" " * (-len(chunk) % 4)
    path = folder / name
    path.write_bytes(struct.pack("<III", 0x46546C67, 2, 20 + len(chunk)) + struct.pack("<II", len(chunk), 0x4E4F534A)
                     + chunk)
    (folder / "tri.bin").write_bytes(data)
    return path


# -- only regular files, each up to its cap --------------------------------------------------------


def test_a_fifo_as_the_scene_is_refused_at_once(tmp_path: Path):
    """A FIFO used to block the open (and then the read) forever."""
    os.mkfifo(tmp_path / "scene.toml")
    _refused(_cli("render", "scene.toml", "-o", "out.png", cwd=tmp_path),
             "scene.toml: is a FIFO (named pipe), not a regular file", "a TOML scene file (a regular file of at most 1 MiB")


def test_dev_zero_as_the_scene_is_refused_before_reading(tmp_path: Path):
    """/dev/zero used to be read until memory ran out (7.6 GB, then a MemoryError traceback)."""
    (tmp_path / "scene.toml").symlink_to("/dev/zero")
    _refused(_cli("render", "scene.toml", "-o", "out.png", cwd=tmp_path, timeout=120),
             "scene.toml: is a character device, not a regular file")


def test_a_folder_a_socket_and_a_symlink_loop_as_the_scene_say_what_they_are(tmp_path: Path):
    folder = tmp_path / "folder.toml"
    folder.mkdir()
    with socket.socket(socket.AF_UNIX) as server:
        server.bind(str(tmp_path / "socket.toml"))
        (tmp_path / "a.toml").symlink_to("b.toml")
        (tmp_path / "b.toml").symlink_to("a.toml")
        for name, what in (("folder.toml", "is a folder, not a file"), ("socket.toml", "is a socket, not a regular file"),
                           ("a.toml", "is a symbolic link that loops")):
            with pytest.raises(SceneError, match=what):
                load_scene(tmp_path / name)


def test_a_scene_larger_than_the_cap_is_refused(tmp_path: Path):
    scene = tmp_path / "scene.toml"
    scene.write_text(SCENE.format(object=CUBE) + "#" * MAX_SCENE_BYTES + "\n")
    _refused(_cli("render", "scene.toml", "-o", "out.png", cwd=tmp_path),
             f"scene.toml: is {scene.stat().st_size:,} bytes, more than the 1 MiB a scene file may have")


def test_a_file_that_grows_past_the_cap_while_read_is_cut_off():
    """Files in /proc report a size of 0 but have content: the cap holds for what is read, not what is stated."""
    with pytest.raises(UnusableFile, match="it grew while it was read"):
        read_regular("/proc/self/status", 16, "a test file")


def test_a_fifo_or_device_as_the_mesh_is_refused_at_load(tmp_path: Path):
    """A mesh that is a FIFO or a device used to be reported as 'there is no file'."""
    os.mkfifo(tmp_path / "pipe.obj")
    (tmp_path / "zero.obj").symlink_to("/dev/zero")
    (tmp_path / "scene.toml").write_text(SCENE.format(object='mesh = "pipe.obj"'))
    _refused(_cli("render", "scene.toml", "-o", "out.png", cwd=tmp_path),
             "scene.toml, line 7: key 'objects[0].mesh' is \"pipe.obj\"", "pipe.obj is a FIFO (named pipe), not a "
             "regular file")
    message = _scene_error(tmp_path / "scene.toml", SCENE.format(object='mesh = "zero.obj"'))
    assert "/dev/zero is a character device, not a regular file" in message


def test_a_mesh_larger_than_the_cap_is_refused_at_load(tmp_path: Path):
    with open(tmp_path / "huge.stl", "wb") as fh:
        fh.truncate(MAX_MESH_BYTES + 1)  # sparse: no disk used
    message = _scene_error(tmp_path / "scene.toml", SCENE.format(object='mesh = "huge.stl"'))
    assert f"is {MAX_MESH_BYTES + 1:,} bytes, more than the 256 MiB a mesh file may have" in message


def test_reading_a_fifo_as_a_mesh_through_the_api_is_refused(tmp_path: Path):
    os.mkfifo(tmp_path / "pipe.obj")
    with pytest.raises(MeshError, match="pipe.obj: is a FIFO"):
        read_mesh_file(tmp_path / "pipe.obj")


def test_a_gltf_buffer_that_is_a_fifo_is_refused_at_once(tmp_path: Path):
    """trimesh reads a glTF buffer's `uri` itself: a FIFO there must not hang it."""
    _glb(tmp_path, "model.glb", "pipe.bin")
    os.mkfifo(tmp_path / "pipe.bin")
    (tmp_path / "scene.toml").write_text(SCENE.format(object='mesh = "model.glb"'))
    _refused(_cli("render", "scene.toml", "-o", "out.png", cwd=tmp_path),
             "pipe.bin: is a FIFO (named pipe), not a regular file; a file that model.glb pulls in")


def test_a_gltf_buffer_beside_the_mesh_is_read(tmp_path: Path):
    """The resolver that checks each side file reads a regular one (trimesh was given none before)."""
    data = read_mesh_file(_glb(tmp_path, "model.glb", "tri.bin"))
    assert data.faces.tolist() == [[0, 1, 2]] and data.vertices[1].tolist() == [1, 0, 0]


def test_a_missing_gltf_buffer_is_named_as_the_meshs_own_file(tmp_path: Path):
    """A buffer the mesh names but that is not there: its path is the mesh's folder's business, not the scene's."""
    glb = _glb(tmp_path, "model.glb", "gone.bin")
    with pytest.raises(MeshError) as caught:
        read_mesh_file(glb)
    assert "gone.bin: a file that model.glb pulls in was not found" in str(caught.value)
    assert "relative to the mesh's folder" in str(caught.value) and "scene file" not in str(caught.value)


def test_a_gltf_buffer_outside_the_mesh_folder_is_refused(tmp_path: Path):
    inner = tmp_path / "meshes"
    inner.mkdir()
    _glb(inner, "model.glb", "../tri.bin")
    _glb(tmp_path, "tri.glb", "tri.bin")  # the file the uri names exists
    (tmp_path / "scene.toml").write_text(SCENE.format(object='mesh = "meshes/model.glb"'))
    _refused(_cli("render", "scene.toml", "-o", "out.png", cwd=tmp_path),
             "names the file '../tri.bin', which lies outside the mesh's folder")
    with pytest.raises(MeshError, match="names the file '/etc/passwd', which lies outside"):
        read_mesh_file(_glb(inner, "absolute.glb", "/etc/passwd"))


def test_a_gltf_buffer_larger_than_the_cap_is_refused(tmp_path: Path):
    path = _glb(tmp_path, "model.glb", "tri.bin")
    with open(tmp_path / "tri.bin", "r+b") as fh:
        fh.truncate(MAX_MESH_BYTES + 1)
    with pytest.raises(MeshError, match="more than the 256 MiB a file that model.glb pulls in may have"):
        read_mesh_file(path)


def test_a_gltf_image_is_never_opened(tmp_path: Path):
    """The lab draws no textures, so a glTF's image files are not read at all (a huge or special file there
    costs nothing)."""
    path = _glb(tmp_path, "model.glb", "tri.bin", image="image.png")
    (tmp_path / "image.png").write_bytes(b"\x89PNG not really")
    opened: list[str] = []
    watching = [True]

    def hook(event: str, args: tuple) -> None:
        if watching and event == "open" and isinstance(args[0], (str, bytes, os.PathLike)):
            opened.append(os.fsdecode(args[0]))

    sys.addaudithook(hook)
    try:
        read_mesh_file(path)
    finally:
        watching.clear()
    assert {Path(name).name for name in opened} == {"model.glb", "tri.bin"}, opened


def test_an_obj_material_library_that_is_a_fifo_is_not_opened(tmp_path: Path):
    """OBJ is read without its materials (the lab draws none), so `mtllib` names no file that is opened."""
    os.mkfifo(tmp_path / "pipe.mtl")
    (tmp_path / "model.obj").write_text("mtllib pipe.mtl\nusemtl x\n" + TRIANGLE_OBJ)
    (tmp_path / "scene.toml").write_text(SCENE.format(object='mesh = "model.obj"'))
    result = _cli("render", "scene.toml", "-o", "out.png", cwd=tmp_path)
    assert result.returncode == 0 and (tmp_path / "out.png").stat().st_size > 0, result.stderr


# -- the TOML pre-scan ------------------------------------------------------------------------------


def test_a_dotted_key_of_40000_parts_is_refused_with_its_line(tmp_path: Path):
    """tomllib's memory grows with the square of a dotted key's parts (2.7 GB for 40,000)."""
    (tmp_path / "scene.toml").write_text("[render]\nmode = 'phong'\n" + ".".join(["a"] * 40_000) + " = 1\n")
    _refused(_cli("render", "scene.toml", "-o", "out.png", cwd=tmp_path),
             f"scene.toml, line 3: a dotted key of more than {MAX_KEY_PARTS} parts", "(MAX_KEY_PARTS)")


@pytest.mark.parametrize("text", ["[" + ".".join(["t"] * 17) + "]\n", "x = { " + ".".join(["k"] * 17) + " = 1 }\n"])
def test_table_headers_and_inline_keys_are_bounded_too(tmp_path: Path, text: str):
    assert "line 2: a dotted key of more than 16 parts" in _scene_error(tmp_path / "s.toml", "# top\n" + text)


def test_a_long_string_is_refused_with_its_line(tmp_path: Path):
    name = "x" * (MAX_STRING_CHARS + 1)
    (tmp_path / "scene.toml").write_text(SCENE.format(object=f'{CUBE}\nname = "{name}"'))
    _refused(_cli("render", "scene.toml", "-o", "out.png", cwd=tmp_path),
             f"scene.toml, line 8: a string of {MAX_STRING_CHARS + 1:,} characters", "(MAX_STRING_CHARS)")


def test_a_long_multiline_string_or_quoted_key_is_refused(tmp_path: Path):
    long = "y" * (MAX_STRING_CHARS + 1)
    assert "line 2: a string of" in _scene_error(tmp_path / "s.toml", f'a = 1\nb = """\n{long}"""\n')
    assert "line 1: a key of" in _scene_error(tmp_path / "s.toml", f"'{long}' = 1\n")


def test_a_long_array_is_refused_with_its_line(tmp_path: Path):
    items = ", ".join(["1"] * (MAX_ARRAY_ITEMS + 1))
    (tmp_path / "scene.toml").write_text(SCENE.format(object=CUBE).replace("size = [16, 12]", f"size = [16, 12]\nbackground = [{items}]"))
    _refused(_cli("render", "scene.toml", "-o", "out.png", cwd=tmp_path),
             f"scene.toml, line 3: an array of more than {MAX_ARRAY_ITEMS:,} items", "(MAX_ARRAY_ITEMS)")


def test_a_5000_digit_integer_is_refused_with_its_line(tmp_path: Path):
    """Python's int() refuses more than 4300 digits; the message was tomllib's, cut mid-word, with no line."""
    (tmp_path / "scene.toml").write_text(SCENE.format(object=CUBE) + "[camera]\nfov_y = " + "7" * 5000 + "\n")
    flat = _refused(_cli("render", "scene.toml", "-o", "out.png", cwd=tmp_path),
                    "scene.toml, line 9: a value written with 5,000 characters",
                    f"numbers of at most {MAX_VALUE_CHARS} characters were expected")
    assert "set_int_max_str_digits" not in flat


def test_a_5000_digit_integer_in_set_is_a_paragraph(tmp_path: Path):
    (tmp_path / "scene.toml").write_text(SCENE.format(object=CUBE))
    _refused(_cli("render", "scene.toml", "-o", "out.png", "--set", "camera.fov_y=" + "7" * 5000, cwd=tmp_path),
             "--set camera.fov_y=...: the value holds a value written with 5,000 characters")


@pytest.mark.parametrize("text", ["a = " + "[" * 100_000, "a = " + "{b = " * 100_000, "a = [" + "1, " * 300_000 + "]",
                                  ".".join(["k"] * 300_000) + " = 1", "a = '" + "x" * 900_000 + "'",
                                  "# " + "\u2028" * 300_000, "a = 1\n" * 150_000])
def test_the_prescan_is_linear(text: str):
    """A hang guard for the whole pre-scan: each 1 MiB-class hostile text is scanned in well under a second
    (seconds under load); the old nesting check walked every character in Python."""
    start = time.perf_counter()
    scan(text)
    assert time.perf_counter() - start < 20


# -- messages ---------------------------------------------------------------------------------------


def test_control_characters_in_a_key_cannot_reach_the_terminal(tmp_path: Path):
    """An ESC sequence or a newline in a quoted key used to reach stderr raw (clear the screen, forge a line)."""
    key = '"x\\u001b[2J\\nshading-lab: error: forged"'
    (tmp_path / "scene.toml").write_text(SCENE.format(object=CUBE).replace("size = [16, 12]",
                                                                           f"size = [16, 12]\n{key} = 1"))
    flat = _refused(_cli("render", "scene.toml", "-o", "out.png", cwd=tmp_path),
                    "scene.toml, line 3: key 'render.x\\x1b[2J\\nshading-lab: error: forged' = 1 is not a key")
    assert "\x1b" not in flat


def test_bidi_and_c1_characters_in_values_and_file_names_are_escaped(tmp_path: Path):
    message = _scene_error(tmp_path / "s.toml", '[render]\nmode = "\\u202egnohp\\u009b2J"\n')
    assert 'is "\\u202egnohp\\x9b2J", but one of' in message
    name = tmp_path / "sc\x1b]0;title\x07ene.toml"
    with pytest.raises(SceneError) as info:
        load_scene(name)
    assert "sc\\x1b]0;title\\x07ene.toml: no such scene file" in str(info.value)


def test_warnings_are_escaped_too(tmp_path: Path):
    path = tmp_path / "empty\x1b[31m.toml"
    path.write_text("[render]\nmode = 'flat'\n")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        load_scene(path)
    messages = [str(w.message) for w in caught if issubclass(w.category, SceneWarning)]
    assert messages and all("\x1b" not in m and "empty\\x1b[31m.toml" in m for m in messages), messages


@pytest.mark.parametrize("before", ["# a\u2028b\u2029c\x85d\n", 'name = "a\u2028b\x85c"\n',
                                    "name = '\"\"\"'\n", 'name = """one\ntwo\nthree"""\n'])
def test_line_numbers_count_only_newlines_and_follow_multiline_strings(tmp_path: Path, before: str):
    """tomllib counts lines by '\\n'; splitlines() also split at U+2028, U+0085 or a form feed, and a literal
    string holding '\"\"\"' made the scanner skip every later line."""
    line = before.count("\n") + 2
    message = _scene_error(tmp_path / "s.toml", "[[objects]]\n" + before + "primitive = 3\n")
    assert f"line {line}: key 'objects[0].primitive' is 3" in message


def test_a_utf8_bom_at_the_start_is_accepted(tmp_path: Path):
    """Windows editors write one; tomllib called it an 'invalid statement at column 1'."""
    path = tmp_path / "scene.toml"
    path.write_bytes(b"\xef\xbb\xbf" + SCENE.format(object=CUBE).encode())
    assert load_scene(path).render.size == (16, 12)
    message = _scene_error(path, b"\xef\xbb\xbf[render]\nmode = 3\n")
    assert "line 2: key 'render.mode' is 3" in message


def test_values_are_shown_as_written(tmp_path: Path):
    """`up` was shown after reading (1e-31 rounds to 0, so [0.0, 0.0, 0.0]); `1e16` as `1e+16`."""
    message = _scene_error(tmp_path / "s.toml", "[camera]\nposition = [0, 0, 4]\nup = [0, 1e-31, 0]\n")
    assert "key 'camera.up' is [0, 1e-31, 0], but an up vector" in message
    message = _scene_error(tmp_path / "s.toml", "[camera]\nposition = [1E16, 0, 0]\n")
    assert "key 'camera.position[0]' is 1E16, but" in message


def test_an_obj_face_index_0_says_obj_counts_from_1(tmp_path: Path):
    """Index 0 became -1 (the last vertex), and the face was reported as of zero area."""
    (tmp_path / "model.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 0 1 2\n")
    (tmp_path / "scene.toml").write_text(SCENE.format(object='mesh = "model.obj"'))
    _refused(_cli("render", "scene.toml", "-o", "out.png", cwd=tmp_path),
             "model.obj, line 6: a face uses index 0, which names no vertex: OBJ numbers vertices")


@pytest.mark.parametrize("face,zero", [("f 1/0/1 2/1/1 3/1/1", True), ("f 1//0 2//1 3//1", True),
                                       ("f 1 2 00", True), ("f 1 2 3 # 0", False), ("f 10 20 30", False),
                                       ("f -1 -2 -3", False)])
def test_an_obj_zero_index_is_found_in_every_position(tmp_path: Path, face: str, zero: bool):
    path = tmp_path / "model.obj"
    path.write_text("v 0 0 0\n" * 30 + "vt 0 0\nvn 0 0 1\n" + face + "\n")
    if zero:
        with pytest.raises(MeshError, match="line 33: a face uses index 0"):
            read_mesh_file(path)
    else:
        try:
            read_mesh_file(path)
        except MeshError as exc:
            assert "index 0" not in str(exc)


SHORT_WRITE = """\
import resource, signal, sys
import numpy as np
from shading_lab.errors import LabError
from shading_lab.image import save_npy
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
resource.setrlimit(resource.RLIMIT_FSIZE, (65536, resource.RLIM_INFINITY))
try:
    save_npy(sys.argv[1], np.zeros((128, 128, 3), np.float32)[::-1])
except LabError as exc:
    print(exc)
"""


def test_an_npy_cut_short_by_the_disk_says_why_and_leaves_nothing(tmp_path: Path):
    """A full disk (here: a file-size limit, which cuts the write short the same way) used to read
    "49152 requested and 16352 written" — numpy's C writer drops the system's reason."""
    result = subprocess.run([sys.executable, "-c", SHORT_WRITE, str(tmp_path / "out.npy")], capture_output=True,
                            text=True, timeout=60)
    assert "out.npy: writing failed (File too large); the previous file, if any, is unchanged." in result.stdout, \
        result.stdout + result.stderr
    assert list(tmp_path.iterdir()) == []
