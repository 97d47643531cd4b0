"""NaN and Inf in a picture: the lab's one rule (docs/numerics.md, "NaN and Inf in a picture").

The lab's own shaders never produce them (the guards of docs/numerics.md, section 1), but an edited shader or a
user's own arithmetic can, so they are never a crash: every 8-bit image (`image.to_8bit`, hence every PNG, sheet,
GIF and notebook picture) draws such a pixel in `MARK` (magenta), and the commands count them and say where they
are (`finding`): `compare` as a failure, `render`, `grid`, `turntable` and `profile` as a warning beside the file.
"""

from __future__ import annotations

import warnings

import numpy as np

from .errors import PixelWarning

MARK = (255, 0, 255)
"""The 8-bit colour of a pixel with a NaN or an infinite channel."""
MARK_NAME = "magenta"


def mask(radiance: np.ndarray) -> np.ndarray:
    """True where a pixel is not finite: any channel (the last axis) of an (..., H, W, C) array, each element of
    an (H, W) one; integer images are always finite."""
    a = np.asarray(radiance)
    shape = a.shape[:-1] if a.ndim >= 3 else a.shape
    if not np.issubdtype(a.dtype, np.inexact) or _all_finite(a):
        return np.zeros(shape, bool)
    bad = ~np.isfinite(a)
    return bad.any(axis=-1) if a.ndim >= 3 else bad


def _all_finite(a: np.ndarray) -> bool:
    """The common case, without an array of flags as large as the image: a float64 sum of float32 values cannot
    overflow, so it is finite exactly when every value is (NumPy sums in small buffered blocks)."""
    with np.errstate(all="ignore"):
        return bool(np.isfinite(np.add.reduce(a, axis=None, dtype=np.float64)))


def count(radiance: np.ndarray) -> int:
    """How many pixels hold a NaN or an Inf."""
    return int(np.count_nonzero(mask(radiance)))


def finding(radiance: np.ndarray, what: str = "the image", drawn: str = f"drawn {MARK_NAME}") -> str | None:
    """'42 of 3,072 pixels are NaN in WHAT (drawn magenta; the first at x 3, y 5)', or None if none are.

    `drawn` says what became of them in the output ("kept as NaN in x.npy")."""
    bad = mask(radiance)
    n = int(np.count_nonzero(bad))
    if not n:
        return None
    where = np.argwhere(bad)[0]
    at = f"x {where[1]}, y {where[0]}" if bad.ndim == 2 else f"index {tuple(int(i) for i in where)}"
    kinds = _kinds(np.asarray(radiance))
    return (f"{n:,} of {bad.size:,} pixels {'is' if n == 1 else 'are'} {kinds} in {what} ({drawn}; "
            f"the first at {at})")


def _kinds(a: np.ndarray) -> str:
    nan, inf = bool(np.isnan(a).any()), bool(np.isinf(a).any())
    return "NaN or Inf" if nan and inf else ("NaN" if nan else "infinite")


_CAUSE = "the lab's own shaders never produce them, so an edited shader or the arithmetic that made the image did"


def warn(radiance: np.ndarray, what: str = "the image", drawn: str = f"drawn {MARK_NAME}") -> int:
    """Warn (`PixelWarning`, printed by the CLI as 'shading-lab: warning: ...') if `radiance` holds NaN or Inf
    pixels; returns how many it holds."""
    text = finding(radiance, what, drawn)
    if text is not None:
        warnings.warn(PixelWarning(f"{text}; {_CAUSE}."), stacklevel=2)
    return 0 if text is None else count(radiance)


def warn_drawn(pixels: int, what: str) -> None:
    """The same warning for a count gathered while drawing (`Renderer.nonfinite_pixels`) of 8-bit images."""
    if pixels:
        warnings.warn(PixelWarning(f"{pixels:,} {'pixel' if pixels == 1 else 'pixels'} of {what} "
                                   f"{'is' if pixels == 1 else 'are'} NaN or Inf (drawn {MARK_NAME}); {_CAUSE}."),
                      stacklevel=2)
