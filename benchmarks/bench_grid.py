"""Time `grid` against the same frames drawn in one Renderer: a 4 × 4 sweep at 320×240.

    .venv/bin/python benchmarks/bench_grid.py [SCENE] [--repeats N] [--backend egl|osmesa]

Prints the median seconds over N repeats of (a) the grid as the command makes its PNG sheet: parsing the two
`--vary` lists, building the 16 cell scenes with `Scene.with_values`, drawing and reading every panel on one
context and composing the labelled sheet; and (b) the same 16 cell scenes drawn and read back by one
`Renderer` (context, `prepare` and read-back into the 8-bit target `render -o .png` uses included, no sheet); then their ratio. The target is at
most 1.5×.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from bench_reference import _median_seconds  # the house timing loop, beside this script

ROOT = Path(__file__).resolve().parent.parent
SIZE = (320, 240)
VARY = ("objects[0].material.shininess=1,10,100,1000", "lights[0].color=[1,1,1],[1,0.3,0.3],[0.3,1,0.3],[0.3,0.3,1]")
TARGET_RATIO = 1.5


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scene", nargs="?", type=Path, default=ROOT / "scenes" / "default.toml")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--backend", default="auto", choices=("auto", "egl", "osmesa"))
    args = parser.parse_args(argv)

    sys.path.insert(0, str(ROOT))
    from shading_lab.figures.grid import build_grid, parse_vary, render_grid, sheet, title
    from shading_lab.draw_list import prepare
    from shading_lab.gpu.renderer import Renderer
    from shading_lab.scene import load_scene

    scene = load_scene(args.scene)
    cells = [c.scene for row in build_grid(scene, [parse_vary(v) for v in VARY], [None]).cells for c in row]

    target = "rgba8" if scene.render.gamma is None else "float32"
    """The target `render -o .png` draws into (as `render_modes_8bit` picks it)."""

    def grid() -> None:
        g = build_grid(scene, [parse_vary(v) for v in VARY], [None])
        sheet(render_grid(g, eight_bit=True, size=SIZE, backend=args.backend), g, title(g, args.scene.name, None))

    def frames() -> None:
        with Renderer(backend=args.backend, target=target) as renderer:
            for cell in cells:
                renderer.draw(prepare(cell, size=SIZE))
                renderer.read_rgb8(cell.render.gamma)

    frames()
    t_frames = _median_seconds(frames, args.repeats)
    t_grid = _median_seconds(grid, args.repeats)
    ratio = t_grid / t_frames
    print(f"{len(cells)} panels at {SIZE[0]}x{SIZE[1]}, median of {args.repeats}:")
    print(f"  16 frames in one Renderer  {t_frames:7.3f} s")
    print(f"  grid (cells, draw, sheet)  {t_grid:7.3f} s")
    verdict = "met" if ratio <= TARGET_RATIO else "NOT met"
    print(f"  ratio                      {ratio:7.2f}×  (target ≤ {TARGET_RATIO}×: {verdict})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
