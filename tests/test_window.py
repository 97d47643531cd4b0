"""The interactive window: its key table, state, camera, watcher and screenshots as plain units, and the real
`shading-lab view` driven under its own Xvfb with xdotool, its screenshots compared with headless renders.

Window tests launch the command as a subprocess on a private X display (Xvfb -displayfd picks a free
number), press keys with xdotool, grab the window with Pillow's XCB grabber and compare with
`to_8bit` of a headless EGL render of an independently written scene within 2/255. Every expected
image comes from scene text or shader files the test writes itself, not from the window's own code.
"""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from shading_lab.image import to_8bit
from shading_lab.paths import SHADER_DIR
from shading_lab.scene import TERMS, Camera, load_scene
from shading_lab.window import camera as cam
from shading_lab.window.keys import action_for_key, bindings, help_text, markdown_table
from shading_lab.window.screenshot import save_screenshot
from shading_lab.window.state import ViewState, merge_reload, transitions, view_scene
from shading_lab.window.watch import Watcher
from support.window import LIGHTS, TOLERANCE, scene_text, shading_lab_command, write

ROOT = Path(__file__).resolve().parent.parent

# ------------------------------------------------------------------------------------------------
# Units without a display


def test_key_table_covers_the_issue_and_has_no_duplicates() -> None:
    table = action_for_key()
    for key in ("1", "2", "3", "4", "TAB", "B", "A", "D", "S", "LEFT_BRACKET", "RIGHT_BRACKET", "L", "W", "N",
                "C", "R", "P", "H", "ESCAPE", "Q", "EQUAL", "MINUS"):
        assert key in table, key
    app_actions = {"reload", "screenshot", "help", "quit", "save_scene", "toggle_panel", "toggle_hud",
                   "toggle_markers", "reset_camera", "ui_larger", "ui_smaller", "flip_solution"}
    assert {b.action for b in bindings()} <= set(transitions()) | app_actions


def test_help_and_docs_show_the_key_table() -> None:
    from shading_lab.cli import build_parser

    parser = build_parser("view")
    sub = next(a for a in parser._actions if a.dest == "command").choices["view"]
    assert help_text() in sub.format_help()
    window_doc = (ROOT / "docs" / "window.md").read_text()
    assert markdown_table() in window_doc, "docs/window.md's key table is out of date with window/keys.py"
    readme = (ROOT / "README.md").read_text()
    section = readme[readme.index("## The interactive window"):]
    image = re.search(r"!\[[^\]]*\]\(([^)]+)\)", section)
    assert image and "window" in image.group(1) and (ROOT / image.group(1)).is_file()


def test_state_transitions() -> None:
    s = ViewState(mode="flat", light_count=2)
    step = lambda s, *names: [s := transitions()[n](s) for n in names][-1]
    assert step(s, "mode_gouraud").mode == "gouraud"
    assert [step(s, *["next_mode"] * k).mode for k in (1, 2, 3, 4)] == ["gouraud", "phong", "ambient", "flat"]
    assert step(s, "toggle_blinn").specular == "blinn" and step(s, "toggle_blinn", "toggle_blinn").specular == "phong"
    assert step(s, "toggle_diffuse").terms == ("ambient", "specular")
    assert step(s, "toggle_diffuse", "toggle_ambient", "toggle_diffuse").terms == ("diffuse", "specular")
    assert [step(s, *["next_light"] * k).light for k in (1, 2, 3)] == [0, 1, None]
    assert step(ViewState(), "next_light").light is None
    assert step(s, *["double_p"] * 100).p_steps == 16 and step(s, "halve_p").p_steps == -1
    for flag, action in (("wireframe", "toggle_wireframe"), ("normals", "toggle_normals"), ("compare", "toggle_compare")):
        assert getattr(step(s, action), flag) and not getattr(step(s, action, action), flag)


def test_view_scene_scales_p_and_isolates_lights(tmp_path: Path) -> None:
    scene = load_scene(write(tmp_path / "s.toml", scene_text()))
    state = ViewState(mode="gouraud", specular="blinn", terms=("diffuse",), p_steps=-2, light=1, light_count=2)
    shown = view_scene(scene, state, Camera(position=(1.0, 2.0, 3.0)))
    assert shown.objects[0].material.shininess == 10.0 and scene.objects[0].material.shininess == 40.0
    assert shown.lights == (scene.lights[1],)
    assert (shown.render.mode, shown.render.specular, shown.render.terms) == ("gouraud", "blinn", ("diffuse",))
    assert shown.camera.position == (1.0, 2.0, 3.0)


