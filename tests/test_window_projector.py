"""The window on a projector: the UI scale, on-screen messages, the p slider's range, a directional
light's drag handle, arrows for lights off screen, and E on a scene without exact surfaces.

Plain units first (no display), then the real window under the suite's Xvfb, driven with xdotool. Text heights are
measured in screenshots (rows holding the HUD's white text); light positions and directions are checked with the
test's own projection (`on_screen`), not the window's markers.
"""

from __future__ import annotations

import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from shading_lab.paths import SHADER_DIR
from shading_lab.scene import load_scene
from shading_lab.window.notices import SECONDS
from shading_lab.window.session import Session

from support.window import TOLERANCE, Rects, on_screen, scene_text, shading_lab_command, write

WINDOW_ROWS = {"E54": ("test_window_projector::test_a_ui_scale_out_of_range_is_refused_before_a_window_opens",)}
"""docs/errors.md rows run here (tests/test_cli_errors.py checks that they name real tests)."""
MARKER_RGB = np.array([255, 217, 51])
"""gui.MARKER (1.0, 0.85, 0.2) in 8 bits, written out here."""


# ------------------------------------------------------------------------------------------------
# Plain units


def test_default_ui_scale_follows_the_window_height_and_the_screen() -> None:
    from shading_lab.window.ui_scale import BASE_FONT_PX, default_ui_scale, step_ui_scale

    assert default_ui_scale(480) == default_ui_scale(300) == 1.0
    assert BASE_FONT_PX * default_ui_scale(800) >= 20.0
    # X11 at 200 %: window units are pixels, so the scale doubles; macOS at 200 %: window units are points already.
    assert default_ui_scale(960, content_scale=2.0, framebuffer_scale=1.0) == 2.0
    assert default_ui_scale(480, content_scale=2.0, framebuffer_scale=2.0) == 1.0
    assert math.isclose(step_ui_scale(1.0, 4), 2.0) and math.isclose(step_ui_scale(2.0, -4), 1.0)
    assert math.isclose(step_ui_scale(default_ui_scale(800), -3), 1.0)
    assert step_ui_scale(1.0, 100) == 4.0 and step_ui_scale(1.0, -100) == 0.5


