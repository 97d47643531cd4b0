"""Lines of text put together from glyphs rendered once: the error view's legend, whose numbers change every frame
the view moves. Pillow lays out and rasterizes a whole line per call (about 2 ms for the legend's line at size 10 on
the development machine, as much as the rest of the legend's work); here a glyph is rasterized once per size, a
word once from its glyphs, and a line is its words copied in.

Glyphs are placed at Pillow's advance widths without kerning, so a line differs from `ImageDraw.text`'s by a pixel
here and there; the legend is read, not compared.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass

import numpy as np

from ..image import font_of


@dataclass(frozen=True)
class Glyph:
    coverage: np.ndarray    # float32 (h, w) in [0, 1]
    left: int               # from the pen position to the glyph's first column
    top: int                # from the line's top (the ascender) to the glyph's first row
    advance: float          # how far the pen moves


@functools.lru_cache(maxsize=1024)
def glyph(char: str, size: int) -> Glyph:
    """`char` of Pillow's built-in font at `size` pixels."""
    from PIL import Image, ImageDraw

    font = font_of(size)
    x0, y0, x1, y1 = font.getbbox(char)
    w, h = max(0, x1 - x0), max(0, y1 - y0)
    coverage = np.zeros((h, w), np.float32)
    if w and h:
        mask = Image.new("L", (w, h), 0)
        ImageDraw.Draw(mask).text((-x0, -y0), char, fill=255, font=font)
        coverage = np.asarray(mask, np.float32) / 255.0
    coverage.flags.writeable = False
    return Glyph(coverage, int(x0), int(y0), float(font.getlength(char)))


@functools.lru_cache(maxsize=512)
def word(text: str, size: int) -> Glyph:
    """A run of glyphs as one: their coverage side by side (the larger where two overlap), from the pen position."""
    placed, pen = [], 0.0
    for char in text:
        g = glyph(char, size)
        placed.append((round(pen) + g.left, g.top, g.coverage))
        pen += g.advance
    placed = [p for p in placed if p[2].size]
    if not placed:
        return Glyph(np.zeros((0, 0), np.float32), 0, 0, pen)
    x0, y0 = min(x for x, _, _ in placed), min(y for _, y, _ in placed)
    x1, y1 = max(x + c.shape[1] for x, _, c in placed), max(y + c.shape[0] for _, y, c in placed)
    coverage = np.zeros((y1 - y0, x1 - x0), np.float32)
    for x, y, c in placed:
        region = coverage[y - y0:y - y0 + c.shape[0], x - x0:x - x0 + c.shape[1]]
        np.maximum(region, c, out=region)
    coverage.flags.writeable = False
    return Glyph(coverage, x0, y0, pen)


def _runs(text: str) -> list[str]:
    return [run for run in re.split(r"( +)", text) if run]


def text_width(text: str, size: int) -> float:
    """The width `draw_text` gives `text`: the sum of its glyphs' advances."""
    return sum(glyph(" ", size).advance * len(r) if r[0] == " " else word(r, size).advance for r in _runs(text))


def draw_text(sheet: np.ndarray, xy: tuple[int, int], text: str, size: int, colour: tuple[int, int, int]) -> None:
    """Blend `text` in `colour` into `sheet` (uint8 (H, W, 3), changed in place) with the line's top left at `xy`;
    what falls outside the sheet is cut off. The words' coverage is gathered first and blended in once."""
    height, width = sheet.shape[:2]
    coverage = np.zeros((height, width), np.float32)
    pen = float(xy[0])
    for run in _runs(text):
        if run[0] == " ":
            pen += glyph(" ", size).advance * len(run)
            continue
        g = word(run, size)
        x, y = round(pen) + g.left, xy[1] + g.top
        pen += g.advance
        h, w = g.coverage.shape
        cx0, cy0, cx1, cy1 = max(0, -x), max(0, -y), min(w, width - x), min(h, height - y)
        if cx1 > cx0 and cy1 > cy0:
            region = coverage[y + cy0:y + cy1, x + cx0:x + cx1]
            np.maximum(region, g.coverage[cy0:cy1, cx0:cx1], out=region)
    rows = np.flatnonzero(coverage.any(axis=1))
    if rows.size == 0:
        return
    top, bottom = rows[0], rows[-1] + 1
    alpha = coverage[top:bottom, :, None]
    strip = sheet[top:bottom]
    strip[...] = np.round(strip * (1.0 - alpha) + np.asarray(colour, np.float32) * alpha).astype(np.uint8)