def test_reload_keeps_toggles_the_file_did_not_change(tmp_path: Path) -> None:
    old = load_scene(write(tmp_path / "a.toml", scene_text(mode="phong")))
    new = load_scene(write(tmp_path / "b.toml", scene_text(mode="phong", specular="blinn", lights=LIGHTS[:1])))
    state = ViewState(mode="flat", specular="phong", light=1, light_count=2, wireframe=True)
    merged = merge_reload(state, old, new)
    got = (merged.mode, merged.specular, merged.light, merged.light_count, merged.wireframe)
    assert got == ("flat", "blinn", None, 1, True)


def test_orbit_pan_zoom() -> None:
    c = Camera(position=(0.0, 0.5, 3.6), target=(0.2, -0.1, 0.3))
    d0 = math.dist(c.position, c.target)
    o = cam.orbit(c, 37.0, -21.0)
    assert math.isclose(math.dist(o.position, o.target), d0, rel_tol=1e-12) and o.target == c.target
    full = cam.orbit(c, 360.0 / math.degrees(cam.ORBIT_RAD_PER_PX), 0.0)
    assert np.allclose(full.position, c.position, atol=1e-9)
    top = cam.orbit(c, 0.0, 1e6)
    offset = np.subtract(top.position, top.target)
    angle = math.degrees(math.acos(offset @ np.array(c.up) / np.linalg.norm(offset)))
    assert math.isclose(angle, cam.MIN_POLAR_DEG, abs_tol=1e-9)
    p = cam.pan(c, 10.0, 0.0, 120)
    shift = np.subtract(p.position, c.position)
    assert np.allclose(shift, np.subtract(p.target, c.target))
    assert math.isclose(np.linalg.norm(shift), 10 * 2 * d0 * math.tan(math.radians(c.fov_y / 2)) / 120)
    z = cam.zoom(c, 2)
    assert math.isclose(math.dist(z.position, z.target), d0 * 0.81) and z.target == c.target
    assert math.dist(cam.zoom(c, 1000).position, c.target) >= c.near


