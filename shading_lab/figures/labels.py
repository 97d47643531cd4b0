"""What a sheet of mode panels says it draws: each panel's mode and, above them, the variant where it is not the
model's default (Blinn-Phong's half vector for Phong's reflection vector, fewer than the three terms).

A reader assumes the lecture's model, R = ka·Ia + kd·I·max(0, n·l) + ks·I·max(0, e·r)^p; a sheet drawn with
`--specular blinn` or `render.terms = ["ambient", "diffuse"]` says so, so that two sheets that differ only in
that are told apart.
"""

from __future__ import annotations

import numpy as np

from ..image import font_of, labelled_row
from ..scene import TERMS, RenderSettings, Scene

SPECULAR_NAMES = {"phong": "Phong (e·r)", "blinn": "Blinn-Phong (n·h)"}
"""The specular variants as figures name them."""
DEFAULT_SPECULAR = RenderSettings.specular
GAP = 4
BACKGROUND = (24, 24, 24)
INK = (235, 235, 235)


def variant_note(scene: Scene, specular: str | None = None) -> str:
    """'' for the lecture's model; else what differs, e.g. 'Blinn-Phong (n·h) specular · terms: ambient + diffuse'.

    The specular variant is named only where the specular term is computed (otherwise it changes nothing)."""
    terms = scene.render.terms
    variant = specular or scene.render.specular
    parts = []
    if "specular" in terms and variant != DEFAULT_SPECULAR:
        parts.append(f"{SPECULAR_NAMES[variant]} specular")
    if tuple(terms) != TERMS:
        parts.append(terms_words(terms))
    return " · ".join(parts)


def terms_words(terms: tuple[str, ...]) -> str:
    """'terms: ambient + diffuse'."""
    return "terms: " + (" + ".join(terms) if terms else "none")


MIN_FONT = 8
"""The smallest font a note shrinks to when it is wider than the sheet."""


def _caption_strip(text: str, width: int, height: int) -> np.ndarray:
    """The note centred on a strip `height` high, in the captions' font, smaller where it would not fit."""
    from PIL import Image, ImageDraw

    strip = Image.new("RGB", (width, height), BACKGROUND)
    draw = ImageDraw.Draw(strip)
    size = max(12, int(height * 0.7))
    font = font_of(size)
    while size > MIN_FONT and draw.textlength(text, font=font) > width - 2 * GAP:
        size -= 1
        font = font_of(size)
    draw.text((max(GAP, (width - draw.textlength(text, font=font)) / 2), height * 0.12), text, fill=INK, font=font)
    return np.asarray(strip)


def mode_sheet(panels: list[np.ndarray], labels: list[str], note: str = "") -> np.ndarray:
    """The panels side by side with their captions underneath (`image.labelled_row`) and, when `note` is not
    empty, one more strip on top saying it (`variant_note`): the picture `render --mode a,b` writes."""
    row = labelled_row(panels, labels)
    if not note:
        return row
    strip = row.shape[0] - panels[0].shape[0]
    return np.concatenate([_caption_strip(note, row.shape[1], strip), row])
