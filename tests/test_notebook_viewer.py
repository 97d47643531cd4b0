"""The notebook viewer without a browser, as jupyter-rfb's own tests drive a widget: events in through
`handle_event` (the dicts the browser sends), frames out through `get_frame()`, `snapshot()` and the messages
the widget sends; every frame is checked against an independent headless render (`shading_lab.render` of
`session.shown()`, quantized as `render`'s PNG) of the same state, within 2/255."""

from __future__ import annotations

import asyncio
import base64
import io
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from shading_lab import render
from shading_lab.image import to_8bit
from shading_lab.modes import names as mode_names
from shading_lab.notebook.events import BROWSER_TO_GLFW, CONTROL, key_action
from shading_lab.scene import load_scene
from shading_lab.window import camera as moves
from shading_lab.window.keys import bindings
from shading_lab.window.overlays import WIRE_COLOR
from shading_lab.window.panels import panels

ROOT = Path(__file__).resolve().parents[1]
TEAPOT = ROOT / "scenes" / "teapot.toml"
SIZE = (160, 120)
TOLERANCE = 2


def headless(scene, size) -> np.ndarray:
    """The independent check: the one-call API's float render of the scene, quantized as the PNG writer does."""
    return to_8bit(render(scene, size=size), scene.render.gamma)


def assert_matches(frame: np.ndarray, expected: np.ndarray) -> None:
    assert frame.dtype == np.uint8 and frame.shape == expected.shape, (frame.shape, expected.shape)
    worst = int(np.abs(frame.astype(int) - expected.astype(int)).max())
    assert worst <= TOLERANCE, f"frame differs from the headless render by {worst}/255"


def assert_shows_session(viewer) -> np.ndarray:
    frame = viewer.get_frame()
    assert_matches(frame, headless(viewer.session.shown(), viewer.size))
    return frame


def pointer(kind: str, x: float, y: float, button: int = 1, modifiers: tuple = ()) -> dict:
    return {"type": kind, "x": x, "y": y, "button": button, "buttons": (button,) if kind != "pointer_up" else (),
            "modifiers": modifiers, "ntouches": 0, "touches": {}, "timestamp": 0.0}


def drag(viewer, start, end, button: int = 1, modifiers: tuple = ()) -> None:
    viewer.handle_event(pointer("pointer_down", *start, button, modifiers))
    viewer.handle_event(pointer("pointer_move", *end, button, modifiers))
    viewer.handle_event(pointer("pointer_up", *end, button, modifiers))


@pytest.fixture
def viewer():
    from shading_lab.notebook import Viewer

    v = Viewer(TEAPOT, size=SIZE)
    yield v
    v.close()


def test_pointer_wheel_and_keys_move_the_view_and_each_frame_is_the_headless_render(viewer):
    file_camera = load_scene(TEAPOT).camera
    frames = [assert_shows_session(viewer)]
    drag(viewer, (40, 60), (70, 50))
    assert viewer.session.camera == moves.orbit(file_camera, 30, -10)
    frames.append(assert_shows_session(viewer))
    before = viewer.session.camera
    drag(viewer, (50, 50), (60, 58), button=2)
    assert viewer.session.camera == moves.pan(before, 10, 8, SIZE[1])
    frames.append(assert_shows_session(viewer))
    before = viewer.session.camera
    drag(viewer, (50, 50), (45, 50), modifiers=("Shift",))
    assert viewer.session.camera == moves.pan(before, -5, 0, SIZE[1])
    frames.append(assert_shows_session(viewer))
    before = viewer.session.camera
    viewer.handle_event({"type": "wheel", "x": 5, "y": 5, "dx": 0, "dy": -100, "buttons": (), "modifiers": ()})
    assert viewer.session.camera == moves.zoom(before, 1)
    frames.append(assert_shows_session(viewer))
    for key, check in (("2", lambda s: s.mode == "flat"), ("Tab", lambda s: s.mode == "gouraud"),
                       ("b", lambda s: s.specular == "blinn"), ("[", lambda s: s.p_steps == -1),
                       ("]", lambda s: s.p_steps == 0), ("]", lambda s: s.p_steps == 1),
                       ("a", lambda s: "ambient" not in s.terms), ("l", lambda s: s.light == 0)):
        viewer.handle_event({"type": "key_down", "key": key, "modifiers": (), "timestamp": 0.0})
        assert check(viewer.session.state), (key, viewer.session.state)
        frames.append(assert_shows_session(viewer))
    viewer.handle_event({"type": "resize", "width": 120, "height": 90, "pwidth": 120, "pheight": 90, "ratio": 1.0})
    assert viewer.size == (120, 90)
    frames.append(assert_shows_session(viewer))
    unchanged = [i for i in range(1, len(frames))
                 if frames[i].shape == frames[i - 1].shape and np.array_equal(frames[i], frames[i - 1])]
    assert not unchanged, f"events {unchanged} did not change the frame"