@pytest.mark.parametrize("value", ["0", "-1", "nan", "inf", "big", "4.5"])
def test_a_ui_scale_out_of_range_is_refused_before_a_window_opens(value: str, tmp_path: Path) -> None:
    """docs/errors.md E54: argparse's usage line and the expected range, exit 2, no traceback, no window."""
    scene = write(tmp_path / "s.toml", scene_text())
    proc = subprocess.run(shading_lab_command() + ["view", str(scene), "--ui-scale", value], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert f"argument --ui-scale: ui scale '{value}': a number from 0.5 to 4 was expected" in proc.stderr


def test_notices_stay_their_time_and_echo_once() -> None:
    from shading_lab.window.notices import SECONDS, SHOWN_AT_ONCE, Notices, terminal_text

    now = [100.0]
    notices, echoed = Notices(clock=lambda: now[0]), []
    notices.echo = lambda notice, detail: echoed.append((notice.kind, terminal_text(notice, detail)))
    assert notices.shown() == () and not notices.due()
    notices.add("saved a.toml", "saved", "shading-lab: view: saved /x/a.toml")
    notices.add("reloaded   s.toml\n", "info")
    assert echoed == [("saved", "shading-lab: view: saved /x/a.toml"), ("info", "shading-lab: view: reloaded s.toml")]
    assert notices.due()
    assert [n.text for n in notices.shown()] == ["saved a.toml", "reloaded s.toml"] and not notices.due()
    now[0] += SECONDS["info"] + 0.01
    assert notices.due() and [n.kind for n in notices.shown()] == ["saved"]
    now[0] += SECONDS["saved"]
    assert notices.due() and notices.shown() == ()
    for i in range(SHOWN_AT_ONCE - 1):
        notices.add(f"n{i}", "error")
    assert [n.text for n in notices.shown()] == [f"n{i}" for i in range(SHOWN_AT_ONCE - 1)]
    for i in range(SHOWN_AT_ONCE - 1, SHOWN_AT_ONCE + 2):
        notices.add(f"n{i}", "error")
    assert [n.text for n in notices.shown()] == [f"n{i}" for i in range(2, SHOWN_AT_ONCE + 2)]
    notices.add("shader error at a.glsl:3", "error", pin="shader")
    notices.add("shader error at a.glsl:4", "error", pin="shader")
    # The pinned one first (the second replaced the first), then the newest timed ones: SHOWN_AT_ONCE in all.
    newest = [f"n{i}" for i in range(3, SHOWN_AT_ONCE + 2)]
    assert [n.text for n in notices.shown()] == ["shader error at a.glsl:4", *newest]
    now[0] += 1000.0
    assert [n.text for n in notices.shown()] == ["shader error at a.glsl:4"]
    notices.unpin("shader")
    assert notices.due() and notices.shown() == ()
    with pytest.raises(ValueError):
        notices.add("x", "loud")


def test_a_shader_error_becomes_one_line_with_its_file_and_line(egl_renderer, tmp_path: Path) -> None:
    from shading_lab.errors import ShaderError
    from shading_lab.gpu.renderer import Renderer
    from shading_lab.window.notices import shader_error_line

    shaders = tmp_path / "shaders"
    shutil.copytree(SHADER_DIR, shaders)
    lines = (shaders / "lighting.glsl").read_text().splitlines()
    bad = next(i for i, line in enumerate(lines, 1) if "vec3 ambient_term()" in line) + 1
    lines.insert(bad - 1, "    this is not GLSL;")
    write(shaders / "lighting.glsl", "\n".join(lines) + "\n")
    egl_renderer.make_current()
    with pytest.raises(ShaderError) as caught:
        with Renderer(ctx=egl_renderer.ctx, shader_dir=shaders) as r:
            r.render(load_scene(write(tmp_path / "s.toml", scene_text(size=(8, 6)))))
    line = shader_error_line(str(caught.value))
    assert line.startswith(f"shader error at shaders/lighting.glsl:{bad}: ") and "\n" not in line
    assert shader_error_line("no location here\nat all") == "no location here"


def test_e_on_an_object_without_exact_surface_starts_at_phong_with_a_note(tmp_path: Path) -> None:
    teapot = scene_text(mode="gouraud").replace('primitive = "icosphere"\nsubdivisions = 2',
                                                'primitive = "teapot"\nsubdivisions = 2')
    session = Session(load_scene(write(tmp_path / "teapot.toml", teapot)))
    assert session.do("cycle_error") and session.state.error == "phong"
    (note,) = session.notices.live()
    assert note.kind == "info" and "teapot has no exact surface" in note.text and "phong" in note.text
    assert [session.do("cycle_error") and session.state.error for _ in range(2)] == ["reference", None]
    phong = Session(load_scene(write(tmp_path / "teapot-phong.toml", teapot.replace('"gouraud"', '"phong"'))))
    assert phong.do("cycle_error") and phong.state.error == "reference", "Phong against Phong is a map of zeros"
    sphere = Session(load_scene(write(tmp_path / "sphere.toml", scene_text())))
    sphere.do("cycle_error")
    assert sphere.state.error == "truth" and sphere.notices.live() == ()


def test_p_slider_range_and_a_refusal_is_told(tmp_path: Path) -> None:
    from shading_lab.window.controls import P_RANGE, P_WIDE_RANGE, Controls

    controls = Controls()
    assert P_RANGE == (1.0, 1000.0) and P_WIDE_RANGE == (0.1, 1.0e6)
    assert controls.p_range(5.0) == P_RANGE and controls.p_range(0.5) == controls.p_range(5000.0) == P_WIDE_RANGE
    controls.wide_p = True
    assert controls.p_range(5.0) == P_WIDE_RANGE
    session = Session(load_scene(write(tmp_path / "s.toml", scene_text())))
    controls.set(session, "objects[0].material.shininess", -5.0)
    (told,) = session.notices.live()
    assert told.kind == "refused" and "shininess" in told.text and told.text.startswith("refused: ")


def test_off_screen_lights_get_an_arrow_at_the_views_edge(tmp_path: Path) -> None:
    from shading_lab.draw_list import prepare
    from shading_lab.window.hud import light_markers

    size = (200, 100)
    right, behind, inside = (9.0, 0.3, 0.0), (-2.0, 0.4, 9.0), (0.2, 0.1, 0.5)
    lights = "".join(f'[[lights]]\ntype = "point"\nposition = [{x}, {y}, {z}]\ncolor = [0.5, 0.5, 0.5]\n'
                     for x, y, z in (right, behind, inside))
    scene = load_scene(write(tmp_path / "s.toml", scene_text(size=size, lights=(lights,))))
    draw_list = prepare(scene, size=size)
    got = light_markers(scene, size, size, inset=10.0)
    centre = np.array(size) / 2
    toward = on_screen(draw_list, right, size) - centre
    unit = toward / np.linalg.norm(toward)
    (at, direction) = got[0].edge
    assert np.allclose(direction, unit) and math.isclose(at[0], size[0] - 10.0)
    assert np.allclose(np.array(at) - centre, unit * (size[0] / 2 - 10.0) / unit[0])
    # Behind the camera (z = 9 > the camera's 3.6): no ring, and the arrow on the side the light is on (its eye-space
    # x and y; y down on screen), on the border 10 units inside the view.
    eye = draw_list.view @ np.array([*behind, 1.0])
    (bx, by), (ux, uy) = got[1].edge
    assert got[1].at is None and np.sign(ux) == np.sign(eye[0]) and np.sign(uy) == np.sign(-eye[1])
    assert math.isclose(min(bx - 10, size[0] - 10 - bx, by - 10, size[1] - 10 - by), 0.0, abs_tol=1e-9)
    assert got[2].edge is None and np.allclose(got[2].at, on_screen(draw_list, inside, size))
    assert got[0].handle is None and got[2].handle == got[2].at, "only a light in view has a ring to grab"


def test_a_directional_arrows_tail_follows_the_cursor_on_its_sphere(tmp_path: Path) -> None:
    from shading_lab.draw_list import prepare
    from shading_lab.window.camera import drag_direction

    size = (400, 300)
    scene = load_scene(write(tmp_path / "s.toml", scene_text(size=size)))
    draw_list, cam = prepare(scene, size=size), scene.camera
    target, length = np.array(cam.target), 1.1
    for d in ((-0.5, -0.6, -0.7), (0.3, -0.2, 0.9)):  # the tail seen from the camera, and hidden
        d = np.array(d) / np.linalg.norm(d)
        start = on_screen(draw_list, target - length * d, size)
        new = np.array(drag_direction(cam, tuple(d), length, 9.0, -6.0, size[1]))
        assert math.isclose(np.linalg.norm(new), 1.0)
        assert np.allclose(on_screen(draw_list, target - length * new, size), start + (9.0, -6.0), atol=1e-6)
        eye = np.array(cam.position)
        tails = [target - length * v for v in (d, new)]
        assert np.sign((tails[0] - target) @ (eye - tails[0])) == np.sign((tails[1] - target) @ (eye - tails[1])), \
            "the tail changed from the sphere's seen half to its hidden one, or back"
    far = np.array(drag_direction(cam, (0.0, 0.0, -1.0), length, 900.0, 0.0, size[1]))
    assert math.isclose(np.linalg.norm(far), 1.0) and np.all(np.isfinite(far))


# ------------------------------------------------------------------------------------------------
# The real window


def _text_height(shot: np.ndarray, rect, longest: bool = False) -> int:
    """The height in pixels of the first (or the `longest`) run of rows holding white pixels inside `rect` (window
    units = pixels under Xvfb): a line of the HUD's white text, from its highest ink to its lowest. Columns and rows
    white over most of the rectangle are the comparison view's dividers, not text, and are left out."""
    x0, y0, x1, y1 = (round(v) for v in rect)
    white = (shot[y0:y1, x0:x1] > 200).all(axis=2)
    white[:, white.mean(axis=0) > 0.6] = False
    white[white.mean(axis=1) > 0.5] = False
    rows = np.flatnonzero(white.any(axis=1))
    assert len(rows), "no text in the rectangle"
    runs = np.split(rows, np.flatnonzero(np.diff(rows) > 1) + 1)
    return max(len(r) for r in runs) if longest else len(runs[0])


@pytest.mark.window
def test_a_projector_window_scales_its_text_and_shows_messages(launch, tmp_path) -> None:
    """1280 × 800: the HUD's text is at least 18 px high by default, `-` three times brings it to ImGui's 13 px and
    `=` back; a save, a refused value, a shader error with its file:line and the reload that fixes it are shown on
    screen (in the rectangles and words support/panel_rects.py records); the error stays, pinned, until the fix, and
    the timed ones go after their seconds; the comparison view's
    labels are as tall as the HUD's text."""
    shaders = tmp_path / "shaders"
    shutil.copytree(SHADER_DIR, shaders)
    original = (shaders / "lighting.glsl").read_text()
    # No specular term: no scene pixel is white (> 200 in every channel), only the text and the dividers.
    scene = write(tmp_path / "scene.toml", scene_text(size=(1280, 800), terms=("ambient", "diffuse")))
    rects = Rects(tmp_path / "rects.json")
    w = launch(str(scene), "--shaders", str(shaders), panel=True, rects=rects)
    w.wait_for(lambda: {"panel", "hud"} <= set(rects.get()), "the panel's rectangles")
    # The rectangles are written before their frame is shown: each height is read from shots until it holds.
    def hud_text(check, rect=None) -> bool:
        try:
            return check(_text_height(w.shot(), rect or rects.get()["hud"]))
        except AssertionError:  # no text there yet
            return False

    w.wait_for(lambda: hud_text(lambda h: h >= 18), "the HUD's text at least 18 px high at 1280 x 800", timeout=5)
    hud = rects.get()["hud"]
    w.key("minus", "minus", "minus")
    w.wait_for(lambda: rects.get().get("panel", [0, 0, 0])[2] == 330, "- three times: the panel at scale 1")
    w.wait_for(lambda: hud_text(lambda h: 0 < h <= 14), "the HUD's text at most 14 px high at scale 1", timeout=5)
    w.key("equal", "equal", "equal")
    w.wait_for(lambda: rects.get().get("hud", hud)[3] - rects.get().get("hud", hud)[1] >= hud[3] - hud[1],
               "= three times to enlarge the HUD again")
    w.wait_for(lambda: hud_text(lambda h: h >= 18), "the HUD's text 18 px high again", timeout=5)

    w.key("ctrl+s")
    w.wait_for(lambda: ["saved", "saved scene-edited-1.toml"] in rects.get().get("notice texts", []),
               "the save's notice on screen")
    notice = rects.get()["notice 0"]
    assert notice[0] >= rects.get()["panel"][2]
    # No descender in "saved scene-edited-1.toml": its ink is the ascenders' (15 px at the HUD's scale, 9 at 1).
    w.wait_for(lambda: hud_text(lambda h: h >= 14, notice), "the save's notice 14 px high", timeout=5)
    assert "saved" in w.stdout()
    w.mouse("mousemove", *rects.centre("objects[0] p typed"), "click", "1")
    w.wait_for(lambda: "text input" in rects.get(), "the p field to take the keyboard")
    w.key("ctrl+a")
    w.key("minus", "5", "Return")
    w.wait_for(lambda: any(kind == "refused" and "shininess" in text and "0 or more" in text
                           for kind, text in rects.get().get("notice texts", [])), "the refused p on screen")

    lines = original.splitlines()
    bad = next(i for i, line in enumerate(lines, 1) if "vec3 ambient_term()" in line) + 1
    lines.insert(bad - 1, "    this is not GLSL;")
    write(shaders / "lighting.glsl", "\n".join(lines) + "\n")
    w.wait_for(lambda: any(kind == "error" and f"shaders/lighting.glsl:{bad}:" in text
                           for kind, text in rects.get().get("notice texts", [])), "the shader error on screen")
    assert f"shaders/lighting.glsl:{bad}" in w.stderr() and "Traceback" not in w.stderr()
    # It stays while the file is broken: pinned, not timed (Notices keeps a pinned one until it is unpinned).
    assert any(kind == "error" and f"shaders/lighting.glsl:{bad}:" in text
               for kind, text in rects.get().get("pinned notices", [])), rects.get().get("pinned notices")
    write(shaders / "lighting.glsl", original)
    w.wait_for(lambda: any(kind == "info" and text.startswith("reloaded the shaders")
                           for kind, text in rects.get().get("notice texts", [])), "the reload on screen")
    assert not rects.get().get("pinned notices"), "the shader error stayed after the fix"
    # Timed notices go after their seconds in the window too (the save's and the refusal's are long gone by now).
    w.wait_for(lambda: "notice 0" not in rects.get(), "the reload's notice to go", timeout=SECONDS["info"] + 6)

    # The comparison view's labels: "Phong" (P to g) in the strip below the row divider, right of x = 640 (the
    # bottom right quadrant's label, whether the quadrants tile the window or the room right of the panel).
    before = w.shot()
    w.key("c")
    shot = w.wait_change(before, "C: the comparison view", by=TOLERANCE, settle=0.5)
    label = _text_height(shot, (640, 395, 1280, 445), longest=True)
    assert label >= 18, f"the comparison labels' text is {label} px high at 1280 x 800"
    assert w.quit() == 0


DIRECTIONAL = '[[lights]]\ntype = "directional"\ndirection = [-0.5, -0.6, -0.7]\ncolor = [0.9, 0.9, 0.85]\n'
FAR_RIGHT = (9.0, 0.3, 0.0)


@pytest.mark.window
def test_m_shows_off_screen_lights_at_the_edge_and_a_directional_arrow_turns(launch, headless, tmp_path) -> None:
    """With M an off-screen point light gets a marker-coloured arrow where the view's edge meets the line from the
    centre towards it; a drag from a directional light's arrow tail turns the light so that the tail (at
    0.35 × the camera's distance from the target, hud.DIRECTIONAL_ARROW) lies under the cursor where it was let
    go."""
    from shading_lab.draw_list import prepare
    from shading_lab.window.hud import DIRECTIONAL_ARROW, EDGE_INSET

    size = (700, 400)
    point = '[[lights]]\ntype = "point"\nposition = [{:g}, {:g}, {:g}]\ncolor = [0.3, 0.5, 0.9]\n'.format(*FAR_RIGHT)
    text = scene_text(size=size, lights=(DIRECTIONAL, point))
    scene_path = write(tmp_path / "scene.toml", text)
    w = launch(str(scene_path))
    start = headless(text)
    w.wait_image(start, "the scene (no panel, no HUD)")
    w.key("m")
    marked = w.wait_change(start, "M: the light markers", by=TOLERANCE, settle=0.3)
    scene = load_scene(scene_path)
    draw_list = prepare(scene, size=size)
    centre = np.array(size) / 2
    toward = on_screen(draw_list, FAR_RIGHT, size) - centre
    unit = toward / np.linalg.norm(toward)
    reach = min((size[i] / 2 - EDGE_INSET) / abs(unit[i]) for i in (0, 1) if unit[i])
    ex, ey = centre + reach * unit
    ys, xs = np.nonzero((np.abs(marked.astype(int) - MARKER_RGB) <= 12).all(axis=2))
    near = np.hypot(xs - ex, ys - ey) < 12
    assert near.sum() > 20, f"no edge arrow at ({ex:.0f}, {ey:.0f}); marker pixels at {list(zip(xs, ys))[:8]}"

    cam = scene.camera
    target = np.array(cam.target)
    length = DIRECTIONAL_ARROW * float(np.linalg.norm(np.subtract(cam.position, cam.target)))
    d = np.array(scene.lights[0].direction) / np.linalg.norm(scene.lights[0].direction)
    tx, ty = (round(v) for v in on_screen(draw_list, target - length * d, size))
    assert tx > size[0] / 2 and ty < size[1] / 2, "the drag below goes towards the centre, inside the sphere"
    w.mouse("mousemove", str(tx), str(ty), "mousedown", "1", "mousemove", str(tx - 15), str(ty + 10),
            "mousemove", str(tx - 40), str(ty + 25), "mouseup", "1")
    w.wait_change(marked, "dragging the directional arrow's tail", by=TOLERANCE)
    w.key("ctrl+s")
    saved = tmp_path / "scene-edited-1.toml"
    w.wait_for(lambda: f"saved {saved}" in w.stdout(), "Ctrl+S after the drag")
    turned = load_scene(saved)
    assert turned.camera == cam, "the drag orbited the camera"
    new = np.array(turned.lights[0].direction)
    assert math.isclose(np.linalg.norm(new), 1.0, rel_tol=1e-6)
    tail = on_screen(draw_list, target - length * new, size)
    assert np.allclose(tail, (tx - 40, ty + 25), atol=0.5), tail
    assert w.quit() == 0
