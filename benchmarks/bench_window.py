"""The window against the floor: the lab's `View` and a bare glfw + moderngl loop (`bare_window.py`: the same
mesh, the same lights per pixel, nothing of the lab), alternated in one run in one window, with their ratio.

Runs the real `View` (glfw window, default framebuffer, swap) under its own Xvfb unless `--display` names
one, vsync off, the camera orbiting a step every frame in both loops (the view a drag shows: the lab's scene is
drawn again each frame, not kept). Each round times `--frames` frames of every loop in turn, ended by glFinish;
the table shows the median over `--rounds` rounds and the time per frame's ratio to the bare loop's. Under Xvfb
the GL is Mesa's llvmpipe, so this measures the CPU rasterizer plus the copy of each frame to the X server: on
a shared machine quote the load beside it (printed).

Rows: the bare loop; the lab's Phong without ImGui ("no panel"), with the panel and HUD (cached layer), the bare
loop that also copies a picture of the panel to the window's left edge each frame (the floor of a window with an
unchanged panel: `bare_window.py`), the
comparison view and the error view (against Phong, as the teapot has no exact surface: Gouraud against it, and
Phong against itself), all without ImGui but the panel row. Then: the main thread's CPU time a frame of the lab
beyond the bare loop's (Python and the lab's extra GL calls), the panel alone (build, draw, glFinish; no scene;
left where the screen keeps it, as the window does, and copied every frame, as where the screen keeps nothing),
how many scene draws 30 ImGui-only frames (a hover) made (expect 0: they copy the scene's last picture), and the
GLSL programs built while p is dragged through 60 values with the panel open (expect 0). `--loops` keeps the
bare and Phong rows and the named ones only, and leaves the panel's figures out.

    .venv/bin/python benchmarks/bench_window.py [--size 1280x720] [--frames 30] [--rounds 3] [--json out.json]
        [--loops ROWS]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Iterator

from common import load_text, window

ORBIT_PX = 2.0
"""The drag each frame, in window units (`camera.ORBIT_RAD_PER_PX` radians each)."""


def lab_rates(view, frames: int) -> tuple[float, float]:
    """(frames per second, main-thread CPU ms a frame) of `frames` frames, the camera orbiting each frame."""
    view.ctx.finish()
    start, cpu = time.perf_counter(), time.thread_time()
    for _ in range(frames):
        view.session.orbit(ORBIT_PX, 0.0)
        view.draw()
    view.ctx.finish()
    return frames / (time.perf_counter() - start), 1000 * (time.thread_time() - cpu) / frames


ERROR_LOOPS = {"error view": "gouraud", "error phong/phong": "phong"}
"""The error view's rows, against Phong (the teapot has no exact surface), by the mode shown: Gouraud (what E
shows on a Gouraud teapot; two images drawn) and Phong (one image, compared with itself: the comparison view's
Phong quadrant)."""


def configure(view, gui, loop: str) -> None:
    """The view as one loop of the table draws it."""
    view.gui = gui if loop == "phong + panel" else None
    state = replace(view.session.state, mode=ERROR_LOOPS.get(loop, "phong"), compare=loop == "compare", error=None)
    view.session.state = replace(state, error="phong") if loop in ERROR_LOOPS else state


def hover_scene_draws(view, gui, frames: int = 30) -> tuple[int, float]:
    """Scene draws and median ms of `frames` frames in which only the mouse moved over the panel."""
    import shading_lab.window.draw as drawing

    configure(view, gui, "phong + panel")
    view.draw()
    view.draw()
    calls, real = [], drawing.draw_view
    drawing_app = sys.modules["shading_lab.window.app"]
    drawing_app.draw_view = lambda *a, **k: calls.append(1) or real(*a, **k)
    times = []
    try:
        rect = gui.controls.rects.get("panel", (0, 0, 100, 100))
        for i in range(frames):
            gui.cursor(rect[0] + 10 + i % 50, rect[1] + 40 + i % 200)
            start = time.perf_counter()
            view.draw()
            view.ctx.finish()
            times.append(1000 * (time.perf_counter() - start))
    finally:
        drawing_app.draw_view = real
    return len(calls), statistics.median(times)


@contextlib.contextmanager
def redrawn(gui, cached: bool) -> Iterator[None]:
    """With `cached` False, the panel drawn afresh every frame (its layer's cache bypassed): the worst case, a
    panel whose lists change every frame, as while a slider is dragged."""
    if gui is not None and not cached:
        gui.render = lambda target, fb_size, held=False: gui.renderer.render(gui.imgui.get_draw_data(), target, fb_size)
    try:
        yield
    finally:
        if gui is not None:
            vars(gui).pop("render", None)


def program_builds_while_dragging_p(view, gui) -> int:
    """GLSL programs compiled while the first material's p goes from 1 to 1000 in 60 frames, panel open."""
    import shading_lab.gpu.programs as gpu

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


def panel_picture(view, gui):
    """The panel's pixels as the lab's window shows them (uint8 (h, w, 4), rows top-down): the picture the bare
    loop copies each frame for the floor of a window with its panel open."""
    import numpy as np

    configure(view, gui, "phong + panel")
    for _ in range(3):
        view.draw()
    fb, window_size = view.framebuffer_size(), view.window_size()
    right = round(gui.controls.rects["panel"][2] * fb[0] / window_size[0])
    screen = view.read_screen(fb)[:, :right]
    return np.concatenate([screen, np.full((*screen.shape[:2], 1), 255, np.uint8)], axis=2)


def panel_alone_ms(view, gui, frames: int, cached: bool = True, keep: bool = True) -> list[float]:
    """Milliseconds of the ImGui layer alone per frame (build the panel and HUD, draw them, glFinish), no scene:
    a figure less shaken by the machine's load than the difference of two frame rates. `keep`: as the window does
    it, the unchanged panel left where a screen that keeps its pixels holds it (`View._panel_held`); False: copied
    every frame, as on a screen that does not."""
    view.gui = gui
    size = view.framebuffer_size()
    times = []
    with redrawn(gui, cached):
        for _ in range(frames):
            start = time.perf_counter()
            view._gui_frame(size)
            held = keep and view.canvas.keeps_pixels and gui.panel_box(size) is not None
            gui.render(view.ctx.screen, size, held=held)
            view.ctx.finish()
            times.append(1000 * (time.perf_counter() - start))
    return times


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--size", default="1280x720")
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--scene", type=Path, help="scene file (default: scenes/teapot.toml, one light of each type)")
    parser.add_argument("--display", help="use this X display instead of starting Xvfb")
    parser.add_argument("--json", type=Path, help="also write the results here")
    parser.add_argument("--loops", help="only these rows beside the bare and Phong ones, comma-separated (say "
                        "'error view,error phong/phong'), and none of the panel's figures")
    args = parser.parse_args()
    size = tuple(int(v) for v in args.size.lower().split("x"))

    import numpy as np

    from bare_window import BareLoop
    from shading_lab.draw_list import prepare
    from shading_lab.window.camera import ORBIT_RAD_PER_PX

    from shading_lab.paths import SCENE_DIR

    scene = args.scene or SCENE_DIR / "teapot.toml"
    loops = ("bare", "phong, no panel", "phong + panel", "compare", *ERROR_LOOPS)
    if args.loops:
        loops = ("bare", "phong, no panel", *(name for name in loops[2:] if name in args.loops.split(",")))
    with window(scene, size, args.display) as view:
        gui = view.gui
        if gui is None:
            parser.error("the panel rows need imgui-bundle (pip install 'shading-lab[panel]')")
        load_before = load_text()
        fb = view.framebuffer_size()
        configure(view, gui, "phong, no panel")
        view.draw()
        lab_image = view.read_screen(fb)
        bare = BareLoop(view.window, view.ctx, prepare(view.session.shown(), mode="phong", size=fb),
                        -ORBIT_PX * ORBIT_RAD_PER_PX)
        bare.angle -= bare.step
        bare.draw()
        bare_image = view.read_screen(fb)
        same = int(np.abs(lab_image.astype(int) - bare_image).max())
        bares = {"bare": bare}
        if "phong + panel" in loops:
            bares["bare + panel copy"] = BareLoop(view.window, view.ctx,
                                                  prepare(view.session.shown(), mode="phong", size=fb),
                                                  -ORBIT_PX * ORBIT_RAD_PER_PX, panel=panel_picture(view, gui))
            loops = (*loops[:3], "bare + panel copy", *loops[3:])
            picture = bares["bare + panel copy"].panel_picture
            bares["bare + panel copy"].draw()
            copied = view.read_screen(fb)[:picture.shape[0], :picture.shape[1]]
            print(f"the bare loop's panel copy against the lab's panel: max difference "
                  f"{int(np.abs(copied.astype(int) - picture[..., :3]).max())} levels (8-bit)")
        results: dict[str, list[tuple[float, float]]] = {name: [] for name in loops}
        for name in loops:
            if name in bares:
                bares[name].rates(5)
            else:
                configure(view, gui, name)
                lab_rates(view, 5)
        for _ in range(args.rounds):
            for name in loops:
                if name in bares:
                    results[name].append(bares[name].rates(args.frames))
                else:
                    configure(view, gui, name)
                    results[name].append(lab_rates(view, args.frames))
        for loop in bares.values():
            loop.release()
        panel = "phong + panel" in loops
        hover_draws, hover_ms = hover_scene_draws(view, gui) if panel else (None, None)
        builds = program_builds_while_dragging_p(view, gui) if panel else None
        alone = panel_alone_ms(view, gui, args.frames * args.rounds) if panel else None
        copied = panel_alone_ms(view, gui, args.frames * args.rounds, keep=False) if panel else None
        triangles = view.triangles
        info = view.ctx.info
        load_after = load_text()

    print(f"{scene.name}: window {size[0]}x{size[1]}, {triangles} triangles, vsync off, camera orbiting, "
          f"{info['GL_RENDERER']} ({info['GL_VERSION']})")
    print(f"median of {args.rounds} alternated rounds of {args.frames} frames; load average {load_before} before, "
          f"{load_after} after")
    print(f"the bare loop's first frame against the lab's: max difference {same} levels (8-bit)")
    def slower(name: str, than: str) -> list[float]:
        """Time a frame of `name` over `than`'s, round by round (each pair measured a few seconds apart)."""
        return [t / n for (n, _), (t, _) in zip(results[name], results[than])]

    print("x bare: the median over the rounds of each round's ratio of times a frame (range beside it)")
    print(f"{'loop':<18} {'fps':>7} {'ms/frame':>9} {'x bare':>7} {'range':>12} {'cpu ms':>7}   range (fps)")
    for name in loops:
        rates = [r for r, _ in results[name]]
        ms = 1000 / statistics.median(rates)
        cpu = statistics.median(c for _, c in results[name])
        x = slower(name, "bare")
        print(f"{name:<18} {1000 / ms:7.1f} {ms:9.2f} {statistics.median(x):7.3f} {min(x):5.2f}-{max(x):5.2f} "
              f"{cpu:7.2f}   {min(rates):.1f}-{max(rates):.1f}")
    for name in ("compare", *ERROR_LOOPS):
        if name not in loops:
            continue
        x = slower(name, "phong, no panel")
        print(f"{name}: {statistics.median(x):.2f}x the single Phong view's time ({min(x):.2f}-{max(x):.2f})")
    extra = statistics.median(c for _, c in results["phong, no panel"]) - statistics.median(
        c for _, c in results["bare"])
    print(f"main-thread CPU a frame beyond the bare loop's (lab's Python and extra GL calls): {extra:+.2f} ms")
    if panel:
        kept = "left where the screen keeps it" if view.canvas.keeps_pixels else "copied: this screen keeps nothing"
        print(f"panel alone (build, draw, glFinish; no scene; {kept}): median {statistics.median(alone):.2f} ms, "
              f"range {min(alone):.2f}-{max(alone):.2f} ms over {len(alone)} frames")
        print(f"panel alone, copied every frame (a screen that does not keep its pixels): median "
              f"{statistics.median(copied):.2f} ms, range {min(copied):.2f}-{max(copied):.2f} ms")
        print(f"30 ImGui-only frames (hover): {hover_draws} scene draws, median {hover_ms:.2f} ms a frame")
        print(f"programs built while p was dragged through 60 values: {builds}")
    if args.json:
        args.json.write_text(json.dumps({
            "scene": str(scene), "size": size, "triangles": triangles, "renderer": info["GL_RENDERER"], "vsync": False,
            "frames": args.frames, "rounds": args.rounds, "load_before": load_before, "load_after": load_after,
            "loops": {name: {"fps": [r for r, _ in v], "cpu_ms": [c for _, c in v]} for name, v in results.items()},
            "bare_vs_lab_max_levels": same, "cpu_beyond_bare_ms": extra,
            "panel_alone_ms": statistics.median(alone) if panel else None, "screen_keeps_pixels": view.canvas.keeps_pixels,
            "panel_alone_copied_ms": statistics.median(copied) if panel else None,
            "hover_scene_draws": hover_draws, "hover_ms": hover_ms, "program_builds_dragging_p": builds,
        }, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
