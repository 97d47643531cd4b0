"""compare's pictures: gpu.png, reference.png and diff.png, the heatmap of the 8-bit differences with a legend under
it: a colour bar of the 8-bit |Δ| scale in the heatmap's own greys, and a swatch for each other colour it uses (over
tolerance, triangle flips, coverage of one image only, the edge band, the background), so that one differing pixel
can be found and read. The heatmap's pixels are left as they are.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..compare import TOLERANCE, Comparison, Tolerance
from ..image import save_png
from ..palette import (COLOR_BACKGROUND, COLOR_EDGE_BAND, COLOR_GPU_ONLY, COLOR_OVER, COLOR_REFERENCE_ONLY,
                       COLOR_TRIANGLE_FLIP)
from .labels import font_of

DIFF_AMPLIFY = 32
"""Gain of the diff heatmap: a difference of 8/255 or more is drawn at full brightness."""

LEGEND_LEVELS = tuple(range(0, 9))
"""The colour bar's cells: |Δ| = 0 … 7, and 8 standing for 8 … 255 (all drawn at full brightness)."""
LEGEND_PAPER = (255, 255, 255)
"""The legend's background (and the padding beside a heatmap narrower than the legend): no heatmap colour
but that of |Δ| ≥ 8, and the legend is outside the heatmap's H × W pixels anyway."""
LEGEND_INK = (0, 0, 0)
LEGEND_WIDTH = 400
LEGEND_MARGIN = 6
LEGEND_LINE = 16
LEGEND_CELL = 30
LEGEND_SWATCH = 12
LEGEND_FONT = 11


def delta_grey(delta: np.ndarray | int) -> np.ndarray:
    """The heatmap's grey level for an 8-bit |Δ|: min(255, |Δ|·DIFF_AMPLIFY)."""
    return np.clip(np.asarray(delta, np.int32) * DIFF_AMPLIFY, 0, 255).astype(np.uint8)


def diff_heatmap(c: Comparison) -> np.ndarray:
    """uint8 (H, W, 3): |Δ|·DIFF_AMPLIFY in grey on compared pixels, red over tolerance, orange for pixels
    drawn from the triangle across an edge, cyan GPU-only coverage, magenta reference-only coverage, dark
    grey for the eroded band; black where both show the background."""
    level = delta_grey(c.delta)
    out = np.full(c.delta.shape + (3,), COLOR_BACKGROUND, np.uint8)
    out[(c.reference_owner >= 0) | c.gpu_coverage] = COLOR_EDGE_BAND
    out[c.compared] = level[c.compared, None]
    out[c.over_mask] = COLOR_OVER
    out[c.edge_flips] = COLOR_TRIANGLE_FLIP
    out[c.gpu_only] = COLOR_GPU_ONLY
    out[c.reference_only] = COLOR_REFERENCE_ONLY
    return out


@dataclass(frozen=True)
class LegendEntry:
    """One coloured box of the legend: what it stands for, its colour, and where it is (x0, y0, x1, y1) in the
    legend, which starts at the heatmap's bottom left."""

    text: str
    colour: tuple[int, int, int]
    box: tuple[int, int, int, int]


def legend_entries(tolerance: Tolerance = TOLERANCE) -> list[LegendEntry]:
    """The colour bar's cells (|Δ| 0 … 7, '8+'), then one swatch per other colour of the heatmap."""
    m, line = LEGEND_MARGIN, LEGEND_LINE
    bar_top = m + line
    entries = [LegendEntry(f"{k}+" if k == LEGEND_LEVELS[-1] else str(k), tuple(int(g) for g in (delta_grey(k),) * 3),
                           (m + i * LEGEND_CELL, bar_top, m + (i + 1) * LEGEND_CELL, bar_top + LEGEND_SWATCH))
               for i, k in enumerate(LEGEND_LEVELS)]
    swatches = [(f"over tolerance: more than {tolerance.max_abs_diff} levels on a compared pixel", COLOR_OVER),
                ("flat: drawn from the triangle across an edge", COLOR_TRIANGLE_FLIP),
                ("covered by the GPU only", COLOR_GPU_ONLY),
                ("covered by the reference only", COLOR_REFERENCE_ONLY),
                (f"band of {tolerance.erosion_px} px along edges, not compared", COLOR_EDGE_BAND),
                ("background in both (or a difference of 0)", COLOR_BACKGROUND)]
    top = bar_top + LEGEND_SWATCH + line + m
    for i, (text, colour) in enumerate(swatches):
        y = top + i * line
        entries.append(LegendEntry(text, colour, (m, y, m + LEGEND_SWATCH, y + LEGEND_SWATCH)))
    return entries


def diff_legend(width: int, tolerance: Tolerance = TOLERANCE) -> np.ndarray:
    """uint8 (h, width, 3): the 8-bit |Δ| colour bar and the coverage colours, to put under the heatmap."""
    from PIL import Image, ImageDraw

    entries = legend_entries(tolerance)
    height = entries[-1].box[3] + LEGEND_MARGIN
    legend = Image.new("RGB", (width, height), LEGEND_PAPER)
    draw = ImageDraw.Draw(legend)
    font = font_of(LEGEND_FONT)
    m, bar = LEGEND_MARGIN, len(LEGEND_LEVELS)
    # ASCII only: Pillow's built-in font has no Δ
    draw.text((m, m), f"|GPU - reference| in 8-bit levels (largest of R, G, B), grey = {DIFF_AMPLIFY} x level:",
              fill=LEGEND_INK, font=font)
    first, last = entries[0].box, entries[bar - 1].box
    draw.rectangle((first[0] - 1, first[1] - 1, last[2], last[3]), outline=LEGEND_INK)
    for i, e in enumerate(entries):
        x0, y0, x1, y1 = e.box
        draw.rectangle((x0, y0, x1 - 1, y1 - 1), fill=e.colour)
        if i < bar:
            draw.text(((x0 + x1 - draw.textlength(e.text, font=font)) / 2, y1 + 1), e.text, fill=LEGEND_INK,
                      font=font)
        else:
            draw.rectangle((x0 - 1, y0 - 1, x1, y1), outline=LEGEND_INK)
            draw.text((x1 + m, y0 - 1), e.text, fill=LEGEND_INK, font=font)
    return np.asarray(legend)


def diff_image(c: Comparison) -> np.ndarray:
    """diff.png: the heatmap (its H × W pixels unchanged, at the top left) with the legend underneath; the
    picture is widened with the legend's paper where the heatmap is narrower than the legend."""
    heat = diff_heatmap(c)
    h, w = heat.shape[:2]
    width = max(w, LEGEND_WIDTH)
    legend = diff_legend(width, c.tolerance)
    out = np.empty((h + legend.shape[0], width, 3), np.uint8)
    out[:h, :w] = heat
    out[:h, w:] = LEGEND_PAPER
    out[h:] = legend
    return out


def write_images(c: Comparison, folder: str | Path) -> list[Path]:
    """Write gpu.png, reference.png and diff.png (`diff_image`: heatmap and legend) into `folder` (atomically);
    return their paths."""
    folder = Path(folder)
    return [save_png(folder / "gpu.png", c.gpu8), save_png(folder / "reference.png", c.reference8),
            save_png(folder / "diff.png", diff_image(c))]