def test_every_session_key_of_the_table_is_reached_from_its_browser_name():
    typed = {"TAB": "Tab", "ESCAPE": "Escape", "LEFT_BRACKET": "[", "RIGHT_BRACKET": "]"}
    assert all(BROWSER_TO_GLFW[browser] == glfw for glfw, browser in typed.items())
    for binding in bindings():
        for key in binding.keys:
            control = key.startswith(CONTROL)
            key = key[len(CONTROL):] if control else key
            browser = typed.get(key, key.lower())
            assert key_action(browser, ("Control",) if control else ()) == binding.action, (key, browser)
    assert key_action("Tab") == "next_mode" and key_action("[") == "halve_p" and key_action("1") == "mode_ambient"
    assert key_action("F7") is None
    assert key_action("b", ("Control",)) is None, "Ctrl+B is not B"
    assert key_action("b", ("Shift",)) == "toggle_blinn"


def test_overlays_and_the_comparison_grid_draw_headless(viewer):
    plain = viewer.get_frame()
    viewer.press("w")
    wired = viewer.get_frame()
    wire = np.round(np.array(WIRE_COLOR) * 255).astype(int)
    assert (np.abs(wired.astype(int) - wire).max(axis=2) <= 1).sum() > 100, "no wireframe pixels"
    viewer.press("w")
    viewer.press("n")
    assert not np.array_equal(viewer.get_frame(), plain)
    viewer.press("n")
    assert np.array_equal(viewer.get_frame(), plain)
    viewer.press("c")
    grid = viewer.get_frame()
    shown = viewer.session.shown()
    for mode, (x, y, w, h) in panels(SIZE, True, viewer.session.state.mode):
        top = SIZE[1] - y - h
        assert_matches(grid[top:top + h, x:x + w], headless(shown.with_render(mode=mode), (w, h)))


def test_frames_are_sent_as_jupyter_rfb_sends_them_and_the_last_is_lossless(viewer):
    sent: list[tuple[dict, list]] = []
    viewer.send = lambda msg, buffers: sent.append((msg, buffers))
    viewer._has_visible_views = True  # as the browser's view reports once it is on screen

    async def interact():
        viewer.request_draw()
        await asyncio.sleep(0.05)
        drag(viewer, (20, 20), (60, 30))
        await asyncio.sleep(0.05)
        viewer._frame_feedback = {"index": len(sent), "timestamp": 0.0, "localtime": 0.0}
        await asyncio.sleep(0.6)

    asyncio.run(interact())
    kinds = [msg["mimetype"] for msg, _ in sent]
    assert kinds[0] == "image/jpeg" and kinds[-1] == "image/png", kinds
    last = np.asarray(Image.open(io.BytesIO(sent[-1][1][0])).convert("RGB"))
    assert_matches(last, headless(viewer.session.shown(), SIZE))
    assert viewer.session.camera != load_scene(TEAPOT).camera
    assert_matches(viewer.snapshot().data, last)


