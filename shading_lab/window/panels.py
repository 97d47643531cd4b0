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


def panels(size: tuple[int, int], compare: bool, mode: str, area: Viewport | None = None) -> list[tuple[str, Viewport]]:
    """(mode, GL viewport) of each panel: all of `area` (default: the whole `size`), or every registered mode in
    a grid tiling it, in registry order, row by row from the top left."""
    x0, y0, w, h = area if area is not None else (0, 0, *size)
    if not compare:
        return [(mode, (x0, y0, w, h))]
    names = modes.names()
    columns, rows = compare_grid(len(names))
    pw, ph = w // columns, h // rows
    return [(m, (x0 + (i % columns) * pw, y0 + h - (i // columns + 1) * ph, pw, ph)) for i, m in enumerate(names)]


def free_area(size: tuple[int, int], left: int) -> Viewport:
    """The GL viewport right of a panel `left` framebuffer pixels wide (all of `size` when it is 0 or too wide)."""
    w, h = size
    left = max(0, int(left))
    return (0, 0, w, h) if left <= 0 or left >= w else (left, 0, w - left, h)


def compare_title() -> str:
    """The comparison view in the title, row by row: 'compare (ambient flat / gouraud phong)'."""
    names = modes.names()
    columns = compare_grid(len(names))[0]
    rows = [" ".join(names[i:i + columns]) for i in range(0, len(names), columns)]
    return f"compare ({' / '.join(rows)})"
