"""Time the NumPy reference against the GPU on the teapot at 512×512, mode by mode.

    .venv/bin/python benchmarks/bench_reference.py [SCENE] [--repeats N] [--backend egl|osmesa] [--profile]

Prints, per mode, the median seconds of the reference (`render_draw_list`) and of the GPU (draw plus
read-back, program compiled beforehand) over N repeats, and their ratio. The target is the
reference under 2 s in Phong mode on the 2-core llvmpipe machine; `--profile` shows where the reference's
time on a Phong image goes, split between rasterizer and shading.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SIZE = (512, 512)
TARGET_PHONG_SECONDS = 2.0


def _median_seconds(run, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _profile(draw_list) -> None:
    from shading_lab.reference.render import render_draw_list

    prof = cProfile.Profile()
    prof.enable()
    render_draw_list(draw_list)
    prof.disable()
    stats = pstats.Stats(prof)
    total = stats.total_tt
    by_module: dict[str, float] = {}
    for (filename, _, _), (_, _, tottime, _, _) in stats.stats.items():
        key = Path(filename).name if "shading_lab" in filename else "numpy and other"
        by_module[key] = by_module.get(key, 0.0) + tottime
    print(f"\nprofile of one Phong reference image ({total:.3f} s), own time by file:")
    for name, t in sorted(by_module.items(), key=lambda kv: -kv[1])[:6]:
        print(f"  {name:<18} {t:7.3f} s  {100 * t / total:5.1f} %")
    print("\ntop functions by cumulative time:")
    stats.sort_stats("cumulative").print_stats(12)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scene", nargs="?", type=Path, default=ROOT / "scenes" / "teapot.toml")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--backend", default="auto", choices=("auto", "egl", "osmesa"))
    parser.add_argument("--profile", action="store_true", help="profile one Phong reference image")
    args = parser.parse_args(argv)

    from shading_lab.draw_list import prepare
    from shading_lab.gpu.renderer import Renderer
    from shading_lab.reference.render import render_draw_list
    from shading_lab.scene import MODES, load_scene

    scene = load_scene(args.scene)
    draw_lists = {m: prepare(scene, mode=m, size=SIZE) for m in MODES}
    triangles = sum(item.mesh.triangle_count for item in draw_lists["phong"].items)
    covered = float((render_draw_list(draw_lists["ambient"], return_coverage=True)[1] >= 0).mean())
    with Renderer(backend=args.backend) as gpu:
        print(f"{args.scene.name} at {SIZE[0]}x{SIZE[1]}, {triangles} triangles covering {100 * covered:.1f} % of "
              f"the pixels, median of {args.repeats}; GPU: {gpu.renderer_string}")
        print(f"{'mode':<8} {'reference s':>12} {'GPU s':>9} {'ratio':>8}")
        results = {}
        for mode, draw_list in draw_lists.items():
            gpu.draw(draw_list)
            gpu.read()
            ref_s = _median_seconds(lambda: render_draw_list(draw_list), args.repeats)
            gpu_s = _median_seconds(lambda: (gpu.draw(draw_list), gpu.read()), args.repeats)
            results[mode] = ref_s
            print(f"{mode:<8} {ref_s:12.3f} {gpu_s:9.4f} {ref_s / gpu_s:7.0f}x")
    verdict = "meets" if results["phong"] < TARGET_PHONG_SECONDS else "misses"
    print(f"reference Phong {results['phong']:.3f} s {verdict} the {TARGET_PHONG_SECONDS:g} s target")
    if args.profile:
        _profile(draw_lists["phong"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