def test_a_saved_notebook_keeps_a_png_snapshot_of_the_current_frame(viewer):
    viewer.press("3")
    bundle = viewer._repr_mimebundle_()
    data = bundle[0] if isinstance(bundle, tuple) else bundle
    assert data["application/vnd.jupyter.widget-view+json"]["model_id"] == viewer.box.model_id
    src = data["text/html"].split("src='data:image/png;base64,")[1].split("'")[0]

    png = np.asarray(Image.open(io.BytesIO(base64.b64decode(src))).convert("RGB"))
    assert_matches(png, headless(viewer.session.shown(), SIZE))


def test_controls_change_the_frame(viewer):
    c = viewer.controls
    c.mode.value = "gouraud"
    assert viewer.session.state.mode == "gouraud"
    assert_shows_session(viewer)
    c.specular.value = "blinn"
    c.terms["specular"].value = False
    assert viewer.session.state.specular == "blinn" and viewer.session.state.terms == ("ambient", "diffuse")
    assert_shows_session(viewer)
    c.terms["specular"].value = True
    c.p_steps.value = 2
    assert_shows_session(viewer)
    c.light.value = 1
    assert viewer.session.shown().lights == (viewer.session.edited.lights[1],)
    assert_shows_session(viewer)
    c.edit_light.value = 1
    c.fields["lights[1].color"].value = "0.1, 1, 0.2"
    assert viewer.session.edited.lights[1].color == (0.1, 1.0, 0.2)
    c.fields["lights[1].position"].value = "1, 1, 2"
    assert viewer.session.edited.lights[1].position == (1.0, 1.0, 2.0)
    frame = assert_shows_session(viewer)
    c.fields["objects[0].material.shininess"].value = "7"
    c.fields["objects[0].material.kd"].value = "0.9, 0.2, 0.2"
    material = viewer.session.edited.objects[0].material
    assert material.shininess == 7.0 and material.kd == (0.9, 0.2, 0.2)
    assert not np.array_equal(assert_shows_session(viewer), frame)
    expected = load_scene(TEAPOT).with_values({"lights[1].color": [0.1, 1, 0.2], "lights[1].position": [1, 1, 2],
                                               "objects[0].material.shininess": 7 * 4,
                                               "objects[0].material.kd": [0.9, 0.2, 0.2]})
    expected = replace(expected, lights=(expected.lights[1],)).with_render(mode="gouraud", specular="blinn")
    assert_matches(viewer.get_frame(), headless(expected, SIZE))
    c.duplicate.click()
    assert len(viewer.session.edited.lights) == 4 and len(c.light.options) == 5
    c.remove.click()
    assert len(viewer.session.edited.lights) == 3
    c.add.click()
    assert len(viewer.session.edited.lights) == 4 and viewer.session.edited.lights[3].type == "point"
    c.edit_light.value = 3
    c.light_type.value = "spot"
    spot = viewer.session.edited.lights[3]
    assert spot.type == "spot" and spot.position == (2.0, 2.0, 2.0)
    assert "lights[3].cutoff" in c.fields and c.fields["lights[3].cutoff"] in c._light_box.children
    c.light.value = 3
    assert_shows_session(viewer)


@pytest.mark.parametrize("key,text,word", [("objects[0].material.shininess", "-5", "shininess"),
                                           ("objects[0].material.ka", "1, 2", "ka"),
                                           ("lights[0].direction", "0, 0, 0", "direction"),
                                           ("lights[0].color", "bright", "color")])
def test_a_refused_control_value_changes_nothing_and_says_why(viewer, key, text, word):
    c = viewer.controls
    edited, frame = viewer.session.edited, viewer.get_frame()
    field = c.fields[key]
    before = field.value
    field.value = text
    assert viewer.session.edited == edited
    assert field.value == before, "the refused field shows the session's value again"
    assert word in c.message.value and "viewer" in c.message.value, c.message.value
    assert np.array_equal(viewer.get_frame(), frame)


def test_a_gamma_scene_is_quantized_as_its_png(viewer):
    from shading_lab.notebook import Viewer

    scene = load_scene(TEAPOT).with_values({"render.gamma": 2.2})
    v = Viewer(scene, size=SIZE, mode="flat")
    try:
        frame = v.get_frame()
        assert_matches(frame, headless(scene.with_render(mode="flat"), SIZE))
        assert not np.array_equal(frame, viewer.get_frame())
    finally:
        v.close()


