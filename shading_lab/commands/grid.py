"""`shading-lab grid SCENE --vary PATH=V1,V2,... [--vary PATH2=W1,W2,...] -o OUT.png|OUT.npy`: a sweep sheet."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import LabError
from .common import add_backend, add_scene, add_shaders, add_variant, check_output, modes_of, scene_of, shader_dir


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_scene(p)
    p.add_argument("--vary", action="append", required=True, metavar="PATH=V1,V2,...",
                   help="a key path and its values, each read as TOML like --set (split at top-level commas: "
                        "'lights[0].position=[1,0,0],[0,1,0]'); once: one row of panels, twice: rows × columns")
    add_variant(p, several="a 1-D sweep draws a row per mode; a 2-D sweep takes one mode")
    add_backend(p)
    add_shaders(p)
    p.add_argument("-o", "--output", required=True, type=Path,
                   help="OUT.png (the labelled sheet, 8-bit) or OUT.npy (float32 panels (rows, cols, H, W, 3), with "
                        "the values in OUT.json beside it)")


def run(args: argparse.Namespace) -> int:
    from ..atomic_io import save_text
    from ..figures.grid import build_grid, panel_size, parse_vary, render_grid, sheet, sidecar, title
    from ..image import save_npy, save_png
    from ..progress import TerminalProgress

    out: Path = args.output
    npy = out.suffix.lower() == ".npy"
    if out.suffix.lower() not in (".png", ".npy"):
        raise LabError(f"{out}: the output file must end in .png (labelled sheet) or .npy (float32 panels).")
    scene = scene_of(args)
    shaders = shader_dir(args)
    outputs = [out, out.with_suffix(".json")] if npy else [out]
    for path in outputs:
        check_output(path, scene, shaders)
    sweeps = [parse_vary(v) for v in args.vary]
    options = {name: f"--{name}" for name in ("mode", "specular", "size") if getattr(args, name) is not None}
    grid = build_grid(scene, sweeps, modes_of(args, scene) if args.mode else [None], options)
    size = panel_size(grid, args.size)
    total = len(grid.cells) * len(grid.cells[0])
    panels = render_grid(grid, eight_bit=not npy, specular=args.specular, size=size, backend=args.backend,
                         progress=TerminalProgress(total, "grid"), shader_dir=shaders)
    if npy:
        save_npy(out, panels)
        save_text(outputs[1], sidecar(grid, scene, args.specular, size))
        print(f"wrote {out} and {outputs[1]}")
    else:
        save_png(out, sheet(panels, grid, title(grid, args.scene.name, args.specular)))
        print(f"wrote {out}")
    return 0
