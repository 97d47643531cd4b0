"""`shading-lab profile SCENE --row Y | --column X -o OUT.png|OUT.csv`: radiance along one scanline per mode."""

from __future__ import annotations

import argparse
from pathlib import Path

from .. import budget
from ..errors import LabError
from .common import add_backend, add_scene, add_shaders, add_variant, check_output, modes_of, scene_of, shader_dir

DEFAULT_MODES = ("flat", "gouraud", "phong")
"""The modes drawn when --mode is not given: the three that light the surface, one curve each."""


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_scene(p)
    line = p.add_mutually_exclusive_group(required=True)
    line.add_argument("--row", type=int, metavar="Y", help="profile image row Y (0 at the top)")
    line.add_argument("--column", type=int, metavar="X", help="profile image column X (0 at the left)")
    add_variant(p, default=",".join(DEFAULT_MODES), several="one curve each, in that order")
    add_backend(p)
    add_shaders(p)
    p.add_argument("-o", "--output", required=True, type=Path,
                   help="OUT.png (the plot above the images, and OUT.csv beside it) or OUT.csv (the values only)")


def run(args: argparse.Namespace) -> int:
    from ..figures.profile import profile_png, render_profile, save_profile_csv
    from ..atomic_io import atomic_write

    out: Path = args.output
    if out.suffix.lower() not in (".png", ".csv"):
        raise LabError(f"{out}: the output file must end in .png (plot, with a .csv beside it) or .csv (values).")
    if out.suffix.lower() == ".png":
        from ..figures.mpl import pyplot

        pyplot("the profile plot")
    scene = scene_of(args)
    modes = modes_of(args, scene) if args.mode else list(DEFAULT_MODES)
    shaders = shader_dir(args)
    csv = out.with_suffix(".csv")
    for path in dict.fromkeys((out, csv)):
        check_output(path, scene, shaders)
    budget.check(budget.profile_need(args.size or scene.render.size, len(modes), plot=out.suffix.lower() == ".png"))
    axis, index = ("row", args.row) if args.row is not None else ("column", args.column)
    profile = render_profile(scene, modes, axis, index, specular=args.specular, size=args.size,
                             backend=args.backend, shader_dir=shaders)
    png = None
    if out.suffix.lower() == ".png":
        specular = args.specular or scene.render.specular
        variant = f" · {specular} specular" if "specular" in scene.render.terms else ""
        png = profile_png(profile, title=f"{args.scene.name}: {axis} {index}{variant} · linear radiance")
    save_profile_csv(csv, profile)
    print(f"wrote {csv}")
    if png is not None:
        atomic_write(out, lambda fh: fh.write(png))
        print(f"wrote {out}")
    return 0
