"""Time the live error view against the exact surface: an icosphere (3 subdivisions) at 640×480 on llvmpipe.

    .venv/bin/python benchmarks/bench_error_view.py [--repeats R] [--frames N] [--size WxH] [--backend egl|osmesa]
    .venv/bin/python benchmarks/bench_error_view.py --window [--repeats R] [--frames N] [--size WxH]

One error-view frame is what the window does each frame (`errorview.gpu_map.LiveErrorView`): draw the mode into a
float32 texture, ray-cast the exact surfaces straight into the heatmap and per-pixel figures (exact.frag's
ERROR_MAP variant), add the figures up over tiles on the GPU, read back the tiles for RMSE / max / silhouette
mismatch, and read the heatmap back (a window draws it instead, which costs less). The plain Phong frame (draw
plus float32 read-back) is timed in the same run, alternating frame by frame, so both see the same machine.
Each of R repeats times N frames of each; a repeat's figure is its median frame, and the result the median over
the repeats (with their range). `--numpy` times the headless path instead (both images read back, difference,
full figures and heatmap in NumPy). Prints the medians, their ratio, the frame rate, the GL renderer and the
load average before and after (the machine is shared: quote them with the figures). The target is
≥ 30 fps for the error view.

`--window` times the real window instead (`View` under its own Xvfb, vsync off, the default framebuffer and the
swap): E set to the truth, the camera orbited by one pixel before every frame (so the map, its figures and its
legend change each frame, as while a user orbits), with the panel hidden and shown; and plain Phong, orbited the
same way, in the same run. Each repeat times N frames back to back ending in glFinish.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

from common import frame_rates, load_text, window

ROOT = Path(__file__).resolve().parent.parent
TARGET_FPS = 30.0
SCENE = ROOT / "scenes" / "default.toml"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--frames", type=int, default=20)
    parser.add_argument("--size", default="640x480")
    parser.add_argument("--mode", default="gouraud", choices=("flat", "gouraud", "phong"))
    parser.add_argument("--backend", default="auto", choices=("auto", "egl", "osmesa"))
    parser.add_argument("--numpy", action="store_true", help="time the NumPy error map instead of the GPU one")
    parser.add_argument("--window", action="store_true", help="time the real window (Xvfb) while it orbits")
    args = parser.parse_args(argv)
    sys.path.insert(0, str(ROOT))
    if args.window:
        return window_main(args)
    from shading_lab.commands.common import parse_size
    from shading_lab.errorview.errormap import error_map
    from shading_lab.errorview.heatmap import heatmap
    from shading_lab.errorview.gpu_map import LiveErrorView
    from shading_lab.draw_list import prepare
    from shading_lab.gpu.renderer import Renderer
    from shading_lab.scene import load_scene

    scene = load_scene(SCENE)
    subdivisions = dict(scene.objects[0].params)["subdivisions"]
    size = parse_size(args.size)
    draw_list = prepare(scene, mode=args.mode, size=size)
    phong = prepare(scene, mode="phong", size=size)
    with Renderer(backend=args.backend) as renderer:
        live = LiveErrorView(renderer)

        def error_view() -> None:
            if args.numpy:
                heatmap(error_map(renderer, draw_list, "truth", exact=live.exact))
            else:
                live.draw(draw_list)
                live.figures()
                live.read_heatmap()

        def plain() -> None:
            renderer.draw(phong)
            renderer.read()

        for run in (error_view, plain):
            run()
        load_before = load_text()
        rounds: dict[str, list[float]] = {"error view": [], "phong": []}
        ratios: list[float] = []
        for _ in range(args.repeats):
            times: dict[str, list[float]] = {name: [] for name in rounds}
            for _ in range(args.frames):
                for name, run in (("error view", error_view), ("phong", plain)):
                    start = time.perf_counter()
                    run()
                    times[name].append(time.perf_counter() - start)
            for name, values in times.items():
                rounds[name].append(statistics.median(values) * 1e3)
            ratios.append(rounds["error view"][-1] / rounds["phong"][-1])
        print(f"scene {SCENE.name} (icosphere, {subdivisions} subdivisions), {size[0]}x{size[1]}, "
              f"{args.mode} against the exact surface ({'NumPy' if args.numpy else 'GPU'} map), "
              f"on {renderer.renderer_string}")
        live.release()
    print(f"  {args.repeats} repeats of {args.frames} frames each, alternating; median over the repeats of each "
          "repeat's median frame")
    median = {k: statistics.median(v) for k, v in rounds.items()}
    for name, ms in median.items():
        lo, hi = min(rounds[name]), max(rounds[name])
        print(f"  {name:<11} {ms:7.2f} ms ({1e3 / ms:5.1f} fps; repeats {lo:.2f} to {hi:.2f} ms)")
    print(f"  ratio error view / phong: {statistics.median(ratios):.2f} (median of the repeats' ratios; "
          f"{min(ratios):.2f} to {max(ratios):.2f})")
    print(f"  load average {load_before} before, {load_text()} after")
    fps = 1e3 / median["error view"]
    print(f"  target ≥ {TARGET_FPS:g} fps: {'met' if fps >= TARGET_FPS else 'NOT met'} ({fps:.1f} fps)")
    return 0


def window_main(args: argparse.Namespace) -> int:
    """The `--window` rows: frames per second of the window's error view and of plain Phong, orbiting."""
    import dataclasses

    from shading_lab.commands.common import parse_size

    size = parse_size(args.size)
    rows: list[tuple[str, list[float]]] = []
    with window(SCENE, size) as view:
        gui = view.gui
        load_before = load_text()
        for label, mode, error in ((f"error view, {args.mode}", args.mode, "truth"),
                                   ("phong, no error view", "phong", None)):
            for shown, with_gui in (("panel hidden", None), ("panel shown", gui)):
                if shown == "panel shown" and gui is None:
                    continue
                view.gui = with_gui
                view.session.set_view(mode=mode, compare=False)
                view.session.state = dataclasses.replace(view.session.state, error=error)
                rates = frame_rates(view, args.frames, args.repeats, before=lambda: view.session.orbit(1, 0))
                rows.append((f"{label} ({shown})", rates))
        text = " | ".join(view.error_layer.last_text)
        info = view.ctx.info
    print(f"the window: scene {SCENE.name}, {size[0]}x{size[1]}, vsync off, orbiting 1 px a frame, on "
          f"{info['GL_RENDERER']} ({info['GL_VERSION']})")
    print(f"  median of {args.repeats} repeats of {args.frames} frames each; last map: {text}")
    for label, rates in rows:
        med = statistics.median(rates)
        print(f"  {label:<36} {med:6.1f} fps ({1e3 / med:6.2f} ms; repeats {min(rates):.1f} to {max(rates):.1f} fps)")
    print(f"  load average {load_before} before, {load_text()} after")
    for label, rates in (row for row in rows if row[0].startswith("error view")):
        fps = statistics.median(rates)
        print(f"  target ≥ {TARGET_FPS:g} fps, {label}: {'met' if fps >= TARGET_FPS else 'NOT met'} ({fps:.1f} fps)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
