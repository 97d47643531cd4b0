"""`shading-lab shader SCENE [--mode M] [--stage S]`: the exact GLSL that runs, defines and includes expanded."""

from __future__ import annotations

import argparse
import sys

from ..errors import LabError
from ..modes import names as mode_names
from .common import add_scene, add_shaders, shader_dir


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_scene(p)
    p.add_argument("--mode", choices=mode_names(), help="shading mode (default: the scene's)")
    p.add_argument("--specular", choices=("phong", "blinn"), help="specular variant (default: the scene's)")
    p.add_argument("--stage", choices=("vertex", "geometry", "fragment"), default="fragment",
                   help="which stage to print (default: fragment)")
    add_shaders(p)


def run(args: argparse.Namespace) -> int:
    from ..features import features_of
    from ..modes import mode as mode_entry
    from ..scene import load_scene
    from ..shader_source import program_sources

    scene = load_scene(args.scene)
    if args.specular:
        scene = scene.with_render(specular=args.specular)
    mode = args.mode or scene.render.mode
    stages = mode_entry(mode).stages
    if args.stage not in stages:
        raise LabError(f"mode '{mode}' has no {args.stage} stage; its stages are: {', '.join(stages)}.")
    sys.stdout.write(program_sources(mode, features_of(scene), shader_dir(args))[args.stage].text)
    return 0
