"""`shading-lab view SCENE`: the interactive window (keys switch modes, terms and lights; live shader editing)."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..window.keys import help_text
from ..window.ui_scale import parse_ui_scale
from ..errors import LabError
from .common import add_shaders, add_variant, scene_loader, shader_dir


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", type=Path, nargs="?", default=None,
                   help="scene file (TOML); see docs/scenes.md (with --exercise: default the exercise's first "
                        "shown check scene)")
    add_variant(p, allow_all=False)
    add_shaders(p)
    p.add_argument("--no-panel", dest="panel", action="store_false",
                   help="start with the control panel and the HUD line hidden (G and I show them)")
    p.add_argument("--ui-scale", type=parse_ui_scale, default=None, metavar="FACTOR",
                   help="draw the panel, the HUD, the labels and the messages FACTOR times their size (0.5 to 4; "
                        "default: from the screen's content scale and the window's height, 1 up to 480 rows; "
                        "= and - change it)")
    p.add_argument("--exercise", type=Path, metavar="EXERCISE_DIR",
                   help="draw a student's program for this exercise; X flips to the solution and back "
                        "(docs/exercises.md)")
    p.add_argument("--submission", type=Path, metavar="DIR",
                   help="with --exercise: the student's folder (or file), re-read when it changes "
                        "(default: the exercise's starter/)")
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    p.epilog = ("keys and mouse:\n" + help_text() + "\n\nChanges to the shaders, the scene file or its meshes "
                "show within a second; a GLSL or scene error keeps the last good picture and prints the message.")


def run(args: argparse.Namespace) -> int:
    from ..window.app import View

    exercise = _exercise(args)
    try:
        scene = args.scene if args.scene is not None else exercise.first_scene()
        folder = exercise.shader_dir if exercise is not None else shader_dir(args)
        view = View(scene, mode=args.mode, specular=args.specular, size=args.size, shader_dir=folder,
                    loader=scene_loader(args), panel=args.panel, ui_scale=args.ui_scale, exercise=exercise)
    except BaseException:
        if exercise is not None:
            exercise.close()
        raise
    try:
        return view.run()
    finally:
        view.close()


def _exercise(args: argparse.Namespace):
    """--exercise (and --submission) composed into their folders, or None; the combinations that make no sense
    are refused, naming the flag."""
    if args.exercise is None:
        if args.submission is not None:
            raise LabError("view: --submission needs --exercise EXERCISE_DIR (the exercise it is a submission for).")
        if args.scene is None:
            raise LabError("view: a SCENE file is needed (or --exercise EXERCISE_DIR, which opens its first scene).")
        return None
    if args.shaders is not None:
        raise LabError("view: --exercise and --shaders cannot be combined; the exercise composes the shaders it draws "
                       "with (the student's and the solution's), so leave out --shaders.")
    from ..window.exercise_view import ExerciseView

    return ExerciseView(args.exercise, args.submission)
