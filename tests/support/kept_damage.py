"""A window beside a held panel whose frames clear and draw only what the last frame drew over the background
(`window/damage.py`), run in a child process under the test's Xvfb, in the single or the comparison view: the
object moves across the scene's area and under the HUD, a notice comes and goes, the HUD's text changes, the
background changes. Every frame's screen is saved, to compare with the same frames drawn on a screen taken to keep
nothing (every frame drawn whole).

    python -c DAMAGE_SCRIPT SCENE OUT MODE VIEW    (MODE "kept" or "copied", VIEW "single", "compare" or
                                                   "corners" (single, meshes boxed by their box's corners); writes
                                                   OUT/MODE-VIEW.npy and OUT/MODE-VIEW.json)
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

DAMAGE_SCRIPT = """
import json, sys
from pathlib import Path

import numpy as np

import shading_lab.window.app as app
from shading_lab.paths import SHADER_DIR
from shading_lab.window.glfw_window import KEPT_FRAMES

scene, out, mode, shown = Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3], sys.argv[4]
view = app.View(scene, size=(640, 400), shader_dir=SHADER_DIR, out_dir=out, vsync=False)
view.gui.panel = view.gui.hud = True
view.canvas.keeps_pixels = mode == "kept"
session = view.session
session.zoom(-6.0)  # a small sphere: most of the view is background
if shown == "compare":
    session.set_view(compare=True)
if shown == "corners":  # every mesh boxed by its box's corners, as a large one is
    import shading_lab.window.draw as drawing
    drawing.EXACT_BOX_VERTICES = 0
now = [0.0]
session.notices.clock = lambda: now[0]
height = view.window_size()[1]
for _ in range(KEPT_FRAMES + 2):
    view.draw()
facts = {"foreground kept": 0, "cleared": [], "frames": 0}
real_plan = view.damage.plan


def plan(area, *args):
    box, draw_foreground = real_plan(area, *args)
    facts["cleared"].append(box[2] * box[3] / (area[2] * area[3]))
    facts["foreground kept"] += not draw_foreground
    return box, draw_foreground


view.damage.plan = plan
orbit = lambda: session.orbit(3.0, 0.0)
steps = [lambda: session.pan(-12.0, 0.0, height)] * 4 + [lambda: session.pan(0.0, 16.0, height)] * 6
steps += [lambda: (session.notices.add("a notice over the scene"), orbit()), orbit,
          lambda: (now.__setitem__(0, 100.0), orbit()), orbit,
          lambda: session.set_view(p_steps=3), orbit, orbit, orbit, orbit,  # the panel changed: held again after
          lambda: (session.set_value("render.background", [0.3, 0.1, 0.1]), orbit()), orbit,
          lambda: session.pan(40.0, 30.0, height), orbit]
screens = []
for step in steps:  # each step changes the scene: every frame redraws it beside the held panel
    step()
    view.draw()
    screens.append(view.read_screen(view.framebuffer_size()))
facts["frames"] = len(screens)
np.save(out / f"{mode}-{shown}.npy", np.stack(screens))
(out / f"{mode}-{shown}.json").write_text(json.dumps(facts))
view.close()
"""


def kept_damage(scene: Path, out: Path, env: dict[str, str], mode: str, shown: str = "single"
                ) -> tuple[dict, np.ndarray]:
    """Run DAMAGE_SCRIPT on `scene` in `mode` and view `shown`; its facts and every step's screen (steps, H, W,
    3)."""
    done = subprocess.run([sys.executable, "-c", DAMAGE_SCRIPT, str(scene), str(out), mode, shown], env=env,
                          capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    name = f"{mode}-{shown}"
    return json.loads((out / f"{name}.json").read_text()), np.load(out / f"{name}.npy")
