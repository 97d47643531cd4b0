"""A window whose camera moves beside an unchanged panel, run in a child process under the test's Xvfb: with the
screen keeping its pixels (llvmpipe on X11) the panel's layer is not copied again, and the picture equals the one
drawn with the panel copied every frame; a screen that did not keep them is caught on the first frame that relies
on it.

    python -c KEPT_SCRIPT SCENE OUT MODE VIEW    (writes OUT/MODE-VIEW.json and OUT/MODE-VIEW.npy)

MODE: "kept"; "copied" says the screen keeps nothing; "trashed" fills the back buffer with magenta before the first
frame that would leave the panel, as a window system that discards its buffers would leave it; "fallback" makes
every build fail while the last good state is the error view's, which clears all of the screen. VIEW: "single", or
"compare" (the comparison view with its markers, wireframe and normals).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

KEPT_SCRIPT = """
import json, sys
from dataclasses import replace
from pathlib import Path

import numpy as np

import shading_lab.window.app as app
from shading_lab.paths import SHADER_DIR
from shading_lab.window.glfw_window import KEPT_FRAMES

scene, out, mode, shown = Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3], sys.argv[4]
view = app.View(scene, size=(480, 300), shader_dir=SHADER_DIR, out_dir=out, vsync=False)
view.gui.panel = view.gui.hud = True
if shown == "compare":
    view.gui.markers = True
    view.session.state = replace(view.session.state, compare=True, wireframe=True, normals=True)
found = view.canvas.keeps_pixels
view.canvas.keeps_pixels = mode != "copied"


class Counting:
    def __init__(self, vao):
        self.vao, self.renders = vao, 0

    def render(self, *args, **kwargs):
        self.renders += 1
        return self.vao.render(*args, **kwargs)

    def release(self):
        self.vao.release()


copies = view.gui.renderer._copy_vao = Counting(view.gui.renderer._copy_vao)
for _ in range(KEPT_FRAMES + 1):
    view.draw()
settled = copies.renders
if mode == "trashed":
    view.screen.use()
    view.screen.clear(1.0, 0.0, 1.0)
if mode == "fallback":
    view._good = replace(view.state, error="phong")
    view._build = lambda state: False
for _ in range(6):
    view.session.orbit(4.0, 1.0)
    view.draw()
orbit = copies.renders - settled
view.session.orbit(4.0, 1.0)
view.session.notices.add("a notice over the scene")
view.draw()
np.save(out / f"{mode}-{shown}.npy", view.read_screen(view.framebuffer_size()))
(out / f"{mode}-{shown}.json").write_text(json.dumps({"found": found, "keeps": view.canvas.keeps_pixels,
                                              "checked": view.canvas.pixels_checked, "orbit copies": orbit,
                                              "panel": view.gui.controls.rects["panel"]}))
view.close()
"""


def kept_screen(scene: Path, out: Path, env: dict[str, str], mode: str, shown: str = "single"
                ) -> tuple[dict, np.ndarray]:
    """Run KEPT_SCRIPT on `scene` in `mode` with `shown` ("single" or "compare"); its facts and the last frame's
    screen."""
    done = subprocess.run([sys.executable, "-c", KEPT_SCRIPT, str(scene), str(out), mode, shown], env=env,
                          capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    name = f"{mode}-{shown}"
    return json.loads((out / f"{name}.json").read_text()), np.load(out / f"{name}.npy")
