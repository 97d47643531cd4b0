"""One module per `shading-lab` command, each with `add_arguments(parser)` and `run(args) -> int`, and the command
table and parser that `cli.main` runs (a gallery figure runs its command through the same parser)."""

from __future__ import annotations

import argparse
import importlib
import os
import sys

COMMANDS: dict[str, str] = {
    "render": "render a scene headless to PNG (8-bit) or NPY (float32 radiance)",
    "shader": "print the exact GLSL that runs for a scene, mode and stage",
    "compare": "render with the GPU and the NumPy reference and report their difference",
    "view": "open the interactive window (keys toggle modes, terms, lights; live shader editing)",
    "study": "error-vs-time sweep and numerical stability catalogue",
    "bench": "per-frame times of each mode against a bare moderngl baseline",
    "profile": "plot the radiance along one image row or column, one curve per mode (Mach bands, missed highlights)",
    "lobe": "polar plots of the light a surface point sends in each direction (diffuse, Phong and Blinn lobes)",
    "grid": "a sheet of panels sweeping one or two scene values (--vary PATH=V1,V2,...), rows × columns",
    "turntable": "animate the camera orbiting the scene: animated PNG, lossless WebP, GIF or MP4",
    "gallery": "draw every lecture figure of scenes/lecture/ into a folder, each by the command its scene names",
    "check": "grade a student's shaders for an exercise against the NumPy reference: which term is off, where, how",
}


def _columns() -> int:
    """`shutil.get_terminal_size().columns`: $COLUMNS, else the terminal's width, else 80."""
    try:
        columns = int(os.environ.get("COLUMNS", ""))
    except ValueError:
        columns = 0
    if columns <= 0:
        try:
            columns = os.get_terminal_size(sys.__stdout__.fileno()).columns
        except (AttributeError, ValueError, OSError):
            columns = 0
    return columns or 80


class HelpFormatter(argparse.HelpFormatter):
    """argparse's formatter at the width argparse would find, found without `shutil`: argparse makes a formatter
    for every argument it adds (to check its metavar), and importing `shutil` with its compression modules costs
    a cold render 3-4 ms that formats no help."""

    def __init__(self, prog: str, **kwargs) -> None:
        kwargs.setdefault("width", _columns() - 2)
        super().__init__(prog, **kwargs)


class LabParser(argparse.ArgumentParser):
    """An ArgumentParser whose formatter is `HelpFormatter`, its subcommands' parsers included."""

    def __init__(self, *args, formatter_class: type = HelpFormatter, **kwargs) -> None:
        super().__init__(*args, formatter_class=formatter_class, **kwargs)


def _command_module(name: str):
    return importlib.import_module(f"{__name__}.{name}")


def build_parser(chosen: str | None = None, listing: bool = True) -> argparse.ArgumentParser:
    """The parser; only the chosen command's module is imported to declare its arguments.

    `listing=False` (with a chosen command) leaves the other commands out: they serve only the list of commands
    in `shading-lab -h`, which a line that starts with its command cannot ask for, and argparse takes about 0.4 ms
    to build each one's parser (2–3 ms of a cold `render`, measured)."""
    parser = LabParser(
        prog="shading-lab",
        description="A GPU shader playground for the Phong illumination model and flat, Gouraud and Phong shading.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, help_text in COMMANDS.items():
        if not listing and chosen is not None and name != chosen:
            continue
        p = sub.add_parser(name, help=help_text, description=help_text)
        if name == chosen:
            module = _command_module(name)
            module.add_arguments(p)
            p.set_defaults(func=module.run)
    return parser
