"""A window whose panel is left unbuilt while nothing it shows changed, run in a child process under the test's
Xvfb: after each change of what the panel, the HUD, the notices or the markers show, and four frames, the last
frame's ImGui lists are compared with those of a frame built afresh, and the frames ImGui built are counted.

    python -c REUSE_SCRIPT SCENE OUT    (writes OUT/reuse.json: per step, the frames built during it and after it, and whether they matched)
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

REUSE_SCRIPT = """
import ctypes, json, sys
from dataclasses import replace
from pathlib import Path

import glfw

import shading_lab.window.app as app
from shading_lab.paths import SHADER_DIR

scene, out = Path(sys.argv[1]), Path(sys.argv[2])
view = app.View(scene, size=(700, 1000), shader_dir=SHADER_DIR, out_dir=out, vsync=False)
gui, session = view.gui, view.session
gui.panel = gui.hud = True
gui.ui_scale_override = 0.8  # every section of the panel, opened below, fits in the window: nothing is culled
imgui = gui.imgui
real_header, real_new_frame = imgui.collapsing_header, imgui.new_frame
imgui.collapsing_header = lambda label, flags=0: (imgui.set_next_item_open(True, imgui.Cond_.always),
                                                  real_header(label, flags))[1]
builds = []
imgui.new_frame = lambda: builds.append(1) or real_new_frame()


def lists():
    data = imgui.get_draw_data()
    return [(ctypes.string_at(c.vtx_buffer.data_address(), c.vtx_buffer.size() * imgui.VERTEX_SIZE),
             ctypes.string_at(c.idx_buffer.data_address(), c.idx_buffer.size() * imgui.INDEX_SIZE),
             [(tuple(d.clip_rect), d.elem_count, d.idx_offset) for d in c.cmd_buffer]) for c in data.cmd_lists]


def material(key, value):
    return lambda: session.set_value(f"objects[0].material.{key}", value)


def drag(points):
    def run():
        right = gui.controls.rects["panel"][2]
        view._on_cursor(view.window, right + points[0][0], points[0][1])
        view._on_button(view.window, glfw.MOUSE_BUTTON_LEFT, glfw.PRESS, 0)
        for x, y in points[1:]:
            view.draw()
            view._on_cursor(view.window, right + x, y)
        view.draw()
        view._on_button(view.window, glfw.MOUSE_BUTTON_LEFT, glfw.RELEASE, 0)
    return run


steps = {
    "orbit": lambda: session.orbit(6.0, 2.0),
    "mouse drag beside the panel": drag([(120.0 + 9 * i, 300.0 + 4 * i) for i in range(12)]),
    "hover over the panel": lambda: view._on_cursor(view.window, 60.0, 40.0),
    "leave the panel": lambda: view._on_cursor(view.window, gui.controls.rects["panel"][2] + 80.0, 500.0),
    "zoom": lambda: session.zoom(1.0),
    "ka": material("ka", [0.3, 0.1, 0.1]),
    "kd": material("kd", [0.2, 0.6, 0.3]),
    "ks": material("ks", [0.9, 0.9, 0.2]),
    "p": material("shininess", 12.0),
    "normals": lambda: session.set_value("objects[0].normals", "face"),
    "light colour": lambda: session.set_value("lights[0].color", [0.5, 0.7, 0.9]),
    "light position": lambda: session.set_value("lights[1].position", [-0.5, 0.4, 1.9]),
    "add a light": lambda: session.add_light({"type": "point", "position": [0.0, 1.0, 2.0]}),
    "ambient": lambda: session.set_value("ambient.color", [0.3, 0.2, 0.1]),
    "gamma": lambda: session.set_value("render.gamma", 2.2),
    "fov": lambda: session.set_value("camera.fov_y", 50.0),
    "near": lambda: session.set_value("camera.near", 0.2),
    "far": lambda: session.set_value("camera.far", 60.0),
    "mode": lambda: session.set_view(mode="gouraud"),
    "terms": lambda: session.set_view(terms=("ambient", "diffuse")),
    "specular": lambda: session.set_view(specular="blinn"),
    "p steps": lambda: session.set_view(p_steps=2),
    "message": lambda: setattr(gui.controls, "message", "a refused value"),
    "wide p": lambda: setattr(gui.controls, "wide_p", True),
    "notice": lambda: session.notices.add("saved scene.toml"),
    "markers": lambda: setattr(gui, "markers", True),
    "orbit with markers": lambda: session.orbit(6.0, 2.0),
    "panel and HUD off": lambda: (setattr(gui, "panel", False), setattr(gui, "hud", False)),
    "a light chosen, only the markers shown": lambda: session.set_view(light=0),
    "markers off": lambda: (setattr(gui, "markers", False), setattr(gui, "panel", True), setattr(gui, "hud", True)),
    "compare": lambda: session.set_view(compare=True),
    "ui scale": lambda: gui.step_scale(1),
    "hud off": lambda: setattr(gui, "hud", False),
    "orbit, HUD off": lambda: session.orbit(6.0, 2.0),
}
for _ in range(6):
    view.draw()
facts = {}
for name, step in steps.items():
    before = len(builds)
    step()
    during = len(builds) - before
    for _ in range(4):  # the window draws on while ImGui settles (`Gui.settling`)
        view.draw()
    built, shown = len(builds) - before - during, lists()
    gui._built_for = None
    view.draw()
    facts[name] = {"built": built, "during": during, "same": shown == lists()}
    for _ in range(4):  # the fresh build settles too, before the next step
        view.draw()
(out / "reuse.json").write_text(json.dumps(facts))
view.close()
"""


def panel_reuse(scene: Path, out: Path, env: dict[str, str]) -> dict[str, dict[str, bool]]:
    """Run REUSE_SCRIPT on `scene`; per step, how many frames built ImGui's lists during it ("during": a drag
    draws its own frames) and in the four after it ("built"), and whether the last frame's lists equal a fresh
    build's."""
    done = subprocess.run([sys.executable, "-c", REUSE_SCRIPT, str(scene), str(out)], env=env, capture_output=True,
                          text=True, timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    return json.loads((out / "reuse.json").read_text())
