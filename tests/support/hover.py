"""A window that is only hovered: run in a child process under the test's Xvfb, it counts the scene draws of
frames that only ImGui changes and of one camera move, and how much of the picture right of the panel changed.

    python -c HOVER_SCRIPT SCENE OUT ERROR HOVER_Y    (ERROR: "none" or an error view target; writes OUT/counts.json)
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

HOVER_SCRIPT = """
import json, sys
from dataclasses import replace
from pathlib import Path

import numpy as np

import shading_lab.window.app as app
from shading_lab.paths import SHADER_DIR

scene, out, error, hover_y = Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3], float(sys.argv[4])
view = app.View(scene, size=(400, 300), shader_dir=SHADER_DIR, out_dir=out, vsync=False)
view.gui.panel = view.gui.hud = True
if error != "none":
    view.session.state = replace(view.session.state, error=error)
real, calls = app.draw_view, []
app.draw_view = lambda *a, **k: calls.append(1) or real(*a, **k)
for _ in range(3):
    view.draw()
settled = view.read_screen(view.framebuffer_size())
counts = {"settle": len(calls)}
rect = view.gui.controls.rects["panel"]
for i in range(6):
    view.gui.cursor(rect[0] + 20 + 5 * i, rect[1] + hover_y)
    view.draw()
counts["hover"] = len(calls) - counts["settle"]
hovered = view.read_screen(view.framebuffer_size())
left = int(rect[2]) + 1
counts["changed right of the panel"] = int((np.abs(hovered[:100, left:].astype(int) - settled[:100, left:]) > 2).sum())
view.session.orbit(10.0, 0.0)
view.draw()
counts["orbit"] = len(calls) - counts["settle"] - counts["hover"]
(out / "counts.json").write_text(json.dumps(counts))
view.close()
"""


def hover_counts(scene: Path, out: Path, env: dict[str, str], error: str | None = None,
                 hover_y: float = 60.0) -> dict[str, int]:
    """Run HOVER_SCRIPT on `scene` (in the error view against `error`, if given) with the mouse `hover_y` window
    units below the panel's top, and return its counts."""
    done = subprocess.run([sys.executable, "-c", HOVER_SCRIPT, str(scene), str(out), error or "none",
                           str(hover_y)], env=env, capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    return json.loads((out / "counts.json").read_text())
