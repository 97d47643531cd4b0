"""`shading-lab gallery OUTDIR [--size WxH] [--only NAME,...] [--list]`: every lecture figure, by its own command.

The figures and their commands are read from the comments of scenes/lecture/*.toml (figures/gallery.py); each
command is parsed and run by the command line's own table, in this process, as if typed.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import sys
from pathlib import Path

from ..errors import LabError
from .common import add_shaders, parse_size


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("out_dir", type=Path, metavar="OUTDIR", nargs="?", default=Path("docs/gallery"),
                   help="folder for the PNGs, one per figure, named as in docs/gallery (default: docs/gallery)")
    p.add_argument("--size", type=parse_size, metavar="WxH",
                   help="draw every scene's panels at this size instead of the size in each command (a quick check)")
    p.add_argument("--only", metavar="NAME[,NAME...]", help="draw only these figures (names as in --list)")
    p.add_argument("--list", action="store_true",
                   help="print the figures as docs/figures.md shows them (markdown) and draw nothing")
    add_shaders(p)


def _run_one(argv: list[str], shaders: Path | None = None) -> None:
    """Parse and run one command as the command line would; `shaders` for every command that draws GLSL."""
    from . import build_parser

    parser = build_parser(argv[0])
    try:
        args = parser.parse_args(argv)
    except SystemExit:
        raise LabError(f"the command '{' '.join(argv)}' is not accepted by its own parser (see the message above).") \
            from None
    if shaders is not None and hasattr(args, "shaders"):
        args.shaders = shaders
    messages = io.StringIO()
    try:
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(messages):
            code = int(args.func(args) or 0)
    finally:
        sys.stderr.write(messages.getvalue())
    if code:
        raise LabError(f"the command '{' '.join(argv)}' exited with status {code}.")


def run(args: argparse.Namespace) -> int:
    from ..atomic_io import output_folder
    from ..figures.gallery import arguments, figures, lecture_scenes, markdown
    from ..progress import TerminalProgress

    if args.list:
        print(markdown(lecture_scenes()), end="")
        return 0
    chosen = figures()
    if args.only:
        names = [n.strip() for n in args.only.split(",")]
        unknown = sorted(set(names) - {f.name for f in chosen})
        if unknown:
            raise LabError(f"--only {args.only}: no figure is named {', '.join(unknown)}; the figures are "
                           f"{', '.join(f.name for f in chosen)}.")
        chosen = [f for f in chosen if f.name in names]
    out_dir = output_folder(args.out_dir)
    progress = TerminalProgress(len(chosen), "gallery")
    for figure in chosen:
        try:
            _run_one(arguments(figure, out_dir, args.size), args.shaders)
        except LabError as exc:
            raise LabError(f"{figure.scene}: figure {figure.name}: {exc}") from None
        progress.step(figure.name)
    print(f"wrote {len(chosen)} figures into {out_dir}")
    return 0