def test_without_the_notebook_extra_the_viewer_names_it():
    code = ("import sys; sys.modules['jupyter_rfb'] = None\n"
            "from shading_lab.errors import LabError\n"
            "try:\n    from shading_lab.notebook import Viewer\nexcept LabError as e:\n    print(e)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert "pip install 'shading-lab[notebook]'" in out.stdout, out.stdout + out.stderr
    assert "Traceback" not in out.stderr


def test_every_mode_opens(viewer):
    for key, name in zip("1234", mode_names()):
        viewer.press(key)
        assert viewer.session.state.mode == name
        assert_shows_session(viewer)


def test_e_shows_the_window_error_view_and_the_reference_map_arrives_on_the_loop(viewer):
    plain = viewer.get_frame()
    viewer.press("3")
    viewer.press("e")  # the teapot has no exact surface: E starts against Phong, with a note
    assert viewer.session.state.error == "phong" and "no exact surface" in viewer.controls.message.value
    assert not np.array_equal(viewer.get_frame(), plain)
    viewer.press("e")
    viewer.press("e")
    assert viewer.session.state.error is None
    viewer.press("4")
    viewer.press("e")  # in Phong mode not against Phong itself (a map of zeros): the reference's map
    assert viewer.session.state.error == "reference"
    drawn: list = []
    viewer.send = lambda msg, buffers: drawn.append(msg) if msg["mimetype"] == "image/jpeg" else None
    viewer._has_visible_views = True

    async def wait_for_the_map():
        viewer.changed(controls=False)
        for _ in range(600):
            await asyncio.sleep(0.05)
            viewer._frame_feedback = {"index": viewer._rfb_frame_index, "timestamp": 0.0, "localtime": 0.0}
            if len(drawn) >= 2:
                return

    asyncio.run(wait_for_the_map())
    assert len(drawn) >= 2, "the reference map's arrival did not draw again"
    viewer.press("e")
    assert viewer.session.state.error is None
    assert np.array_equal(viewer.get_frame(), plain)


def test_r_reads_the_meshes_again_and_keeps_the_last_good_scene(tmp_path):
    """R in the notebook is the window's R (`Session.reload_file`): an edited mesh file is read again, and a
    scene whose mesh no longer draws leaves the last good scene with the message."""
    from shading_lab.meshes import clear_mesh_cache
    from shading_lab.notebook import Viewer

    mesh = tmp_path / "tri.obj"
    mesh.write_text("v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n")
    scene = tmp_path / "scene.toml"
    scene.write_text(TEAPOT.read_text().replace('primitive = "teapot"\nsubdivisions = 8', 'mesh = "tri.obj"'))
    clear_mesh_cache()
    v = Viewer(scene, size=SIZE)
    try:
        before = assert_shows_session(v)
        mesh.write_text("v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3\nf 1 3 4\n")
        v.handle_event({"type": "key_down", "key": "r", "modifiers": (), "timestamp": 0.0})
        after = assert_shows_session(v)
        assert np.abs(after.astype(int) - before).max() > 40, "the edited mesh was not read again"
        mesh.write_text("v 0 0 0\nf 1 2 3\n")
        shown = v.session.shown()
        v.handle_event({"type": "key_down", "key": "r", "modifiers": (), "timestamp": 0.0})
        assert v.session.shown() == shown and "keeping the last good scene" in v.controls.message.value
        assert_matches(v.get_frame(), after)
    finally:
        v.close()
        clear_mesh_cache()


def test_each_light_type_gets_a_field_for_every_key_the_scene_file_gives_it(viewer):
    from shading_lab.scene.schema import light_keys

    for index, light in enumerate(viewer.session.edited.lights):
        viewer.controls.edit_light.value = index
        shown = [field.description for field in viewer.controls._light_box.children]
        assert shown == list(light_keys(light.type)[1:]), (light.type, shown)
    assert "attenuation" in shown  # the teapot's last light is a spot
