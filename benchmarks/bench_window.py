"""Frames per second of the interactive window, per mode, for the teapot at 1280×720.

Runs the real `View` (glfw window, default framebuffer, swap) under its own Xvfb unless `--display` names
one, with vsync off (`glfw.swap_interval(0)`), and draws frames back to back: each repeat times
`--frames` frames ending in glFinish, and the table shows the median of `--repeats` repeats (min–max
beside it). Under Xvfb the GL is Mesa's llvmpipe, so this measures the CPU rasterizer plus the copy of
each frame to the X server; the row without objects is that fixed cost (clear, Python per frame, swap).

The panel rows draw Phong with and without the ImGui layer (the control panel and the HUD line, built every
frame); their difference is what the panel costs a frame. "phong + panel" is the window's way: the panel's
windows come from their cached layer (drawn again only when their lists change; here they do not, as while
the view is orbited or a key is pressed), "phong + panel redrawn" draws the panel afresh every frame, as
while a slider is dragged. The last line counts the GLSL programs built while p is dragged through 60 values
with the panel open (only a change of features builds one: expect 0).

    .venv/bin/python benchmarks/bench_window.py [--size 1280x720] [--frames 60] [--repeats 5] [--json out.json]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Iterator

from common import frame_rates, load_text, window


@contextlib.contextmanager
def redrawn(gui, cached: bool) -> Iterator[None]:
    """With `cached` False, the panel drawn afresh every frame (its layer's cache bypassed): the worst case, a
    panel whose lists change every frame, as while a slider is dragged."""
    if gui is not None and not cached:
        gui.render = lambda target, fb_size: gui.renderer.render(gui.imgui.get_draw_data(), target, fb_size)
    try:
        yield
    finally:
        if gui is not None:
            vars(gui).pop("render", None)


def measure(view, mode: str, compare: bool, frames: int, repeats: int, gui=None, cached: bool = True) -> list[float]:
    """Frames per second of each repeat (`common.frame_rates`); `gui` None: no ImGui layer; `cached` False: the
    panel drawn afresh every frame."""
    view.gui = gui
    view.session.set_view(mode=mode, compare=compare)
    with redrawn(gui, cached):
        return frame_rates(view, frames, repeats)


def program_builds_while_dragging_p(view, gui) -> int:
    """GLSL programs compiled while the first material's p goes from 1 to 1000 in 60 frames, panel open."""
    import shading_lab.gpu.renderer as gpu

    view.gui = gui
    view.session.set_view(mode="phong", compare=False)
    view.draw()
    builds, real = [], gpu.compile_program
    gpu.compile_program = lambda *a, **k: builds.append(1) or real(*a, **k)
    try:
        for i in range(60):
            view.session.set_value("objects[0].material.shininess", 1000.0 ** (i / 59))
            view.draw()
    finally:
        gpu.compile_program = real
    return len(builds)


def panel_alone_ms(view, gui, frames: int, cached: bool = True) -> list[float]:
    """Milliseconds of the ImGui layer alone per frame (build the panel and HUD, draw them, glFinish), no scene:
    a figure less shaken by the machine's load than the difference of two frame rates."""
    view.gui = gui
    size = view.framebuffer_size()
    times = []
    with redrawn(gui, cached):
        for _ in range(frames):
            start = time.perf_counter()
            view._gui_frame(size)
            gui.render(view.ctx.screen, size)
            view.ctx.finish()
            times.append(1000 * (time.perf_counter() - start))
    return times


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--size", default="1280x720")
    parser.add_argument("--frames", type=int, default=60)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--scene", type=Path, help="scene file (default: scenes/teapot.toml, one light of each type)")
    parser.add_argument("--display", help="use this X display instead of starting Xvfb")
    parser.add_argument("--json", type=Path, help="also write the results here")
    args = parser.parse_args()
    size = tuple(int(v) for v in args.size.lower().split("x"))

    from shading_lab.paths import SCENE_DIR
    from shading_lab.scene import MODES

    scene = args.scene or SCENE_DIR / "teapot.toml"
    with window(scene, size, args.display) as view:
        gui = view.gui
        if gui is None:
            parser.error("the panel rows need imgui-bundle (pip install 'shading-lab[panel]')")
        view.draw()
        info = view.ctx.info
        rows = [(m, measure(view, m, False, args.frames, args.repeats)) for m in MODES]
        rows.append(("compare (2x2)", measure(view, "phong", True, args.frames, args.repeats)))
        for label, with_gui, cached in (("phong, no panel", None, True), ("phong + panel", gui, True),
                                        ("phong + panel redrawn", gui, False)):
            rows.append((label, measure(view, "phong", False, args.frames, args.repeats, with_gui, cached)))
        builds = program_builds_while_dragging_p(view, gui)
        alone = panel_alone_ms(view, gui, args.frames * args.repeats)
        alone_redrawn = panel_alone_ms(view, gui, args.frames * args.repeats, cached=False)
        triangles = view.triangles
        view.session.edited = replace(view.session.edited, objects=())
        rows.append(("no objects", measure(view, "phong", False, args.frames, args.repeats)))

    print(f"{scene.name}: window {size[0]}x{size[1]}, {triangles} triangles, vsync off, "
          f"{info['GL_RENDERER']} ({info['GL_VERSION']})")
    load = os.getloadavg()[0]
    print(f"median of {args.repeats} repeats of {args.frames} frames each; load average {load_text()}")
    print(f"{'mode':<22} {'fps':>8} {'ms/frame':>9}   range (fps)")
    for mode, rates in rows:
        med = statistics.median(rates)
        print(f"{mode:<22} {med:8.1f} {1000 / med:9.2f}   {min(rates):.1f}-{max(rates):.1f}")
    rates = dict(rows)
    bare, panel, redrawn = (statistics.median(rates[k]) for k in ("phong, no panel", "phong + panel",
                                                                   "phong + panel redrawn"))
    print(f"panel: {1000 / panel - 1000 / bare:+.2f} ms a frame (Phong {panel:.1f} fps with it, {bare:.1f} without, "
          f"ratio {panel / bare:.3f}); redrawn every frame {1000 / redrawn - 1000 / bare:+.2f} ms")
    for label, values in (("panel alone", alone), ("panel alone, redrawn", alone_redrawn)):
        print(f"{label} (build, draw, glFinish; no scene): median {statistics.median(values):.2f} ms, "
              f"range {min(values):.2f}-{max(values):.2f} ms over {len(values)} frames")
    print(f"programs built while p was dragged through 60 values: {builds}")
    if args.json:
        args.json.write_text(json.dumps({
            "scene": str(scene), "size": size, "triangles": triangles, "renderer": info["GL_RENDERER"], "vsync": False,
            "frames": args.frames, "repeats": args.repeats, "load_average": load,
            "fps": {mode: {"median": statistics.median(r), "all": r} for mode, r in rows},
            "panel_ms": 1000 / panel - 1000 / bare, "panel_redrawn_ms": 1000 / redrawn - 1000 / bare,
            "program_builds_dragging_p": builds, "panel_alone_ms": statistics.median(alone),
            "panel_alone_redrawn_ms": statistics.median(alone_redrawn),
        }, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
