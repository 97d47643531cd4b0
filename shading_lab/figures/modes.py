"""`--mode` for the figure commands: one mode, a comma list of them, or `all`.

A stand-in until commands/common.py parses mode lists for every command; then this goes, and the figure
commands call `common.add_variant` like the others.
"""

from __future__ import annotations

import argparse

from ..modes import names


def mode_list(text: str) -> list[str]:
    """'all' -> every registered mode; 'gouraud,phong' -> those, in the order given, each once."""
    known = names()
    if text.strip() == "all":
        return list(known)
    modes = [m.strip() for m in text.split(",")]
    wrong = [m for m in modes if m not in known]
    if wrong or not modes:
        raise argparse.ArgumentTypeError(f"{text!r}: expected 'all' or a comma list of {', '.join(known)} "
                                         f"(not {', '.join(repr(m) for m in wrong)})")
    return list(dict.fromkeys(modes))


def add_figure_variant(p: argparse.ArgumentParser, default: str | None, what: str) -> None:
    """--mode (a list), --specular and --size, as `commands.common.add_variant` declares them for one mode."""
    from ..commands.common import parse_size

    shown = default or "the scene's [render] mode"
    p.add_argument("--mode", type=mode_list, default=mode_list(default) if default else None, metavar="M[,M...]|all",
                   help=f"{what} (default: {shown})")
    p.add_argument("--specular", choices=("phong", "blinn"),
                   help="specular term: reflection vector e.r (phong) or half vector n.h (blinn)")
    p.add_argument("--size", type=parse_size, metavar="WxH", help="image size, overriding [render] size")
