"""Images out: radiance to 8-bit, labelled side-by-side panels, and PNG and NPY files (written by `atomic_io`).

`to_8bit` and `labelled_row` are public (`shading_lab.to_8bit`, `shading_lab.labelled_row`): they make
exactly the PNG bytes and the labelled sheet that `shading-lab render` writes.
"""

from __future__ import annotations

import functools
import io
from pathlib import Path

import numpy as np

from .atomic_io import atomic_write, atomic_write_new


def to_8bit(radiance: np.ndarray, gamma: float | None = None) -> np.ndarray:
    """Radiance (H, W, 3) to the uint8 image a PNG holds: round(clamp(R, 0, 1)^(1/gamma) · 255).

    `gamma=None` (the scene's default) is classic OpenGL output, round(clamp(R, 0, 1) · 255); pass
    `scene.render.gamma` to match `render -o x.png`. A pixel with a NaN or Inf channel is drawn in
    `nonfinite.MARK` (magenta), never an error: the lab's one rule for them (docs/numerics.md).
    """
    from . import nonfinite

    bad = nonfinite.mask(radiance)
    x = np.clip(radiance, 0.0, 1.0)
    if bad.any():
        x = np.nan_to_num(x, nan=0.0)
    if gamma is not None:
        x = x ** (1.0 / gamma)
    out = np.round(x * 255.0).astype(np.uint8)
    if bad.any():
        out[bad] = nonfinite.MARK if out.ndim == 3 and out.shape[-1] == 3 else 255
    return out


def png_bytes(rgb8: np.ndarray) -> bytes:
    """uint8 (H, W, 3) pixels encoded as an RGB PNG: what `save_png` writes and a notebook shows.

    The buffer is named *.png, so Pillow loads only its PNG plugin (`format="PNG"` loads five)."""
    from PIL import Image

    buffer = io.BytesIO()
    buffer.name = "image.png"
    Image.fromarray(np.ascontiguousarray(rgb8), "RGB").save(buffer)
    return buffer.getvalue()


def save_png(path: str | Path, rgb8: np.ndarray, overwrite: bool = True) -> Path:
    """An 8-bit RGB PNG, written atomically; with overwrite=False a free numbered name is chosen."""
    return (atomic_write if overwrite else atomic_write_new)(path, lambda fh: fh.write(png_bytes(rgb8)))


class _PlainWrites:
    """A file seen only through `write`, so that numpy writes with Python's file calls, whose errors carry the
    system's reason ("No space left on device"), rather than its C `tofile`, which reports a short write on a
    full disk as "49152 requested and 16352 written"."""

    def __init__(self, fh: io.BufferedWriter):
        self.write = fh.write


def save_npy(path: str | Path, array: np.ndarray) -> Path:
    """float32 radiance as .npy, written atomically."""
    return atomic_write(path, lambda fh: np.save(_PlainWrites(fh), np.asarray(array, np.float32)))


@functools.lru_cache(maxsize=32)
def font_of(size: int):
    """Pillow's built-in font at `size` pixels (a fixed small bitmap font on Pillow < 10.1), loaded once per size:
    loading it parses the embedded TrueType font, which costs more than drawing a line of text."""
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:
        return ImageFont.load_default()


def labelled_row(panels: list[np.ndarray], labels: list[str], gap: int = 4,
                 background: tuple[int, int, int] = (24, 24, 24)) -> np.ndarray:
    """uint8 (H, W, 3) panels side by side, `gap` pixels apart, each with its label centred on a strip underneath.

    The sheet `render --mode all` writes (the lecture's comparison slide); all panels must have one size.
    Returns a uint8 (H + strip, N·W + (N-1)·gap, 3) image.
    """
    from PIL import Image, ImageDraw

    h, w = panels[0].shape[:2]
    strip = max(18, h // 14)
    sheet = Image.new("RGB", (len(panels) * w + (len(panels) - 1) * gap, h + strip), background)
    draw = ImageDraw.Draw(sheet)
    font = font_of(max(12, int(strip * 0.7)))
    for i, (panel, label) in enumerate(zip(panels, labels)):
        x = i * (w + gap)
        sheet.paste(Image.fromarray(panel, "RGB"), (x, 0))
        tw = draw.textlength(label, font=font)
        draw.text((x + (w - tw) / 2, h + strip * 0.12), label, fill=(235, 235, 235), font=font)
    return np.asarray(sheet)
