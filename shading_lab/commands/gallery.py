"""`shading-lab gallery [OUTDIR | --docs] [--size WxH] [--only NAME,...] [--list]`: every lecture figure, by its own
command.

The figures and their commands are read from the comments of scenes/lecture/*.toml (figures/gallery.py); each
command is parsed and run by the command line's own table, in this process, as if typed. Every figure is drawn
into a hidden staging folder inside OUTDIR first and moved into place only when all of them are drawn, so a
refusal or a failure halfway (a size over the memory limit, a broken shader) replaces none of the pictures.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import shutil
import sys
import tempfile
from pathlib import Path

from ..errors import LabError
from .common import add_shaders, parse_size

DEFAULT_OUT = Path("gallery-out")
"""Where the gallery goes unless --docs or OUTDIR says otherwise: not the repository's committed docs/gallery."""


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("out_dir", type=Path, metavar="OUTDIR", nargs="?",
                   help=f"folder for the PNGs, one per figure, named as in docs/gallery (default: {DEFAULT_OUT})")
    p.add_argument("--docs", action="store_true",
                   help="write into docs/gallery, replacing the committed pictures (not with --size or OUTDIR)")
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
    out_dir = output_folder(_out_dir(args))
    progress = TerminalProgress(len(chosen), "gallery")
    staging = Path(tempfile.mkdtemp(prefix=".gallery-", dir=out_dir))
    try:
        for figure in chosen:
            try:
                _run_one(arguments(figure, staging, args.size), args.shaders)
            except LabError as exc:
                raise LabError(f"{figure.scene}: figure {figure.name}: {exc} None of the figures in {out_dir} was "
                               "replaced.") from None
            progress.step(figure.name)
        for figure in chosen:
            os.replace(staging / f"{figure.name}.png", out_dir / f"{figure.name}.png")
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    print(f"wrote {len(chosen)} figure{'' if len(chosen) == 1 else 's'} into {out_dir}")
    return 0


def _out_dir(args: argparse.Namespace) -> Path:
    """OUTDIR, docs/gallery with --docs (a full-size redraw only), else DEFAULT_OUT."""
    from ..figures.gallery import GALLERY_FOLDER

    if not args.docs:
        return args.out_dir or DEFAULT_OUT
    if args.out_dir is not None or args.size is not None:
        given = " and ".join(x for x, v in (("OUTDIR", args.out_dir), ("--size", args.size)) if v is not None)
        raise LabError(f"gallery --docs with {given}: --docs redraws the committed pictures of {GALLERY_FOLDER} at "
                       "the sizes their commands name, so neither OUTDIR nor --size was expected with it (a quick "
                       f"check at another size goes to {DEFAULT_OUT}/ or OUTDIR without --docs).")
    return Path(GALLERY_FOLDER)
