"""Error figures of an image against the ground truth or the reference, and frame timings.

Errors are measured on what a viewer sees: radiance clamped to [0, 1] (and raised to 1/gamma when the
scene sets one), per RGB channel, in 8-bit units (×255, not rounded, so small differences still count)
and relative to the true value. Only pixels both images cover are compared; pixels that only one
covers are counted separately as the silhouette mismatch.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

RELATIVE_FLOOR = 1.0 / 255.0
"""Relative errors divide by max(true value, one 8-bit step), so black pixels do not divide by zero."""
PERCENTILE = 99.0


def displayed(radiance: np.ndarray, gamma: float | None) -> np.ndarray:
    """What the PNG shows, before rounding: clamp(R, 0, 1)^(1/gamma), float64."""
    x = np.clip(np.asarray(radiance, np.float64), 0.0, 1.0)
    return x ** (1.0 / gamma) if gamma is not None else x


@dataclass(frozen=True)
class ErrorFigures:
    """RMSE, max and 99th percentile in 8-bit units and relative, over the pixels both images cover."""

    rmse_8bit: float
    max_8bit: float
    p99_8bit: float
    rmse_rel: float
    max_rel: float
    p99_rel: float
    compared_pixels: int
    silhouette_mismatch: int


def signed_difference_8bit(image: np.ndarray, covered: np.ndarray, truth: np.ndarray, truth_covered: np.ndarray,
                           gamma: float | None = None) -> np.ndarray:
    """float64 (H, W, 3): displayed(image) − displayed(truth) in 8-bit units, NaN where either has no surface.

    The one definition of the per-pixel error: `error_figures` summarizes it, the error view draws it.
    """
    out = (displayed(image, gamma) - displayed(truth, gamma)) * 255.0
    out[~(covered & truth_covered)] = np.nan
    return out


def mean_square(x: np.ndarray) -> float:
    """The mean of x², summed exactly (math.fsum): NumPy's SIMD sums depend on the array's alignment in memory,
    and the same image must give the same figures to the last bit in every process."""
    return math.fsum((x * x).ravel().tolist()) / x.size


def error_figures(image: np.ndarray, covered: np.ndarray, truth: np.ndarray, truth_covered: np.ndarray,
                  gamma: float | None = None, difference: np.ndarray | None = None) -> ErrorFigures:
    """Compare `image` with `truth` on the pixels both cover; count the pixels only one of them covers.

    `difference`, when given, is `signed_difference_8bit` of the same arguments (callers that also draw it
    compute it once).
    """
    both = covered & truth_covered
    mismatch = int(np.count_nonzero(covered ^ truth_covered))
    if not both.any():
        nan = math.nan
        return ErrorFigures(nan, nan, nan, nan, nan, nan, 0, mismatch)
    if difference is None:
        difference = signed_difference_8bit(image, covered, truth, truth_covered, gamma)
    e8 = np.abs(difference[both])
    rel = e8 / 255.0 / np.maximum(displayed(truth[both], gamma), RELATIVE_FLOOR)
    return ErrorFigures(
        rmse_8bit=math.sqrt(mean_square(e8)),
        max_8bit=float(e8.max()),
        p99_8bit=float(np.percentile(e8, PERCENTILE)),
        rmse_rel=math.sqrt(mean_square(rel)),
        max_rel=float(rel.max()),
        p99_rel=float(np.percentile(rel, PERCENTILE)),
        compared_pixels=int(np.count_nonzero(both)),
        silhouette_mismatch=mismatch,
    )


@dataclass(frozen=True)
class Timing:
    """Median, min and max of repeated measurements, in milliseconds."""

    median: float
    min: float
    max: float
    count: int

    @staticmethod
    def of(seconds: list[float]) -> "Timing":
        ms = np.asarray(seconds) * 1e3
        return Timing(float(np.median(ms)), float(ms.min()), float(ms.max()), len(ms))

    def __str__(self) -> str:
        return f"{self.median:8.2f} ms [{self.min:.2f}–{self.max:.2f}]"


def time_frames(draw: Callable[[], None], finish: Callable[[], None], read: Callable[[], object],
                frames: int, warmup: int) -> tuple[Timing, Timing, object]:
    """Time `frames` frames after `warmup` untimed ones: draw+finish and read-back separately; the last read."""
    last = None
    for _ in range(warmup):
        draw()
        finish()
        last = read()
    render, readback = [], []
    clock = time.perf_counter
    for _ in range(frames):
        t0 = clock()
        draw()
        finish()
        t1 = clock()
        last = read()
        t2 = clock()
        render.append(t1 - t0)
        readback.append(t2 - t1)
    return Timing.of(render), Timing.of(readback), last
