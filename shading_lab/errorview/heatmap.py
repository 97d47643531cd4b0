"""The error map as a picture: |Δ| through a colour scale, silhouette mismatches in their own colours, a colour bar
labelled in 8-bit levels, and the figures under each map. NaN never reaches the image: pixels without both
surfaces get a flat colour of their own."""

from __future__ import annotations

import numpy as np

from .. import nonfinite
from ..image import font_of
from ..metrics import ErrorFigures
from ..palette import COLOR_BACKGROUND, COLOR_MODE_ONLY, COLOR_TARGET_ONLY, LEVELS, SHEET, TEXT, colour_scale
from . import DEFAULT_SCALE
from .errormap import ErrorMap

BAR_TICKS = 4


def heatmap(m: ErrorMap, scale: float = DEFAULT_SCALE) -> np.ndarray:
    """uint8 (H, W, 3): |Δ| (max over channels) from 0 to `scale` 8-bit levels through the colour scale."""
    level = np.asarray(m.magnitude, np.float64) / scale  # float64: |Δ| / 1e-300 in float32 would be 0/0
    index = np.rint(np.clip(np.nan_to_num(level, nan=0.0), 0.0, 1.0) * (LEVELS - 1)).astype(np.intp)
    out = colour_scale()[index]
    out[~(m.covered | m.target_covered)] = COLOR_BACKGROUND
    out[m.mode_only] = COLOR_MODE_ONLY
    out[m.target_only] = COLOR_TARGET_ONLY
    out[nonfinite_error(m)] = nonfinite.MARK
    return out


def nonfinite_error(m: ErrorMap) -> np.ndarray:
    """(H, W): pixels both images cover whose difference is NaN or Inf (an edited shader's NaN): drawn magenta,
    by the lab's one rule for them (`nonfinite`), not as an error of 0."""
    return nonfinite.mask(m.difference) & m.covered & m.target_covered


NO_SURFACE = "no surface: the mode and the target share no pixel"
"""The figures' words where nothing is compared (`--set objects=[]`): no RMSE exists, so none is printed."""


def figures_text(f: ErrorFigures, rmse: bool = True) -> str:
    """The figures in words (ASCII: the default font has no Greek or minus sign)."""
    if not f.compared_pixels:
        return f"{NO_SURFACE}  silhouette mismatch {f.silhouette_mismatch} px"
    return ((f"RMSE {f.rmse_8bit:.2f}  " if rmse else "") + f"max {f.max_8bit:.1f}  p99 {f.p99_8bit:.1f}  "
            f"silhouette mismatch {f.silhouette_mismatch} px")


def error_sheet(maps: list[ErrorMap], titles: list[str], scale: float = DEFAULT_SCALE, gap: int = 4) -> np.ndarray:
    """uint8 sheet: the heatmaps side by side, each titled with its RMSE and figures, above one colour bar."""
    from PIL import Image, ImageDraw

    h, w = maps[0].difference.shape[:2]
    size = max(11, min(18, w // 32))
    line = size + 4
    bar_h = max(10, size)
    width = len(maps) * w + (len(maps) - 1) * gap
    height = h + 2 * line + 6 + bar_h + 2 * line + 6
    sheet = Image.new("RGB", (width, height), SHEET)
    draw = ImageDraw.Draw(sheet)
    font = font_of(size)
    for i, (m, title) in enumerate(zip(maps, titles)):
        x = i * (w + gap)
        sheet.paste(Image.fromarray(heatmap(m, scale), "RGB"), (x, 0))
        headline = f"RMSE {m.figures.rmse_8bit:.2f}" if m.figures.compared_pixels else "no surface"
        draw.text((x + 4, h + 2), f"{title}: {headline}", fill=TEXT, font=font)
        draw.text((x + 4, h + 2 + line), figures_text(m.figures, rmse=False), fill=TEXT, font=font)
    top = h + 2 * line + 6
    bar_w = min(width - 8, max(160, width // 2))
    levels = colour_scale()[np.linspace(0, LEVELS - 1, bar_w).round().astype(np.intp)]
    sheet.paste(Image.fromarray(np.repeat(levels[None], bar_h, axis=0), "RGB"), (4, top))
    for k in range(BAR_TICKS + 1):
        x = 4 + round(k * (bar_w - 1) / BAR_TICKS)
        draw.line([(x, top + bar_h), (x, top + bar_h + 3)], fill=TEXT)
        label = f"{scale * k / BAR_TICKS:g}"
        tw = draw.textlength(label, font=font)
        draw.text((min(max(x - tw / 2, 0), width - tw), top + bar_h + 4), label, fill=TEXT, font=font)
    caption = f"|error| in 8-bit levels (largest of R, G, B; {scale:g} and over saturate)"
    draw.text((4, top + bar_h + 4 + line), caption, fill=TEXT, font=font)
    x = 8 + bar_w + 12
    for colour, words in ((COLOR_MODE_ONLY, "mode only"), (COLOR_TARGET_ONLY, "target only")):
        if x + bar_h + 8 + draw.textlength(words, font=font) > width:
            break
        draw.rectangle([x, top, x + bar_h, top + bar_h], fill=colour)
        draw.text((x + bar_h + 4, top), words, fill=TEXT, font=font)
        x += bar_h + 16 + round(draw.textlength(words, font=font))
    return np.asarray(sheet)
