"""`shading-lab bench SCENE [--frames N] [--size WxH]`: per-mode frame times against a bare moderngl baseline."""

from __future__ import annotations

import argparse

from .. import budget
from ..errors import LabError
from ..modes import names as mode_names
from .common import add_backend, add_set, add_shaders, apply_sets, parse_size, shader_dir


def add_arguments(p: argparse.ArgumentParser) -> None:
    from ..study.bench import BENCH_SCENES

    named = "; ".join(f"{k}: {v}" for k, v in BENCH_SCENES.items())
    p.add_argument("scene", help=f"scene file (TOML), or a built-in bench scene when no such file exists ({named}; "
                                 "or a study scene: sphere, uv-sphere, torus, plane)")
    p.add_argument("--frames", type=int, default=50, metavar="N", help="timed frames per mode (default 50)")
    p.add_argument("--size", type=parse_size, metavar="WxH", help="image size (default: the scene's)")
    p.add_argument("--cold", type=int, default=7, metavar="N",
                   help="cold-start runs of 'shading-lab render' on the default scene, each beside a bare moderngl "
                        "script drawing the same PNG (default 7; 0 skips)")
    add_backend(p)
    add_shaders(p)
    add_set(p)


def run(args: argparse.Namespace) -> int:
    from ..study.bench import bench_scene, report

    if args.frames < 1:
        raise LabError(f"--frames {args.frames}: at least one timed frame is needed.")
    if args.cold < 0:
        raise LabError(f"--cold {args.cold}: the number of cold-start runs cannot be negative.")
    name, scene = bench_scene(args.scene)
    scene = apply_sets(scene, args.set)
    budget.check(budget.Need("bench", args.size or scene.render.size, budget.BENCH, len(mode_names())))
    print(report(name, scene, args.size or scene.render.size, args.frames, args.cold, args.backend, shader_dir(args)),
          flush=True)
    return 0
