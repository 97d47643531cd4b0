"""The playground: the ImGui panel driven with real X input under the suite's Xvfb, Ctrl+S scenes, PNG metadata,
light markers, and the plain parts (TOML writer, HUD words and geometry, HiDPI arithmetic, program reuse).

The window runs under tests/support/panel_rects.py (its Gui subclassed to write the panel's rectangles), so the
test knows where each control is; every expected image is a headless render of scene text the test wrote or of
the file the window saved, compared outside the panel's rectangle.
"""

from __future__ import annotations

import json
import math
import re
import time
from pathlib import Path

import numpy as np
import pytest

from shading_lab.errors import SceneError
from shading_lab.image import to_8bit
from shading_lab.scene import load_scene
from shading_lab.scene.edit import to_data
from shading_lab.scene.write import scene_toml
from shading_lab.window.session import Session

from support.window import LIGHTS, TOLERANCE, Rects, beside, on_screen, scene_text, shading_lab_command, write

ROOT = Path(__file__).resolve().parent.parent
SIZE = (700, 400)
RIGHT = ("position = [0.0, 0.5, 3.6]\ntarget = [0.0, 0.0, 0.0]", "position = [-1.2, 0.5, 3.6]\ntarget = [-1.2, 0.0, 0.0]")
"""The camera moved so the sphere sits right of the panel."""


POINT = (-0.8, 0.45, 1.8)
LIGHTS_IN_VIEW = (LIGHTS[0], LIGHTS[1].replace("[2.0, 1.5, 2.0]", "[%g, %g, %g]" % POINT))


def playground_text(**kw) -> str:
    text = scene_text(size=SIZE, subdivisions=3, lights=LIGHTS_IN_VIEW, **kw)
    assert RIGHT[0] in text
    return text.replace(*RIGHT)


# ------------------------------------------------------------------------------------------------
# Plain units


@pytest.mark.parametrize("name", ["teapot.toml", "spotlight.toml", "torus.toml"])
def test_saved_scene_text_loads_back_to_the_session_scene(name: str, tmp_path: Path) -> None:
    path = ROOT / "scenes" / name
    if not path.is_file():
        pytest.fail(f"scenes/{name} is missing")
    session = Session(load_scene(path))
    session.do("double_p")
    session.do("toggle_blinn")
    session.set_value("ambient.color", [0.25, 0.125, 0.5])
    session.add_light({"type": "spot", "position": [1, 2, 3], "direction": [0, -1, 0], "cutoff": 20.0})
    saved = session.saved()
    out = tmp_path / "sub" / "copy.toml"
    out.parent.mkdir()
    out.write_text(scene_toml(saved, out.parent, "a comment\nof two lines"))
    assert to_data(load_scene(out)) == to_data(saved)


