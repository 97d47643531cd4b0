"""`shading-lab view SCENE`: the interactive window (keys switch modes, terms and lights; live shader editing)."""

from __future__ import annotations

import argparse

from ..window.keys import help_text
from ..window.ui_scale import parse_ui_scale
from .common import add_scene, add_shaders, add_variant, scene_loader, shader_dir


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_scene(p)
    add_variant(p, allow_all=False)
    add_shaders(p)
    p.add_argument("--no-panel", dest="panel", action="store_false",
                   help="start with the control panel and the HUD line hidden (G and I show them)")
    p.add_argument("--ui-scale", type=parse_ui_scale, default=None, metavar="FACTOR",
                   help="draw the panel, the HUD, the labels and the messages FACTOR times their size (0.5 to 4; "
                        "default: from the screen's content scale and the window's height, 1 up to 480 rows; "
                        "= and - change it)")
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    p.epilog = ("keys and mouse:\n" + help_text() + "\n\nChanges to the shaders, the scene file or its meshes "
                "show within a second; a GLSL or scene error keeps the last good picture and prints the message.")


def run(args: argparse.Namespace) -> int:
    from ..window.app import View

    view = View(args.scene, mode=args.mode, specular=args.specular, size=args.size, shader_dir=shader_dir(args),
                loader=scene_loader(args), panel=args.panel, ui_scale=args.ui_scale)
    try:
        return view.run()
    finally:
        view.close()
