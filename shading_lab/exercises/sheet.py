"""The sheet of a failed check: student | expected | signed difference (blue too dark, red too bright) with its
colour bar, the mistake's region outlined in yellow on all three panels, and the diagnosis and hint under them."""

from __future__ import annotations

import textwrap

import numpy as np

from ..compare import coverage_edges
from ..image import font_of
from .results import CheckResult

MIN_PANEL_WIDTH = 240
BACKGROUND = (24, 24, 24)
INK = (235, 235, 235)
OUTLINE = (255, 220, 0)
PLAIN = str.maketrans({"−": "-", "≤": "<=", "≥": ">=", "×": "x", "…": "..."})
"""Signs Pillow's built-in font lacks, written as it can draw them."""
MIN_SCALE = 8
"""The colour bar spans at least ±8/255; else the 99th percentile of |Δ| on the wrong pixels."""


def diverging(signed: np.ndarray, scale: float) -> np.ndarray:
    """uint8 (H, W, 3): red for positive (too bright), blue for negative (too dark), black for 0."""
    t = np.clip(signed / scale, -1.0, 1.0)
    out = np.zeros(signed.shape + (3,), np.uint8)
    out[..., 0] = np.round(255 * np.maximum(t, 0)).astype(np.uint8)
    out[..., 2] = np.round(255 * np.maximum(-t, 0)).astype(np.uint8)
    out[..., 1] = np.round(60 * np.abs(t)).astype(np.uint8)
    return out


def _outlined(panel: np.ndarray, region: np.ndarray) -> np.ndarray:
    out = panel.copy()
    out[coverage_edges(region) & region] = OUTLINE
    return out


def _scaled(panel: np.ndarray, factor: int) -> np.ndarray:
    return panel.repeat(factor, axis=0).repeat(factor, axis=1) if factor > 1 else panel


def sheet_image(c: CheckResult) -> np.ndarray:
    """uint8 (H, W, 3): the sheet of one failed check (its `sheet` data must be set)."""
    from PIL import Image, ImageDraw

    s = c.sheet
    wrong = s.region
    magnitude = np.abs(s.signed[s.region]) if s.region.any() else np.abs(s.signed).ravel()
    scale = max(float(MIN_SCALE), float(np.percentile(magnitude, 99)) if magnitude.size else MIN_SCALE)
    panels = [_outlined(p, wrong) for p in (s.student, s.expected, diverging(s.signed, scale))]
    h, w = panels[0].shape[:2]
    factor = max(1, -(-MIN_PANEL_WIDTH // w))
    panels = [_scaled(p, factor) for p in panels]
    ph, pw = panels[0].shape[:2]
    gap, title_h, bar_h = 6, 22, 38
    font, small = font_of(14), font_of(12)
    text = [f"{c.label}: {c.diagnosis.message if c.diagnosis else c.status}"]
    text += [f"hint: {' '.join(h.split())}" for h in (c.diagnosis.hints if c.diagnosis else [])]
    text = [t.translate(PLAIN) for t in text]
    width = 3 * pw + 2 * gap
    chars = max(40, int(width / 7))
    wrapped = [line for t in text for line in textwrap.wrap(t, chars)]
    height = title_h + ph + bar_h + 8 + 16 * len(wrapped) + 8
    sheet = Image.new("RGB", (width, height), BACKGROUND)
    draw = ImageDraw.Draw(sheet)
    for i, (panel, title) in enumerate(zip(panels, ("student", "expected (NumPy reference)",
                                                    "signed difference"))):
        x = i * (pw + gap)
        draw.text((x + 4, 4), title, fill=INK, font=font)
        sheet.paste(Image.fromarray(np.ascontiguousarray(panel), "RGB"), (x, title_h))
    bar_x, bar_y, bar_w = 2 * (pw + gap) + 4, title_h + ph + 6, pw - 8
    ramp = np.linspace(-scale, scale, bar_w)[None, :].repeat(10, axis=0)
    sheet.paste(Image.fromarray(diverging(ramp, scale), "RGB"), (bar_x, bar_y))
    draw.rectangle((bar_x - 1, bar_y - 1, bar_x + bar_w, bar_y + 10), outline=(120, 120, 120))
    draw.text((bar_x, bar_y + 13), f"-{scale:.0f}/255 too dark", fill=(120, 160, 255), font=small)
    right = f"+{scale:.0f}/255 too bright"
    draw.text((bar_x + bar_w - draw.textlength(right, font=small), bar_y + 13), right, fill=(255, 120, 120),
              font=small)
    draw.text((4, title_h + ph + 8), "yellow outline: where the mistake is", fill=OUTLINE, font=small)
    y = title_h + ph + bar_h + 8
    for line in wrapped:
        draw.text((4, y), line, fill=INK, font=small)
        y += 16
    return np.asarray(sheet)