def test_saved_mesh_paths_are_relative_to_the_new_file(tmp_path: Path) -> None:
    import tomllib

    (tmp_path / "meshes").mkdir()
    write(tmp_path / "meshes" / "tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    scene = load_scene(write(tmp_path / "s.toml", scene_text(extra='[[objects]]\nmesh = "meshes/tri.obj"\n')))
    (tmp_path / "out").mkdir()
    text = scene_toml(scene, tmp_path / "out")
    assert tomllib.loads(text)["objects"][1]["mesh"] == "../meshes/tri.obj"
    assert to_data(load_scene(write(tmp_path / "out" / "copy.toml", text))) == to_data(scene)


def test_toml_writer_quotes_keys_and_strings_and_refuses_nan() -> None:
    import tomllib

    from shading_lab.scene.write import to_toml

    data = {"a": [], "odd key": 'say "hi"\n', "t": {"x": [1, 2.5, True], "deep": {"y": "z"}},
            "arr": [{"n": 1, "sub": {"m": 2}}, {"n": 3}]}
    assert tomllib.loads(to_toml(data)) == data
    with pytest.raises(ValueError):
        to_toml({"x": math.nan})


def test_save_as_is_numbered_and_never_overwrites(tmp_path: Path) -> None:
    from shading_lab.window.screenshot import save_scene_as

    scene = tmp_path / "demo.toml"
    scene.write_text("x")
    (tmp_path / "demo-edited-2.toml").write_text("mine")
    first, second = save_scene_as(scene, "a = 1\n"), save_scene_as(scene, "a = 2\n")
    assert (first.name, second.name) == ("demo-edited-3.toml", "demo-edited-4.toml")
    assert (tmp_path / "demo-edited-2.toml").read_text() == "mine" and first.read_text() == "a = 1\n"


def test_cached_glyph_text_matches_pillow_and_the_hud_counts_lights(tmp_path: Path) -> None:
    """The error view's legend text, put together from cached glyphs, is Pillow's text to one level, as wide;
    the HUD says how many lights it shows."""
    from PIL import Image, ImageDraw

    from shading_lab.image import font_of
    from shading_lab.window.glyphs import draw_text, text_width
    from shading_lab.window.hud import status_parts

    text = "gouraud vs truth: RMSE 7.00  max 63.70  silhouette 49 px"
    ours = np.full((16, 300, 3), 24, np.uint8)
    draw_text(ours, (3, 2), text, 10, (235, 235, 235))
    pillow = Image.new("RGB", (300, 16), (24, 24, 24))
    ImageDraw.Draw(pillow).text((3, 2), text, fill=(235, 235, 235), font=font_of(10))
    assert np.abs(ours.astype(int) - np.asarray(pillow)).max() <= 1
    assert (ours > 100).sum() > 200
    assert text_width(text, 10) == font_of(10).getlength(text)
    cut = np.full((16, 40, 3), 24, np.uint8)
    draw_text(cut, (-5, -3), text, 10, (235, 235, 235))  # off the sheet's edges: cut, no error
    session = Session(load_scene(write(tmp_path / "s.toml", scene_text())))
    assert "all 2 lights" in status_parts(session, 10, 60.0, long=True)
    session.remove_light(1)
    assert "1 light" in status_parts(session, 10, 60.0, long=True)


def test_panel_helpers_retype_lights_and_split_intensity() -> None:
    from shading_lab.window.controls import hue_and_intensity, retyped_light

    spot = retyped_light({"type": "directional", "color": [0.5, 0.5, 0.5], "direction": [0, -1, 0]}, "spot")
    assert spot["type"] == "spot" and spot["direction"] == [0, -1, 0] and spot["color"] == [0.5, 0.5, 0.5]
    assert {"position", "attenuation", "cutoff", "exponent"} <= set(spot)
    assert set(retyped_light(spot, "directional")) == {"type", "color", "direction"}
    assert hue_and_intensity([2.0, 1.0, 0.0]) == ([1.0, 0.5, 0.0], 2.0)
    assert hue_and_intensity([0.0, 0.0, 0.0])[1] == 0.0


def test_hidpi_scale_maps_window_units_to_framebuffer_pixels() -> None:
    from shading_lab.window.hud import framebuffer_scale, quadrant_labels
    from shading_lab.window.imgui_gl import scissor_box
    from shading_lab.window.panels import panels

    assert framebuffer_scale((640, 360), (1280, 720)) == (2.0, 2.0)
    assert framebuffer_scale((0, 0), (10, 10)) == (1.0, 1.0)
    # An ImGui clip rect in window units (y down) → a GL scissor box in framebuffer pixels (y up).
    assert scissor_box((10.0, 20.0, 110.0, 70.0), (2.0, 2.0), 720) == (20, 580, 200, 100)
    labels = quadrant_labels(panels((1280, 720), True, "phong"), 720, (2.0, 2.0))
    assert [rect for _, rect in labels] == [(0, 0, 320, 180), (320, 0, 640, 180), (0, 180, 320, 360),
                                           (320, 180, 640, 360)]
    assert [text for text, _ in labels] == ["ambient", "flat", "Gouraud", "Phong"]


def test_a_dragged_point_follows_the_cursor(tmp_path: Path) -> None:
    from shading_lab.draw_list import prepare
    from shading_lab.window.camera import drag_point

    scene = load_scene(write(tmp_path / "s.toml", scene_text(size=(200, 100))))
    draw_list = prepare(scene, size=(200, 100))

    for point in ((0.3, 0.2, 0.1), (2.0, 1.5, 2.0), (-1.0, 0.0, -2.0)):
        moved = drag_point(scene.camera, point, 12.0, -7.0, 100)
        shift = on_screen(draw_list, moved, (200, 100)) - on_screen(draw_list, point, (200, 100))
        assert np.allclose(shift, (12.0, -7.0), atol=1e-9)


def test_light_markers_project_where_the_renderer_projects(tmp_path: Path) -> None:
    from shading_lab.draw_list import prepare
    from shading_lab.window.hud import light_markers

    scene = load_scene(write(tmp_path / "s.toml", scene_text(size=(200, 100))))
    markers = light_markers(scene, (100, 50), (200, 100))
    assert [m.type for m in markers] == ["directional", "point"]
    draw_list = prepare(scene, size=(200, 100))
    expected = on_screen(draw_list, (2.0, 1.5, 2.0), (100, 50))
    assert np.allclose(markers[1].at, expected) and markers[1].arrow is None
    assert markers[0].at is None and np.allclose(markers[0].arrow[1], (50, 25), atol=0.6)


def test_comparison_view_markers_follow_each_quadrants_projection(tmp_path: Path) -> None:
    """In the comparison view every quadrant is its own projection of the scene (the quadrant's aspect), so each
    gets its own markers, placed where that quadrant's renderer projects the light (at a 2x framebuffer scale too)."""
    from shading_lab.draw_list import prepare
    from shading_lab.window.hud import panel_markers
    from shading_lab.window.panels import panels

    scene = load_scene(write(tmp_path / "s.toml", playground_text()))
    for scale in (1.0, 2.0):
        fb = (int(SIZE[0] * scale), int(SIZE[1] * scale))
        viewports = [v for _, v in panels(fb, True, "phong")]
        markers, height = panel_markers(scene, viewports, fb[1], (scale, scale))
        assert len(markers) == 2 * len(viewports) and height == viewports[0][3] / scale
        points = [m for m in markers if m.type == "point"]
        for (x, y, w, h), m in zip(viewports, points):
            x0, y0 = x / scale, (fb[1] - y - h) / scale
            expected = np.array([x0, y0]) + on_screen(prepare(scene, size=(w, h)), POINT, (w / scale, h / scale))
            assert np.allclose(m.at, expected), (m.at, expected)
            assert x0 <= m.at[0] < x0 + w / scale and y0 <= m.at[1] < y0 + h / scale


def test_only_feature_changes_build_programs(egl_renderer, tmp_path: Path, monkeypatch) -> None:
    """Dragging p re-uses the program and the mesh buffers; a light type or a term builds one program each."""
    import shading_lab.gpu.programs as gpu
    from shading_lab.draw_list import prepare
    from shading_lab.gpu.renderer import Renderer

    builds: list[int] = []
    real = gpu.compile_program
    monkeypatch.setattr(gpu, "compile_program", lambda *a, **k: builds.append(1) or real(*a, **k))
    session = Session(load_scene(write(tmp_path / "s.toml", scene_text(p=1.0))))
    egl_renderer.make_current()
    renderer = Renderer(ctx=egl_renderer.ctx)  # programs of its own, none built yet

    def draw() -> None:
        renderer.draw(prepare(session.shown(), size=(32, 24)))

    draw()
    assert len(builds) == 1
    meshes = renderer.gl_object_count()
    for p in np.geomspace(1.0, 1000.0, 12):
        session.set_value("objects[0].material.shininess", float(p))
        session.set_value("lights[1].position", [2.0, 1.5, float(p) / 500])
        draw()
    assert len(builds) == 1 and renderer.gl_object_count() == meshes
    session.set_value("lights[1]", {"type": "spot", "position": [2, 1.5, 2], "direction": [-1, -1, -1]})
    draw()
    session.set_view(terms=("ambient", "diffuse"))
    draw()
    assert len(builds) == 3
    renderer.release()


def test_a_refused_value_keeps_the_message_and_changes_nothing(tmp_path: Path) -> None:
    from shading_lab.window.controls import Controls

    session = Session(load_scene(write(tmp_path / "s.toml", scene_text())))
    controls = Controls()
    before = (session.edited, session.state)
    controls.set(session, "objects[0].material.shininess", -5.0)
    assert "shininess" in controls.message and "0 or more" in controls.message
    assert (session.edited, session.state) == before
    controls.set(session, "objects[0].material.shininess", 5.0)
    assert controls.message == "" and session.edited.objects[0].material.shininess == 5.0
    with pytest.raises(SceneError):
        session.set_value("camera.far", 0.001)


# ------------------------------------------------------------------------------------------------
# The real window with the panel


@pytest.mark.window
def test_panel_controls_with_real_input_and_save_as(launch, headless, tmp_path) -> None:
    from PIL import Image

    from shading_lab.window.screenshot import SCENE_KEY

    text = playground_text()
    scene = write(tmp_path / "scene.toml", text)
    rects = Rects(tmp_path / "rects.json")
    w = launch(str(scene), panel=True, rects=rects)
    w.wait_for(lambda: {"panel", "hud", "objects[0] p typed"} <= set(rects.get()), "the panel's rectangles")
    panel, hud = rects.get()["panel"], rects.get()["hud"]
    left = math.ceil(panel[2])
    start, framed = headless(text), beside(headless, text, left, SIZE)
    w.wait_image(framed, "the scene right of the panel, its background under it", ignore=[panel, hud])
    inside = w.shot()[int(panel[1]):int(panel[3]), int(panel[0]):int(panel[2])]
    assert (np.abs(inside.astype(int) - framed[int(panel[1]):int(panel[3]), int(panel[0]):int(panel[2])]) > 8).mean() > 0.2

    w.key("i")
    w.wait_for(lambda: "hud" not in rects.get(), "I to hide the HUD")
    w.wait_image(framed, "the HUD hidden, the panel beside the scene", ignore=[panel])
    w.key("g")
    w.wait_image(start, "G hides the panel: the whole window is the headless render")
    w.key("g")
    w.wait_for(lambda: "panel" in rects.get(), "G to show the panel again")

    # Typing into the p field: '1' and '0' are keys of the table (ambient mode), but not while a field has them.
    w.mouse("mousemove", *rects.centre("objects[0] p typed"), "click", "1")
    w.wait_for(lambda: "text input" in rects.get(), "the p field to take the keyboard")
    w.key("ctrl+a")
    w.xdotool("windowfocus", w.wid, "type", "--delay", "40", "100")
    w.key("Return")
    w.wait_image(beside(headless, playground_text(p=100.0), left, SIZE), "p = 100 typed into the field",
                 ignore=[panel])
    assert "· phong ·" in w.title() and "p 100 " in w.title()

    w.mouse("mousemove", *rects.centre("objects[0] p typed"), "click", "1")
    w.wait_for(lambda: "text input" in rects.get(), "the p field to take the keyboard again")
    w.key("ctrl+a")
    w.key("minus", "5")
    w.key("Return")
    w.wait_for(lambda: "message" in rects.get() and "refused" in w.stderr(), "the refusal of p = -5 in the panel")
    assert "shininess" in w.stderr() and "0 or more" in " ".join(w.stderr().split())
    time.sleep(0.3)
    w.wait_image(beside(headless, playground_text(p=100.0), left, SIZE), "a refused p changes nothing", timeout=1.0,
                 ignore=[rects.get()["panel"]])

    # The logarithmic p slider spans the lecture's 1 to 1000, its "wide p" box 0.1 to 10^6: a drag sets p where
    # ImGui's slider puts the cursor (grab 12 px, 2 px padding), p = lo * (hi / lo)^t. The camera does not orbit.
    def drag_p(t0: float, t1: float, lo: float, hi: float, what: str) -> None:
        x0, y0, x1, y1 = rects.get()["objects[0] p frame"]
        usable_min, usable = x0 + 2 + 6, (x1 - x0) - 4 - 12
        a, b, y = round(usable_min + t0 * usable), round(usable_min + t1 * usable), str(round((y0 + y1) / 2))
        w.mouse("mousemove", str(a), y, "mousedown", "1", "mousemove", str((a + b) // 2), y, "mousemove", str(b), y,
                "mouseup", "1")
        want = lo * (hi / lo) ** ((b - usable_min) / usable)
        w.wait_for(lambda: (m := re.search(r"· p ([\d.e+]+) ·", w.title()))
                   and abs(math.log10(float(m.group(1)) / want)) < 0.01, f"{what}: p = {want:.4g}")

    w.mouse("mousemove", *rects.centre("objects[0] wide p (0.1 to 10^6)", dx=1), "click", "1")
    time.sleep(0.3)
    drag_p(0.3, 0.5, 0.1, 1.0e6, "a drag on the wide p slider")
    w.mouse("mousemove", *rects.centre("objects[0] wide p (0.1 to 10^6)", dx=1), "click", "1")
    time.sleep(0.3)
    drag_p(0.6, 0.85, 1.0, 1000.0, "a drag on the lecture's p slider")
    (tmp_path / "scene-edited-1.toml").write_text("not yours")
    time.sleep(0.3)
    w.key("ctrl+s")
    saved = tmp_path / "scene-edited-2.toml"
    w.wait_for(lambda: f"saved {saved}" in w.stdout(), "Ctrl+S to save scene-edited-2.toml")
    assert (tmp_path / "scene-edited-1.toml").read_text() == "not yours"
    loaded = load_scene(saved)
    assert loaded.camera == load_scene(scene).camera, "the slider drag orbited the camera"
    area = (SIZE[0] - left, SIZE[1])
    assert loaded.objects[0].material.shininess > 100 and loaded.render.size == area, "not the picture's size"
    after = headless(saved.read_text())
    w.wait_image(beside(headless, saved.read_text(), left, SIZE), "the window right of the panel equals a headless "
                 "render of the saved scene", ignore=[rects.get()["panel"]])
    assert np.abs(after.astype(int) - headless(playground_text(p=100.0), size=area)).max() > TOLERANCE

    w.key("p")
    shot = w.wait_for(lambda: (tmp_path / "shading-lab-0001.png").exists() and "saved" in w.stdout().split(
        "scene-edited-2.toml")[-1] and tmp_path / "shading-lab-0001.png", "P to save a screenshot")
    png = Image.open(shot)
    assert png.size == area, "P saved more than the scene's area"
    assert np.abs(np.asarray(png.convert("RGB")).astype(int) - after).max() <= TOLERANCE, "P left the panel in"
    assert np.abs(headless(png.text[SCENE_KEY]).astype(int) - after).max() <= TOLERANCE
    assert "phong" in png.text["shading-lab:view"]
    after = headless(saved.read_text(), size=SIZE)

    # Light markers: M draws the point light where the renderer projects it.
    from shading_lab.draw_list import prepare

    draw_list = prepare(loaded, size=SIZE)
    px, py = on_screen(draw_list, POINT, SIZE)
    assert 0.05 * SIZE[0] < px < 0.95 * SIZE[0] and 0.05 * SIZE[1] < py < 0.95 * SIZE[1]
    w.key("g")
    w.wait_image(after, "G hides the panel before the markers")
    w.key("m")
    marked = w.wait_change(after, "M to draw the light markers")
    ys, xs = np.nonzero(np.abs(marked.astype(int) - after).max(axis=2) > 40)
    near = np.hypot(xs - px, ys - py) < 25
    assert near.sum() > 10, f"no marker around the point light at ({px:.0f}, {py:.0f})"
    # A left drag from the marker moves the light 30 px to the right on screen (parallel to the view plane).
    start_x, start_y = str(round(px)), str(round(py))
    w.mouse("mousemove", start_x, start_y, "mousedown", "1", "mousemove", str(round(px) + 10), start_y,
            "mousemove", str(round(px) + 30), start_y, "mouseup", "1")
    moved_shot = w.wait_change(marked, "dragging the point light's marker", by=TOLERANCE)
    w.key("m", "ctrl+s")
    third = tmp_path / "scene-edited-3.toml"
    w.wait_for(lambda: f"saved {third}" in w.stdout(), "Ctrl+S after the light drag")
    dragged = load_scene(third)
    assert dragged.camera == loaded.camera, "the marker drag orbited the camera"
    moved = on_screen(draw_list, dragged.lights[1].position, SIZE) - (px, py)
    assert np.allclose(moved, (30, 0), atol=0.01), moved
    w.wait_image(headless(third.read_text(), size=SIZE), "the light where it was dragged to")
    assert np.abs(moved_shot.astype(int) - marked).max() > TOLERANCE
    # Orbit away (a drag on the scene, clear of the panel and the markers, which M has hidden), then Home.
    x, y = str(SIZE[0] - 40), str(SIZE[1] // 3)
    w.mouse("mousemove", x, y, "mousedown", "1", "mousemove", str(SIZE[0] - 100), y, "mouseup", "1")
    w.wait_change(headless(third.read_text(), size=SIZE), "a drag on the scene orbits the camera", by=TOLERANCE)
    w.key("Home")
    w.wait_image(headless(third.read_text(), size=SIZE), "Home puts the camera back where the file has it")
    assert w.quit() == 0


@pytest.mark.window
def test_comparison_labels_and_dividers(launch, headless, tmp_path) -> None:
    text = scene_text(size=(320, 240))
    w = launch(str(write(tmp_path / "scene.toml", text)), panel=True)
    w.key("g", "c")
    quads = [headless(text, m, size=(160, 120)) for m in ("ambient", "flat", "gouraud", "phong")]
    bare = np.concatenate([np.concatenate(quads[:2], axis=1), np.concatenate(quads[2:], axis=1)], axis=0)
    def dividers(shot: np.ndarray) -> bool:
        diff = np.abs(shot.astype(int) - bare).max(axis=2) > TOLERANCE
        return ((diff[:, 160].mean() > 0.9 or diff[:, 159].mean() > 0.9)
                and (diff[120].mean() > 0.9 or diff[119].mean() > 0.9))

    shot = w.wait_for(lambda: (s := w.shot()).shape == bare.shape and dividers(s) and [s],
                      "C with the HUD: a divider between the columns and one between the rows")[0]
    diff = np.abs(shot.astype(int) - bare).max(axis=2) > TOLERANCE
    for y0, x0 in ((0, 0), (0, 160), (120, 0), (120, 160)):
        assert diff[y0 + 3:y0 + 15, x0 + 3:x0 + 40].mean() > 0.2, f"no label in the quadrant at {(x0, y0)}"
    w.key("i")
    w.wait_image(bare, "I hides the labels: the bare grid")
    assert w.quit() == 0


@pytest.mark.window
def test_m_marks_the_lights_in_every_quadrant_of_the_comparison_view(launch, headless, tmp_path) -> None:
    from shading_lab.window.hud import panel_markers
    from shading_lab.window.panels import panels

    text = playground_text()
    w = launch(str(write(tmp_path / "scene.toml", text)))
    start = headless(text)
    w.wait_image(start, "the scene (no panel, no HUD)")
    w.key("c")
    bare = w.wait_change(start, "C: the comparison view", by=TOLERANCE, settle=0.3)
    w.key("m")
    marked = w.wait_change(bare, "M: the light markers", by=TOLERANCE, settle=0.3)
    diff = np.abs(marked.astype(int) - bare).max(axis=2) > TOLERANCE
    markers, _ = panel_markers(load_scene(write(tmp_path / "expected.toml", text)),
                               [v for _, v in panels(SIZE, True, "phong")], SIZE[1], (1.0, 1.0))
    points = [m.at for m in markers if m.type == "point"]
    assert len(points) == 4
    for x, y in points:
        ring = diff[int(y) - 7:int(y) + 8, int(x) - 7:int(x) + 8]
        assert ring.sum() >= 10, f"no marker ring at {(round(x), round(y))}"
    assert w.quit() == 0


_HIDPI_SCRIPT = """
import json, sys
from pathlib import Path

import glfw
import numpy as np

from shading_lab.paths import SHADER_DIR
from shading_lab.window.app import View

scene, out, w, h = Path(sys.argv[1]), Path(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
view = View(scene, size=(w, h), shader_dir=SHADER_DIR, out_dir=out, vsync=False)
fb = (2 * w, 2 * h)
view.screen = view.ctx.framebuffer([view.ctx.renderbuffer(fb, 4)], view.ctx.depth_renderbuffer(fb))
view.framebuffer_size = lambda: fb
view.window_size = lambda: (w, h)
for _ in range(3):
    view.draw()
np.save(out / "frame.npy", view.read_screen(fb))
facts = {"panel": view.gui.controls.rects["panel"], "hud": view.gui.hud_rect}
under = view.scene_picture().read_rgb8()[:, :int(2 * facts["panel"][2])]
facts["under panel"] = np.unique(under.reshape(-1, 3), axis=0).tolist()
view._shot_requested = True
view.draw()
view.gui.markers = True
view.draw()
point = next(m for m in view._markers if m.type == "point")
facts["marker"] = point.at
view._cursor = point.at
view._on_button(view.window, glfw.MOUSE_BUTTON_LEFT, glfw.PRESS, 0)
view._on_cursor(view.window, point.at[0] + 30.0, point.at[1])
view._on_button(view.window, glfw.MOUSE_BUTTON_LEFT, glfw.RELEASE, 0)
facts["moved"] = list(view.session.edited.lights[1].position)
(out / "facts.json").write_text(json.dumps(facts))
view.close()
"""


@pytest.mark.window
def test_a_hover_redraws_the_panel_not_the_scene(xdisplay, tmp_path) -> None:
    """Frames that only ImGui changes (the mouse over the panel) draw the scene at most once (into the kept
    picture); the picture right of the panel stays; a camera move draws it."""
    import os

    from support.hover import hover_counts

    scene = write(tmp_path / "scene.toml", playground_text())
    env = {k: v for k, v in os.environ.items() if k != "WAYLAND_DISPLAY"} | {"DISPLAY": xdisplay}
    counts = hover_counts(scene, tmp_path, env)
    assert counts["hover"] <= 1, f"six hover frames drew the scene {counts['hover']} times"
    assert counts["changed right of the panel"] == 0, counts
    assert counts["orbit"] == 1, counts


@pytest.mark.window
def test_a_hidpi_window_draws_projects_and_saves_at_the_framebuffer_size(xdisplay, tmp_path) -> None:
    """A window whose framebuffer is twice its size (a 200 % content scale: Xvfb has none, so the window's
    framebuffer is a 2x offscreen one and its sizes say so): the scene is the headless render at the framebuffer's
    size outside the panel, the panel is drawn at 2x (its rectangle in window units, twice that in pixels), P saves
    the framebuffer's pixels, the markers sit where the 2x projection puts the light, in window units, and a
    marker dragged 30 window units moves the light's picture 30 window units (60 pixels)."""
    import os
    import subprocess
    import sys

    from PIL import Image

    from shading_lab.draw_list import prepare

    text = playground_text()
    scene = write(tmp_path / "scene.toml", text)
    out = tmp_path / "out"
    out.mkdir()
    env = {k: v for k, v in os.environ.items() if k != "WAYLAND_DISPLAY"} | {"DISPLAY": xdisplay}
    done = subprocess.run([sys.executable, "-c", _HIDPI_SCRIPT, str(scene), str(out), *map(str, SIZE)], env=env,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    fb = (2 * SIZE[0], 2 * SIZE[1])
    facts = json.loads((out / "facts.json").read_text())
    x1 = int(facts["panel"][2])
    assert facts["panel"][:3] == [0.0, 0.0, 330.0] and facts["panel"][3] == SIZE[1]
    area = (fb[0] - 2 * x1, fb[1])
    background = to_8bit(np.array(load_scene(scene).render.background, np.float32)[None, None])[0, 0]
    assert facts["under panel"] == [background.tolist()], "scene pixels drawn under the panel"
    subprocess.run(shading_lab_command() + ["render", str(scene), "--size", f"{area[0]}x{area[1]}", "-o", str(tmp_path / "e.png")],
                   check=True, capture_output=True)
    expected = np.asarray(Image.open(tmp_path / "e.png").convert("RGB")).astype(int)
    frame = np.load(out / "frame.npy").astype(int)
    hud = [int(v * 2) for v in facts["hud"]]
    scene_part = np.ones(fb[::-1], bool)
    scene_part[:, :2 * x1] = False
    scene_part[hud[1] - 2:hud[3] + 2, hud[0] - 2:hud[2] + 2] = False
    assert np.abs(frame[:, 2 * x1:] - expected).max(axis=2)[scene_part[:, 2 * x1:]].max() <= TOLERANCE
    panel = np.abs(frame[:, :2 * x1 - 2] - background.astype(int)).max(axis=2) > 8
    assert panel.mean() > 0.5, "the panel does not cover twice its window rectangle"
    assert panel[:, :x1].mean() > 0.5 and panel[:, x1:].mean() > 0.5, "the panel drawn at 1x, not 2x"
    shots = sorted(out.glob("*.png"))
    assert len(shots) == 1
    shot = np.asarray(Image.open(shots[0]).convert("RGB")).astype(int)
    assert shot.shape == (area[1], area[0], 3) and np.abs(shot - expected).max() <= TOLERANCE

    frame_2x = prepare(load_scene(scene), size=area)

    def window_units(p) -> np.ndarray:
        return on_screen(frame_2x, p, (area[0] / 2, area[1] / 2)) + (x1, 0.0)

    assert np.allclose(facts["marker"], window_units(POINT), atol=1e-6)
    assert np.allclose(window_units(facts["moved"]) - window_units(POINT), (30.0, 0.0), atol=0.01)


def _off_quadrant_point(text: str, quad: tuple[int, int], tmp_path: Path) -> tuple[float, float, float]:
    """A world point 2 units in front of the camera that a `quad`-sized panel projects at 1.4 x its width
    (right of it: into the next quadrant) and 0.7 x its height."""
    from shading_lab.draw_list import prepare

    draw_list = prepare(load_scene(write(tmp_path / "probe.toml", text)), size=quad)
    depth = 2.0
    eye = np.array([1.8 * depth / draw_list.projection[0, 0], -0.4 * depth / draw_list.projection[1, 1], -depth, 1.0])
    return tuple(float(v) for v in (np.linalg.inv(draw_list.view) @ eye)[:3])


@pytest.mark.window
def test_the_comparison_view_tiles_the_area_beside_the_panel(launch, headless, tmp_path) -> None:
    """With the panel open, the four quadrants tile the area right of it (each the headless render of its mode at
    the quadrant's size), the panel's columns hold no scene pixel (the background and the panel only), the labels
    sit in their quadrants, and a light that projects outside a quadrant has no marker there: the ambient
    quadrant's point light, right of it, leaves flat's quadrant as it was."""
    size = (720, 400)
    probe = scene_text(size=size)
    rects = Rects(tmp_path / "rects.json")
    w0 = launch(str(write(tmp_path / "probe-scene.toml", probe)), panel=True, rects=rects)
    w0.wait_for(lambda: {"panel", "hud"} <= set(rects.get()), "the panel's rectangles")
    left = math.ceil(rects.get()["panel"][2])
    w0.quit()
    quad = ((size[0] - left) // 2, size[1] // 2)
    point = _off_quadrant_point(probe, quad, tmp_path)
    light = '[[lights]]\ntype = "point"\nposition = [%r, %r, %r]\ncolor = [0.3, 0.5, 0.9]\n' % point
    text = scene_text(size=size, lights=(LIGHTS[0], light))
    rects = Rects(tmp_path / "rects-2.json")
    w = launch(str(write(tmp_path / "scene.toml", text)), panel=True, rects=rects)
    w.wait_for(lambda: {"panel", "hud"} <= set(rects.get()), "the panel's rectangles")
    assert math.ceil(rects.get()["panel"][2]) == left
    w.key("c", "i")
    w.wait_for(lambda: "hud" not in rects.get(), "I to hide the HUD and the labels")
    quads = [headless(text, m, size=quad) for m in ("ambient", "flat", "gouraud", "phong")]
    grid = np.concatenate([np.concatenate(quads[:2], axis=1), np.concatenate(quads[2:], axis=1)], axis=0)
    expected = beside(headless, text, left, size)
    expected[:grid.shape[0], left:left + grid.shape[1]] = grid
    panel = rects.get()["panel"]
    w.wait_image(expected, "C: the quadrants tile the area right of the panel", ignore=[panel])
    bare = w.shot()

    w.key("i")
    labelled = w.wait_change(bare, "I: the labels and dividers", by=TOLERANCE, settle=0.3)
    assert np.array_equal(labelled[:, :left - 1], bare[:, :left - 1]), "labels drawn over the panel"
    diff = np.abs(labelled.astype(int) - bare).max(axis=2) > TOLERANCE
    for top in (0, quad[1]):
        for x in (left, left + quad[0]):
            assert diff[top + 3:top + 15, x + 3:x + 40].mean() > 0.2, f"no label in the quadrant at {(x, top)}"
    w.key("i", "m")
    marked = w.wait_change(bare, "M: the light markers", by=TOLERANCE, settle=0.3)
    changed = np.abs(marked.astype(int) - bare).max(axis=2) > TOLERANCE
    # Where the ambient quadrant's projection puts its point light: 1.4 quadrant widths right of its left edge.
    px, py = left + 1.4 * quad[0], 0.7 * quad[1]
    ring = changed[int(py) - 12:int(py) + 13, int(px) - 12:int(px) + 13]
    assert ring.sum() == 0, "the ambient quadrant's marker is drawn in flat's quadrant"
    top_right = changed[:quad[1], left + quad[0]:]
    assert top_right.sum() > 0, "the plant: no marker at all in flat's quadrant (its directional arrow)"
    assert w.quit() == 0


@pytest.mark.window
def test_without_imgui_bundle_the_window_says_so_and_works(launch, headless, tmp_path) -> None:
    import os

    fake = tmp_path / "no-imgui"
    (fake / "imgui_bundle").mkdir(parents=True)
    write(fake / "imgui_bundle" / "__init__.py", "raise ImportError('imgui_bundle is not installed (test)')\n")
    text = scene_text()
    path = os.pathsep.join(p for p in (str(fake), os.environ.get("PYTHONPATH", "")) if p)
    w = launch(str(write(tmp_path / "scene.toml", text)), panel=True, env={"PYTHONPATH": path})
    w.wait_image(headless(text), "the window without the panel")
    assert "pip install 'shading-lab[panel]'" in w.stderr() and "Traceback" not in w.stderr()
    w.key("g", "3")
    w.wait_image(headless(text, "gouraud"), "keys work without the panel")
    assert "G, I and M need the control panel" in w.stderr()
    assert w.quit() == 0


def test_the_panel_draws_offscreen_inside_its_rectangle_only(egl_renderer, tmp_path: Path) -> None:
    """The moderngl renderer of ImGui's draw lists, headless: the panel's pixels lie inside the rectangle the
    panel reports, at a 2x framebuffer scale too (HiDPI), and a frame without the panel draws nothing."""
    from imgui_bundle import imgui

    from shading_lab.window.controls import Controls
    from shading_lab.window.imgui_gl import ImguiRenderer

    session = Session(load_scene(write(tmp_path / "s.toml", scene_text())))
    egl_renderer.make_current()
    ctx = egl_renderer.ctx
    context = imgui.create_context()
    try:
        imgui.get_io().set_ini_filename(None)
        renderer, controls = ImguiRenderer(ctx), Controls()
        for scale, show in ((1, True), (2, True), (1, False)):
            window = (640, 300)
            fb = (window[0] * scale, window[1] * scale)
            target = ctx.framebuffer([ctx.texture(fb, 4)])
            for _ in range(3):
                io = imgui.get_io()
                io.display_size = imgui.ImVec2(*window)
                io.display_framebuffer_scale = imgui.ImVec2(scale, scale)
                imgui.new_frame()
                if show:
                    controls.draw(session, window[1])
                imgui.render()
                target.use()
                target.clear(0.0, 0.0, 0.0, 0.0)
                renderer.render(imgui.get_draw_data(), target, fb)
            pixels = np.frombuffer(target.read(components=4), np.uint8).reshape(fb[1], fb[0], 4)[::-1]
            drawn = pixels.max(axis=2) > 0
            target.color_attachments[0].release()
            target.release()
            if not show:
                assert not drawn.any()
                continue
            x0, y0, x1, y1 = (round(v * scale) for v in controls.rects["panel"])
            assert (x1 - x0, y1 - y0) == (330 * scale, 300 * scale)
            assert drawn[y0:y1, x0:x1].mean() > 0.9 and not drawn[:, x1:].any()
        renderer.release()
    finally:
        imgui.destroy_context(context)


def test_every_control_of_the_panel_has_its_own_id(tmp_path: Path) -> None:
    """Dear ImGui tells widgets apart by their id path and label: two with one id (the "specular" combo and the
    "specular" term's checkbox once) answer each other's clicks and show ImGui's "conflicting ID" popup on hover.
    Every section open, with each kind of light, no two widgets of a frame share an id."""
    from imgui_bundle import imgui

    from shading_lab.window.controls import Controls
    from support.panel_rects import WIDGETS

    class Ids:
        def __init__(self, real):
            self.real, self.path, self.seen = real, [], []

        def __getattr__(self, name):
            attr = getattr(self.real, name)
            if name == "push_id":
                return lambda id_, *a: (self.path.append(str(id_)), attr(id_, *a))[1]
            if name == "pop_id":
                return lambda: (self.path.pop(), attr())[1]
            if name == "collapsing_header":
                return lambda label, *a, **k: (attr(label, *a, **k), True)[1]
            if name in WIDGETS:
                def widget(label, *a, **k):
                    text = str(label)  # ImGui hashes the whole label, or only what follows "###"
                    self.seen.append(" ".join([*self.path, text.split("###", 1)[1] if "###" in text else text]))
                    return attr(label, *a, **k)
                return widget
            return attr

    session = Session(load_scene(write(tmp_path / "s.toml", scene_text())))
    context = imgui.create_context()
    try:
        imgui.get_io().set_ini_filename(None)
        imgui.get_io().display_size = imgui.ImVec2(640, 480)
        imgui.get_io().backend_flags |= imgui.BackendFlags_.renderer_has_textures  # no GL: nothing is drawn
        controls = Controls()
        ids = controls.imgui = Ids(imgui)
        imgui.new_frame()
        controls.draw(session, 480)
        imgui.render()
    finally:
        imgui.destroy_context(context)
    twice = sorted({i for i in ids.seen if ids.seen.count(i) > 1})
    assert len(ids.seen) > 20 and not twice, twice


def test_the_panel_builds_only_the_lights_it_shows_and_keeps_its_scroll_range(tmp_path: Path) -> None:
    """With 40 lights most of the Lights section lies below the panel's visible part: after the first frame the
    panel builds the widgets of the lights it shows only (the others keep their room), so its per-frame cost does
    not grow with the scene, and the scroll range is the one of the frame that built them all. Scrolled to the
    bottom, the last lights are the ones built."""
    from imgui_bundle import imgui

    from shading_lab.window.controls import Controls

    class Counting(Controls):
        def __init__(self) -> None:
            super().__init__()
            self.built: list[int] = []

        def _light_block(self, session, i, light) -> None:
            self.built.append(i)
            super()._light_block(session, i, light)

    lights = [f'[[lights]]\ntype = "point"\nposition = [{i % 5 - 2.0}, 2.0, 1.0]\ncolor = [0.02, 0.02, 0.02]\n'
              for i in range(40)]
    session = Session(load_scene(write(tmp_path / "s.toml", scene_text(lights=lights))))
    context = imgui.create_context()
    try:
        io = imgui.get_io()
        io.set_ini_filename(None)
        io.display_size = imgui.ImVec2(640, 480)
        io.backend_flags |= imgui.BackendFlags_.renderer_has_textures  # no GL: nothing is drawn
        controls = Counting()

        def frame(scroll: float | None = None) -> tuple[list[int], float]:
            controls.built = []
            imgui.new_frame()
            if scroll is not None:
                imgui.set_next_window_scroll(imgui.ImVec2(0.0, scroll))
            controls.draw(session, 480)
            imgui.begin("shading-lab")
            scroll_max = imgui.get_scroll_max_y()
            imgui.end()
            imgui.render()
            return controls.built, scroll_max

        first, _ = frame()
        assert first == list(range(40))
        _, full_range = frame()  # ImGui measures a frame's content at its end: the range of the frame that built all
        for _ in range(3):
            shown, scroll_range = frame()
        assert shown and max(shown) < 6, shown
        assert scroll_range == pytest.approx(full_range, abs=1.0) and full_range > 2000
        for _ in range(2):
            bottom, scroll_range = frame(scroll=full_range)
        assert bottom and min(bottom) > 30 and 39 in bottom, bottom
        assert scroll_range == pytest.approx(full_range, abs=1.0)
    finally:
        imgui.destroy_context(context)


def test_the_cached_panel_layer_composites_as_drawing_does_and_redraws_only_on_change(egl_renderer,
                                                                                      tmp_path: Path) -> None:
    """The window's way (`cached=True`): over a scene-like background the composited layer gives the pixels that
    drawing the lists gives (premultiplied "over", to 8-bit rounding), outside the panel not one pixel changes, and
    the layer is drawn again only when the panel's lists change (a typed p), not for a frame that repeats."""
    from imgui_bundle import imgui

    from shading_lab.window.controls import Controls
    from shading_lab.window.imgui_gl import ImguiRenderer

    class CountingRenderer(ImguiRenderer):
        """Counts the layer's redraws: its key changes only when the windows' lists are drawn into it again."""
        layer_draws = 0

        def _composite(self, *args) -> None:
            before = self._layer_key
            super()._composite(*args)
            self.layer_draws += self._layer_key is not before

    session = Session(load_scene(write(tmp_path / "s.toml", scene_text())))
    egl_renderer.make_current()
    ctx = egl_renderer.ctx
    size = (640, 300)
    yy, xx = np.mgrid[0:size[1], 0:size[0]]
    background = np.stack([xx * 255 // size[0], yy * 255 // size[1], (xx ^ yy) & 255, np.full_like(xx, 255)],
                          axis=2).astype(np.uint8)
    context = imgui.create_context()
    try:
        imgui.get_io().set_ini_filename(None)
        renderer, controls = CountingRenderer(ctx), Controls()
        target = ctx.framebuffer([ctx.texture(size, 4)])

        def frame(cached: bool) -> np.ndarray:
            io = imgui.get_io()
            io.display_size = imgui.ImVec2(*size)
            imgui.new_frame()
            controls.draw(session, size[1])
            imgui.get_foreground_draw_list().add_text(imgui.ImVec2(400, 250), 0xFFFFFFFF, "HUD text")
            imgui.render()
            target.color_attachments[0].write(background.tobytes())
            renderer.render(imgui.get_draw_data(), target, size, cached=cached)
            return np.frombuffer(target.read(components=4), np.uint8).reshape(size[1], size[0], 4)[..., :3]

        for _ in range(3):
            drawn = frame(cached=False)
        draws = renderer.layer_draws
        cached = frame(cached=True)
        assert renderer.layer_draws == draws + 1
        x1 = int(controls.rects["panel"][2])
        assert np.abs(cached.astype(int) - drawn).max() <= 2
        assert np.array_equal(cached[:, x1 + 1:], drawn[:, x1 + 1:])
        assert np.abs(cached[:, x1 + 1:].astype(int) - background[:, x1 + 1:, :3]).max() > 0, "no HUD drawn"
        assert np.array_equal(frame(cached=True), cached) and renderer.layer_draws == draws + 1
        session.set_value("objects[0].material.shininess", 7.0)
        changed = frame(cached=True)
        assert renderer.layer_draws == draws + 2
        assert np.abs(changed.astype(int) - frame(cached=False)).max() <= 2
        assert not np.array_equal(changed[:, :x1], cached[:, :x1])
        style = imgui.get_style()
        style.set_color_(imgui.Col_.window_bg, imgui.ImVec4(0.2, 0.3, 0.4, 0.5))  # see-through: blended copy
        see_through = frame(cached=True)
        assert np.abs(see_through.astype(int) - frame(cached=False)).max() <= 2
        assert np.abs(see_through[:, :x1].astype(int) - changed[:, :x1]).max() > 8
        target.color_attachments[0].release()
        target.release()
        renderer.release()
    finally:
        imgui.destroy_context(context)


@pytest.mark.window
def test_a_screen_that_keeps_its_pixels_keeps_the_panel_and_the_picture_is_the_same(xdisplay, tmp_path) -> None:
    """While the camera moves beside an unchanged panel, a screen that keeps its pixels (llvmpipe on X11, as here)
    is not given the panel's layer again, and shows what a screen given it every frame shows, to the bit (a
    notice over the scene, the comparison view with markers, wireframe and normals, and a gamma scene included); a
    screen found not to keep them (its back buffer filled with magenta) is caught on the first frame that would
    rely on it and given the panel from then on; a frame that falls back to an error-view state, which clears all
    of the screen, is given it too."""
    import os

    from support.kept_screen import kept_screen

    scene = write(tmp_path / "scene.toml", playground_text())
    env = {k: v for k, v in os.environ.items() if k != "WAYLAND_DISPLAY"} | {"DISPLAY": xdisplay}
    kept, kept_image = kept_screen(scene, tmp_path, env, "kept")
    copied, copied_image = kept_screen(scene, tmp_path, env, "copied")
    trashed, trashed_image = kept_screen(scene, tmp_path, env, "trashed")
    assert kept["found"], "llvmpipe under Xvfb was not taken to keep its back buffer"
    assert kept["keeps"] and kept["checked"] and kept["orbit copies"] == 0, kept
    assert copied["orbit copies"] == 6 and not copied["checked"], copied
    assert np.array_equal(kept_image, copied_image)
    assert trashed["checked"] and not trashed["keeps"] and trashed["orbit copies"] == 6, trashed
    assert np.array_equal(trashed_image, copied_image)
    panel_right = int(kept["panel"][2])
    assert np.abs(kept_image[:, panel_right + 4:].astype(int) - kept_image[0, -1].astype(int)).max() > 40, \
        "no scene right of the panel"
    fallback, fallback_image = kept_screen(scene, tmp_path, env, "fallback")
    assert fallback["orbit copies"] == 6, "the panel was left on a screen the error view cleared"
    assert np.array_equal(fallback_image[:, :panel_right], kept_image[:, :panel_right])
    kept, kept_image = kept_screen(scene, tmp_path, env, "kept", "compare")
    copied, copied_image = kept_screen(scene, tmp_path, env, "copied", "compare")
    assert kept["orbit copies"] == 0 and np.array_equal(kept_image, copied_image), "the comparison view differs"
    (tmp_path / "gamma").mkdir()
    gamma = write(tmp_path / "gamma" / "scene.toml", playground_text(gamma=2.2))
    kept, kept_image = kept_screen(gamma, gamma.parent, env, "kept")
    copied, copied_image = kept_screen(gamma, gamma.parent, env, "copied")
    assert kept["orbit copies"] == 0 and np.array_equal(kept_image, copied_image), "the gamma pass drew under the panel"


def test_only_a_software_rasterizer_on_x11_is_taken_to_keep_its_back_buffer(monkeypatch) -> None:
    """llvmpipe and softpipe on X11 keep it (drisw); a GPU's driver, Wayland, and a GLFW too old to say which window
    system it runs on (3.3 has no glfwGetPlatform) do not count on it."""
    from shading_lab.window import glfw_window

    glfw = glfw_window.glfw
    monkeypatch.setattr(glfw, "get_platform", lambda: glfw.PLATFORM_X11, raising=False)
    assert glfw_window.keeps_back_buffer("llvmpipe (LLVM 15.0.6, 256 bits)")
    assert glfw_window.keeps_back_buffer("softpipe")
    assert not glfw_window.keeps_back_buffer("NVIDIA H100 PCIe/PCIe/SSE2")
    monkeypatch.setattr(glfw, "get_platform", lambda: glfw.PLATFORM_WAYLAND)
    assert not glfw_window.keeps_back_buffer("llvmpipe (LLVM 15.0.6, 256 bits)")
    monkeypatch.delattr(glfw, "get_platform")
    assert not glfw_window.keeps_back_buffer("llvmpipe (LLVM 15.0.6, 256 bits)")


@pytest.mark.window
def test_a_panel_left_unbuilt_shows_what_a_built_one_shows(xdisplay, tmp_path) -> None:
    """While nothing the panel, HUD, notices or markers show changed and ImGui is idle, a frame keeps the last
    frame's lists instead of building them (the camera orbiting beside the panel builds nothing, and a mouse drag
    beside it only its press); after any change they show, a hover and a drag included, and the frames ImGui takes
    to settle, the lists equal those of a frame built afresh, byte for byte."""
    import os

    from shading_lab.window.gui import SETTLE_FRAMES
    from support.panel_reuse import panel_reuse

    scene = write(tmp_path / "scene.toml", playground_text())
    env = {k: v for k, v in os.environ.items() if k != "WAYLAND_DISPLAY"} | {"DISPLAY": xdisplay}
    facts = panel_reuse(scene, tmp_path, env)
    stale = [name for name, fact in facts.items() if not fact["same"]]
    assert not stale, f"the panel kept stale lists after: {', '.join(stale)}"
    for name in ("orbit", "zoom", "orbit, HUD off"):
        assert facts[name]["built"] == 0, f"{name}: ImGui's lists were built again though nothing they show changed"
    assert facts["orbit with markers"]["built"] > 0, "the markers move with the camera: their frame must be built"
    drag = facts["mouse drag beside the panel"]
    assert drag["during"] <= SETTLE_FRAMES, f"a camera drag beside the panel built {drag['during']} of its 12 frames"
    assert facts["hover over the panel"]["built"] > 0, "a hover over the panel must be built"


@pytest.mark.window
def test_a_kept_screen_redraws_only_what_changed_and_shows_what_a_whole_redraw_shows(xdisplay, tmp_path) -> None:
    """Beside a held panel on a screen that keeps its pixels, a frame clears only what the last frame drew over the
    background and draws the HUD only where that reaches it or where it changed. Frame by frame, while the sphere
    moves across the view and under the HUD, a notice comes and goes, the HUD's text and the background change,
    the screen equals the one drawn whole every frame, to the bit, in the single view (its meshes boxed by their
    vertices, and by their box's corners as a large mesh is) and the comparison view; and in the single view the
    saving is taken (most frames clear a part of the view, some keep the HUD)."""
    import os

    from support.kept_damage import kept_damage

    scene = write(tmp_path / "scene.toml", playground_text())
    env = {k: v for k, v in os.environ.items() if k != "WAYLAND_DISPLAY"} | {"DISPLAY": xdisplay}
    for shown in ("single", "corners", "compare"):
        kept, kept_screens = kept_damage(scene, tmp_path, env, "kept", shown)
        copied, copied_screens = kept_damage(scene, tmp_path, env, "copied", shown)
        assert copied["cleared"] == [] and kept["frames"] == copied["frames"] == len(kept_screens)
        differ = [i for i, (a, b) in enumerate(zip(kept_screens, copied_screens)) if not np.array_equal(a, b)]
        assert not differ, f"{shown}: frames {differ} differ from the whole redraw"
        if shown != "compare":  # the comparison view's dividers span its area: it clears all of it
            assert sum(f < 0.9 for f in kept["cleared"]) >= len(kept["cleared"]) // 2, kept
            assert kept["foreground kept"] >= 3, kept
