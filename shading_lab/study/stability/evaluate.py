"""One case of the stability catalogue in one mode and specular variant: the GPU image, drawn twice with the
guards and once without, against the float64 reference and its float32 bound (shading_lab/numerics.py)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...draw_list import DrawList, prepare
from ...numerics import Expected, expected
from .catalogue import Case


@dataclass(frozen=True)
class Result:
    """One case in one mode and specular variant: the GPU image against the reference and its bound."""

    case: str
    mode: str
    specular: str
    max_abs: float
    rms: float
    nonfinite: int
    f32_inputs: float
    bound: float
    over: int
    conditioned: int
    repeatable: bool
    unguarded_nonfinite: int
    unguarded_max: float

    @property
    def ok(self) -> bool:
        return self.nonfinite == 0 and self.over == 0 and self.repeatable


def _max_abs(a: np.ndarray, b: np.ndarray) -> float:
    with np.errstate(invalid="ignore"):
        d = np.abs(a - b)
    return float("inf") if not np.all(np.isfinite(d)) else float(d.max())


def gpu_image(renderer, draw_list: DrawList) -> np.ndarray:
    """Draw `draw_list` and read it back as float64 (from the float32 framebuffer)."""
    renderer.draw(draw_list)
    return renderer.read().astype(np.float64)


@dataclass(frozen=True)
class Outcome:
    """What `evaluate` found, with the images behind it."""

    result: Result
    gpu: np.ndarray
    unguarded: np.ndarray
    expected: Expected


def evaluate(renderer, case: Case, mode: str, specular: str, cache: dict | None = None) -> Outcome:
    """Render a case twice with guards and once without; compare with the reference and its bound.

    `cache` (keyed by case, mode, specular) keeps the reference work between backends.
    """
    key = (case.name, mode, specular)
    draw_list = prepare(case.scene, mode=mode, specular=specular)
    exp = cache.get(key) if cache is not None else None
    if exp is None:
        exp = expected(draw_list)
        if cache is not None:
            cache[key] = exp
    first, second = gpu_image(renderer, draw_list), gpu_image(renderer, draw_list)
    unguarded = gpu_image(renderer, prepare(case.scene, mode=mode, specular=specular, guards=False))
    finite = np.isfinite(first).all(axis=-1)
    with np.errstate(invalid="ignore"):
        delta = np.abs(first - exp.reference)
    over = int(np.count_nonzero(~finite | (delta > exp.bound).any(axis=-1)))
    result = Result(
        case=case.name, mode=mode, specular=specular,
        max_abs=_max_abs(first, exp.reference),
        rms=float(np.sqrt(np.mean(np.where(np.isfinite(delta), delta, 0.0) ** 2))),
        nonfinite=int(np.count_nonzero(~finite)),
        f32_inputs=exp.f32_inputs, bound=float(exp.bound.max()), over=over,
        conditioned=int(np.count_nonzero(exp.conditioned)),
        repeatable=bool(np.array_equal(first, second, equal_nan=True)),
        unguarded_nonfinite=int(np.count_nonzero(~np.isfinite(unguarded).all(axis=-1))),
        unguarded_max=_max_abs(unguarded, exp.reference),
    )
    return Outcome(result, first, unguarded, exp)
