"""On a screen that keeps its pixels between frames, what a frame that redraws the scene beside a held panel must
clear and draw again: only the part of the scene's area that the last frame drew over the background (its
objects' box) or will draw now, and the ImGui foreground (HUD, notices, labels, markers) only where that part
reaches it or where it changed. Everything else already shows the background or the foreground it showed.

Boxes are (x, y, w, h) in framebuffer pixels, GL's y up. An objects' box must hold every pixel the objects can
cover (`draw.objects_box`); where that cannot be told, it is the whole area, and the frame clears it all.
"""

from __future__ import annotations

from dataclasses import dataclass

Box = tuple[int, int, int, int]


def union(*boxes: Box | None) -> Box | None:
    """The least box holding every given box (None and empty boxes hold nothing)."""
    kept = [b for b in boxes if b is not None and b[2] > 0 and b[3] > 0]
    if not kept:
        return None
    x0, y0 = min(b[0] for b in kept), min(b[1] for b in kept)
    x1, y1 = max(b[0] + b[2] for b in kept), max(b[1] + b[3] for b in kept)
    return x0, y0, x1 - x0, y1 - y0


def intersection(a: Box | None, b: Box | None) -> Box | None:
    if a is None or b is None:
        return None
    x0, y0 = max(a[0], b[0]), max(a[1], b[1])
    x1, y1 = min(a[0] + a[2], b[0] + b[2]), min(a[1] + a[3], b[1] + b[3])
    return (x0, y0, x1 - x0, y1 - y0) if x1 > x0 and y1 > y0 else None


@dataclass(frozen=True)
class _Frame:
    area: Box
    background: tuple[float, float, float]
    objects: Box | None
    foreground: tuple
    foreground_box: Box | None


class KeptDamage:
    """What the last frame drawn this way left on the screen, and what the next one must redo (`plan`). A frame
    drawn any other way (the whole screen, a kept picture copied, the error view) must call `forget`."""

    def __init__(self) -> None:
        self._last: _Frame | None = None

    def forget(self) -> None:
        self._last = None

    def plan(self, area: Box, background: tuple[float, float, float], objects: Box | None, foreground: tuple,
             foreground_box: Box | None) -> tuple[Box, bool]:
        """(the box whose colour this frame clears, an empty one for none; whether it draws the ImGui foreground)
        for a frame whose objects lie in `objects` and whose foreground is `foreground` (anything that compares
        equal when the foreground's lists are the same) inside `foreground_box`."""
        last, self._last = self._last, _Frame(area, tuple(background), objects, foreground, foreground_box)
        if last is None or last.area != area or last.background != tuple(background):
            return area, True
        redo = union(last.objects, objects)
        if foreground != last.foreground or intersection(redo, union(last.foreground_box, foreground_box)):
            redo, draw_foreground = union(redo, last.foreground_box, foreground_box), True
        else:
            draw_foreground = False
        return intersection(redo, area) or (area[0], area[1], 0, 0), draw_foreground
