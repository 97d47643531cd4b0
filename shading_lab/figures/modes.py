"""`--mode` for the figure commands: one mode, a comma list of them, or `all`.

A stand-in until commands/common.py parses mode lists for every command; then this goes.
"""

from __future__ import annotations

import argparse

from ..scene import MODES


def mode_list(text: str) -> list[str]:
    """'all' -> the four modes; 'gouraud,phong' -> those, in the order given, each once."""
    if text.strip() == "all":
        return list(MODES)
    modes = [m.strip() for m in text.split(",")]
    wrong = [m for m in modes if m not in MODES]
    if wrong or not modes:
        raise argparse.ArgumentTypeError(f"{text!r}: expected 'all' or a comma list of {', '.join(MODES)} "
                                         f"(not {', '.join(repr(m) for m in wrong)})")
    return list(dict.fromkeys(modes))
