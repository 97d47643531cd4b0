"""Where the window draws each mode: the whole window, or the comparison grid of every registered mode.

Plain arithmetic on the registry (no glfw, no GL), so the layout is tested without a display.
"""

from __future__ import annotations

import math

from .. import modes

Viewport = tuple[int, int, int, int]
"""A GL viewport: x, y from the bottom left, width, height."""


def compare_grid(count: int) -> tuple[int, int]:
    """(columns, rows) of the comparison view for this many modes: 2 × 2 for the lab's four."""
    columns = math.ceil(math.sqrt(count))
    return columns, math.ceil(count / columns)


def panels(size: tuple[int, int], compare: bool, mode: str) -> list[tuple[str, Viewport]]:
    """(mode, GL viewport) of each panel: the whole window, or every registered mode in a grid, in registry
    order, row by row from the top left."""
    w, h = size
    if not compare:
        return [(mode, (0, 0, w, h))]
    names = modes.names()
    columns, rows = compare_grid(len(names))
    pw, ph = w // columns, h // rows
    return [(m, ((i % columns) * pw, h - (i // columns + 1) * ph, pw, ph)) for i, m in enumerate(names)]


def compare_title() -> str:
    """The comparison view in the title, row by row: 'compare (ambient flat / gouraud phong)'."""
    names = modes.names()
    columns = compare_grid(len(names))[0]
    rows = [" ".join(names[i:i + columns]) for i in range(0, len(names), columns)]
    return f"compare ({' / '.join(rows)})"