def test_watcher_sees_shader_scene_and_mesh_edits(tmp_path: Path) -> None:
    shaders = tmp_path / "shaders"
    shutil.copytree(SHADER_DIR, shaders)
    write(tmp_path / "m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    scene_path = write(tmp_path / "s.toml", scene_text(extra='[[objects]]\nmesh = "m.obj"\n'))
    w = Watcher(shaders, scene_path)
    w.track_scene(load_scene(scene_path))
    assert not w.poll()
    write(shaders / "phong.frag", (shaders / "phong.frag").read_text() + "\n")
    assert w.poll().shaders and not w.poll()
    write(shaders / "new.glsl", "// new\n")
    assert w.poll().shaders
    write(scene_path, scene_path.read_text() + "\n")
    got = w.poll()
    assert got.scene and not got.shaders and not got.meshes
    write(tmp_path / "m.obj", "v 0 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\n")
    got = w.poll()
    assert got.meshes and not got.scene


def test_screenshots_never_overwrite(tmp_path: Path) -> None:
    (tmp_path / "shading-lab-0001.png").write_bytes(b"mine")
    (tmp_path / "shading-lab-0005.png").write_bytes(b"mine too")
    img = np.zeros((4, 6, 3), np.uint8)
    first = save_screenshot(tmp_path, img)
    second = save_screenshot(tmp_path, img)
    assert (first.name, second.name) == ("shading-lab-0006.png", "shading-lab-0007.png")
    assert (tmp_path / "shading-lab-0001.png").read_bytes() == b"mine"
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []


def test_no_display_is_one_paragraph_and_exit_2(tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    scene = write(tmp_path / "s.toml", scene_text())
    proc = subprocess.run(shading_lab_command() + ["view", str(scene)], env=env, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2, proc.stderr
    assert "shading-lab render" in " ".join(proc.stderr.split()) and "Traceback" not in proc.stderr
    assert proc.stderr.count("\n\n") == 0 and proc.stdout == ""


# ------------------------------------------------------------------------------------------------
# The real window (support.window; the fixtures xdisplay, launch and headless are in conftest.py)


@pytest.mark.window
def test_keys_switch_modes_variants_terms_p_and_lights(launch, headless, tmp_path) -> None:
    scene = write(tmp_path / "scene.toml", scene_text())
    w = launch(str(scene), "--mode", "flat")
    w.wait_image(headless(scene_text(), "flat"), "flat mode at start (--mode flat)")
    assert "· flat ·" in w.title() and "specular phong" in w.title() and "p 40" in w.title()
    assert re.search(r"· 320 triangles · \d+ fps", w.title()), w.title()
    for key, mode in (("1", "ambient"), ("3", "gouraud"), ("4", "phong"), ("Tab", "ambient"), ("Tab", "flat"), ("4", "phong"), ("2", "flat")):
        w.key(key)
        w.wait_image(headless(scene_text(), mode), f"key {key}: {mode}")
        assert f"· {mode} ·" in w.title()
    w.key("4", "b")
    w.wait_image(headless(scene_text(specular="blinn"), "phong"), "key B: Blinn-Phong")
    assert "specular blinn" in w.title()
    w.key("b")
    for key, term in (("a", "ambient"), ("d", "diffuse"), ("s", "specular")):
        w.key(key)
        left = tuple(t for t in TERMS if t != term)
        w.wait_image(headless(scene_text(terms=left), "phong"), f"key {key.upper()}: {term} off")
        w.key(key)
        w.wait_image(headless(scene_text(), "phong"), f"key {key.upper()} again: {term} on")
    w.key("bracketleft", "bracketleft")
    w.wait_image(headless(scene_text(p=10.0), "phong"), "key [ twice: p = 10")
    assert "p 10" in w.title()
    w.key("bracketright", "bracketright", "bracketright")
    w.wait_image(headless(scene_text(p=80.0), "phong"), "key ] three times: p = 80")
    w.key("bracketleft")
    for k, lights, label in ((1, LIGHTS[:1], "light 1/2 (directional)"), (2, LIGHTS[1:], "light 2/2 (point)"),
                             (3, LIGHTS, None)):
        w.key("l")
        w.wait_image(headless(scene_text(lights=lights), "phong"), f"key L x{k}")
        assert (label in w.title()) if label else ("light" not in w.title())
    w.key("h")
    w.wait_for(lambda: help_text() in w.stdout(), "H to print the key table")
    assert w.quit("Escape") == 0


def _project(points_eye: np.ndarray, projection: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    clip = np.c_[points_eye, np.ones(len(points_eye))] @ projection.T
    ndc = clip[:, :2] / clip[:, 3:4]
    return np.c_[(ndc[:, 0] + 1) / 2 * size[0], (1 - ndc[:, 1]) / 2 * size[1]]


def _segment_distance(pixels: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each pixel centre to the nearest of the segments a[i]–b[i] (shape: pixels)."""
    p = pixels[:, None, :]
    ab = (b - a)[None]
    t = np.clip(((p - a[None]) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-12), 0, 1)
    return np.linalg.norm(p - (a[None] + t[..., None] * ab), axis=-1).min(axis=1)


def _overlay_pixels(shot: np.ndarray, base: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    changed = np.argwhere(np.any(shot != base, axis=2))
    return changed[:, ::-1] + 0.5, shot[changed[:, 0], changed[:, 1]]


def _check_lines(shot, base, color, starts, ends, what: str) -> None:
    pixels, colors = _overlay_pixels(shot, base)
    assert len(pixels) > 50, f"{what}: only {len(pixels)} pixels changed"
    assert np.all(np.abs(colors.astype(int) - color).max(axis=1) <= 1), f"{what}: overlay pixels of other colours"
    far = _segment_distance(pixels, starts, ends) > 1.5
    assert far.mean() < 0.02, f"{what}: {far.sum()} of {len(pixels)} overlay pixels lie off the expected lines"
    start_hit = np.array([np.min(np.linalg.norm(pixels - s, axis=1)) <= 1.5 for s in starts])
    assert start_hit.mean() > 0.9, f"{what}: only {start_hit.mean():.0%} of the expected lines were drawn"


@pytest.mark.window
def test_wireframe_and_normals_show_the_normals_in_use(launch, headless, tmp_path) -> None:
    from shading_lab.draw_list import prepare
    from shading_lab.meshes import face_normals
    from shading_lab.window.overlays import NORMAL_COLOR, WIRE_COLOR, normal_length

    size = (200, 150)
    text = scene_text(size=size, subdivisions=1)
    w = launch(str(write(tmp_path / "scene.toml", text)), "--mode", "flat")
    base_flat = headless(text, "flat")
    w.wait_image(base_flat, "flat")
    draw_list = prepare(load_scene(tmp_path / "scene.toml"), mode="flat")
    item = draw_list.items[0]
    eye = np.c_[item.mesh.vertices, np.ones(len(item.mesh.vertices))] @ item.modelview.T
    eye = eye[:, :3]
    tri = eye[item.mesh.faces]
    normals, _ = face_normals(eye, item.mesh.faces)
    centers = tri.mean(axis=1)
    front = (normals * -centers).sum(axis=1) > 0
    length = normal_length(item)

    w.key("w")
    shot = w.wait_change(base_flat, "W to draw a wireframe")
    edges_a = np.concatenate([tri[front][:, i] for i in range(3)])
    edges_b = np.concatenate([tri[front][:, (i + 1) % 3] for i in range(3)])
    a, b = _project(edges_a, draw_list.projection, size), _project(edges_b, draw_list.projection, size)
    _check_lines(shot, base_flat, to_8bit(np.array(WIRE_COLOR)), a, b, "wireframe")
    w.key("w")
    w.wait_image(base_flat, "W again removes the wireframe")

    w.key("n")
    w.wait_change(base_flat, "N to draw normals")
    starts = _project(centers[front], draw_list.projection, size)
    ends = _project(centers[front] + length * normals[front], draw_list.projection, size)
    _check_lines(w.shot(), base_flat, to_8bit(np.array(NORMAL_COLOR)), starts, ends, "face normals in flat mode")

    w.key("4")
    base_phong = headless(text, "phong")
    vn = item.mesh.normals @ item.normal_matrix.T
    vn /= np.linalg.norm(vn, axis=1, keepdims=True)
    facing = (vn * -eye).sum(axis=1) > 0
    starts = _project(eye[facing], draw_list.projection, size)
    ends = _project(eye[facing] + length * vn[facing], draw_list.projection, size)
    w.wait_for(lambda: "· phong ·" in w.title(), "key 4")
    time.sleep(0.4)
    _check_lines(w.shot(), base_phong, to_8bit(np.array(NORMAL_COLOR)), starts, ends, "vertex normals in Phong mode")
    assert w.quit("q") == 0


@pytest.mark.window
def test_compare_view_and_numbered_screenshots(launch, headless, tmp_path) -> None:
    from PIL import Image

    w = launch(str(write(tmp_path / "scene.toml", scene_text())))
    w.wait_image(headless(scene_text(), "phong"), "phong at start")
    w.key("c")
    quad = [headless(scene_text(), m, size=(80, 60)) for m in ("ambient", "flat", "gouraud", "phong")]
    expected = np.concatenate([np.concatenate(quad[:2], axis=1), np.concatenate(quad[2:], axis=1)], axis=0)
    w.wait_image(expected, "C: ambient, flat / Gouraud, Phong in a 2 x 2 grid")
    assert "· compare (ambient flat / gouraud phong) ·" in w.title()

    (tmp_path / "shading-lab-0001.png").write_bytes(b"not yours")
    w.key("p")
    saved = w.wait_for(lambda: (tmp_path / "shading-lab-0002.png").exists() and "saved" in w.stdout()
                       and tmp_path / "shading-lab-0002.png", "P to save shading-lab-0002.png")
    assert np.array_equal(np.asarray(Image.open(saved).convert("RGB")), w.shot())
    assert (tmp_path / "shading-lab-0001.png").read_bytes() == b"not yours"
    w.key("c", "p")
    third = w.wait_for(lambda: (tmp_path / "shading-lab-0003.png").exists() and w.stdout().count("saved") == 2
                       and tmp_path / "shading-lab-0003.png", "a second P to save shading-lab-0003.png")
    w.wait_image(headless(scene_text(), "phong"), "C again: back to one view")
    assert np.array_equal(np.asarray(Image.open(third).convert("RGB")), w.shot())
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]
    assert w.quit() == 0


@pytest.mark.window
def test_live_shader_editing_keeps_the_last_good_program(launch, headless, tmp_path) -> None:
    shaders = tmp_path / "shaders"
    shutil.copytree(SHADER_DIR, shaders)
    original = {name: (shaders / name).read_text() for name in ("phong.frag", "lighting.glsl")}
    w = launch(str(write(tmp_path / "scene.toml", scene_text())), "--shaders", str(shaders))
    w.wait_image(headless(scene_text(), "phong"), "phong at start")

    magenta = re.sub(r"frag_color = vec4\(shade\(.*\);", "frag_color = vec4(1.0, 0.0, 1.0, 1.0);", original["phong.frag"])
    assert magenta != original["phong.frag"]
    magenta_img = headless(scene_text(), "phong", shader_dir=_with(tmp_path / "good", {"phong.frag": magenta}))
    assert np.abs(magenta_img.astype(int) - headless(scene_text(), "phong")).max() > TOLERANCE
    written = time.monotonic()
    write(shaders / "phong.frag", magenta)
    w.wait_image(magenta_img, "a valid edit of phong.frag")
    took = time.monotonic() - written
    assert took < 1.0, f"the edit took {took:.2f} s to show"

    lines = original["lighting.glsl"].splitlines()
    bad_line = next(i for i, line in enumerate(lines, 1) if "vec3 ambient_term()" in line) + 1
    lines.insert(bad_line - 1, "    this is not GLSL;")
    write(shaders / "lighting.glsl", "\n".join(lines) + "\n")
    w.wait_for(lambda: f"shaders/lighting.glsl:{bad_line}" in w.stderr(), f"the error at lighting.glsl:{bad_line}")
    assert "Traceback" not in w.stderr()
    time.sleep(0.5)
    w.wait_image(magenta_img, "a broken lighting.glsl keeps the last good program", timeout=0.5)
    w.key("1")
    w.wait_for(lambda: "· ambient ·" in w.title() and "shader error" in w.title(), "key 1 to ask for ambient")
    w.wait_image(magenta_img, "ambient cannot build either: the last good program stays", timeout=0.5)

    write(shaders / "lighting.glsl", original["lighting.glsl"])
    write(shaders / "phong.frag", original["phong.frag"])
    w.wait_image(headless(scene_text(), "ambient"), "the fixed shaders restore the picture (ambient, as asked)")
    assert "shader error" not in w.title()
    w.key("4")
    w.wait_image(headless(scene_text(), "phong"), "and Phong with the original shaders")
    assert w.quit() == 0


def _with(folder: Path, files: dict[str, str]) -> Path:
    """A copy of the shipped shaders with some files replaced."""
    shutil.copytree(SHADER_DIR, folder)
    for name, text in files.items():
        write(folder / name, text)
    return folder


@pytest.mark.window
def test_live_scene_and_mesh_editing_and_r(launch, headless, tmp_path) -> None:
    octahedron = "".join(f"v {x} {y} {z}\n" for x, y, z in
                         ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)))
    faces = "f 1 3 5\nf 3 2 5\nf 2 4 5\nf 4 1 5\nf 3 1 6\nf 2 3 6\nf 4 2 6\nf 1 4 6\n"
    write(tmp_path / "octa.obj", octahedron + faces)
    extra = '[[objects]]\nmesh = "octa.obj"\nnormals = "face"\nscale = 0.5\ntranslate = [1.1, 0.6, 0.0]\n'
    text = scene_text(extra=extra)
    scene = write(tmp_path / "scene.toml", text)
    w = launch(str(scene), env={"SHADING_LAB_SHADER_DIR": str(_with(tmp_path / "env-shaders", {}))})
    w.wait_image(headless(text), "scene with a mesh at start")

    edited = text.replace("kd = [0.7, 0.45, 0.2]", "kd = [0.2, 0.45, 0.7]")
    expected = headless(edited)
    written = time.monotonic()
    write(scene, edited)
    w.wait_image(expected, "an edit of the scene file")
    took = time.monotonic() - written
    assert took < 1.0, f"the scene edit took {took:.2f} s to show"

    write(scene, edited.replace("shininess = 40.0", 'shininess = "shiny"'))
    w.wait_for(lambda: "shininess" in w.stderr() and "scene.toml" in w.stderr(), "the scene error message")
    assert "Traceback" not in w.stderr()
    time.sleep(0.5)
    w.wait_image(headless(edited), "a broken scene keeps the last good scene", timeout=0.5)
    write(scene, edited)
    w.wait_image(headless(edited), "the fixed scene")

    before = headless(edited)
    write(tmp_path / "octa.obj", octahedron.replace("v 0 0 1", "v 0 0 1.8") + faces)
    after = headless(edited)
    assert np.abs(after.astype(int) - before).max() > TOLERANCE
    w.wait_image(after, "an edit of the mesh file")

    write(tmp_path / "octa.obj", "v 0 0 nan\nf 1 2 3\n")
    w.wait_for(lambda: "octa.obj: could not be read" in " ".join(w.stderr().split()), "the broken mesh's message")
    w.key("3")
    time.sleep(0.5)
    assert w.proc.poll() is None, f"a broken mesh must not close the window:\n{w.stderr()}"
    w.wait_image(after, "a broken mesh keeps the last picture", timeout=0.5)
    reloads = w.stdout().count("reloaded")
    write(tmp_path / "octa.obj", octahedron.replace("v 0 0 1", "v 0 0 1.8") + faces)
    w.wait_for(lambda: w.stdout().count("reloaded") > reloads, "the reload of the fixed mesh")
    w.key("4")
    w.wait_image(after, "the fixed mesh")

    stat = scene.stat()
    unseen = edited.replace("kd = [0.2, 0.45, 0.7]", "kd = [0.5, 0.65, 0.3]")
    assert len(unseen) == len(edited)
    seen = headless(edited)
    assert np.abs(headless(unseen).astype(int) - seen).max() > TOLERANCE
    write(scene, unseen)
    os.utime(scene, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    time.sleep(1.0)
    if np.abs(w.shot().astype(int) - seen).max() > TOLERANCE:
        pytest.fail("the watcher saw an edit with the same size and mtime; this test of R needs an edit "
                    "that only R can see", pytrace=False)
    w.key("r")
    w.wait_image(headless(unseen), "R reloads what the watcher cannot see")
    assert w.quit() == 0


@pytest.mark.window
def test_mouse_orbits_pans_and_zooms(launch, headless, tmp_path) -> None:
    text = scene_text(size=(200, 150), subdivisions=4)
    w = launch(str(write(tmp_path / "scene.toml", text)))
    start = headless(text, "phong")
    w.wait_image(start, "phong at start")
    background = np.array(to_8bit(np.array([0.1, 0.1, 0.12])))

    def disc(img: np.ndarray) -> tuple[float, float, float]:
        ys, xs = np.nonzero(np.any(img != background, axis=2))
        return xs.mean(), ys.mean(), math.sqrt(len(xs) / math.pi)

    x0, y0, r0 = disc(start)
    w.mouse("mousemove", "100", "75", "mousedown", "1", "mousemove", "130", "75", "mousemove", "150", "75", "mouseup", "1")
    moved = w.wait_change(start, "a left drag to orbit", by=40)
    assert math.isclose(disc(moved)[2], r0, rel_tol=0.02), "orbiting changed the distance to the target"
    w.mouse("mousemove", "150", "75", "mousedown", "1", "mousemove", "120", "75", "mousemove", "100", "75", "mouseup", "1")
    w.wait_image(start, "dragging back orbits back")

    d = math.dist((0.0, 0.5, 3.6), (0.0, 0.0, 0.0)) / 0.81
    expected_ratio = math.sqrt(0.81 ** 2 * d * d - 1) / math.sqrt(d * d - 1)
    w.mouse("click", "5", "click", "5")
    w.wait_for(lambda: math.isclose(disc(w.shot())[2] / r0, expected_ratio, rel_tol=0.01),
               f"two wheel steps back to zoom out by {expected_ratio:.3f}")

    # The sphere's centre follows the cursor; its outline's centroid moves sec²(angular radius) times as far.
    stretch = 1.0 / (1.0 - 1.0 / (d * d))
    w.mouse("mousemove", "100", "75", "mousedown", "3", "mousemove", "110", "80", "mousemove", "120", "85", "mouseup", "3")
    w.wait_for(lambda: abs(disc(w.shot())[0] - x0 - 20 * stretch) < 0.5,
               f"a right drag of (20, 10) px to pan the sphere by {20 * stretch:.2f} px")
    x1, y1, _ = disc(w.shot())
    assert abs(y1 - y0 - 10 * stretch) < 0.5, (x1 - x0, y1 - y0)
    assert w.quit() == 0


@pytest.mark.window
def test_resize_size_flag_gamma_and_q(launch, headless, tmp_path) -> None:
    text = scene_text(gamma=2.2)
    w = launch(str(write(tmp_path / "scene.toml", text)), "--size", "96x80", "--mode", "gouraud")
    assert w.shot().shape == (80, 96, 3)
    w.wait_image(headless(text, "gouraud", size=(96, 80)), "--size 96x80 with gamma 2.2")
    w.xdotool("windowsize", w.wid, "200", "100")
    w.wait_image(headless(text, "gouraud", size=(200, 100)), "resized to 200x100 (aspect 2:1)")
    assert w.quit("q") == 0
