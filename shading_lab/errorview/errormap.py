"""The per-pixel error of a shading mode against a target image of the same draw list, and how it is measured.

Targets: `truth` (the exact surface the mesh approximates, shaded with the same lighting at the exact hit and
normal), `phong` (per-pixel Phong on the same mesh: the interpolation error of flat and Gouraud) and `reference`
(the float64 NumPy reference of the same mode: float32 against float64). The difference and its figures come from
`metrics` (`signed_difference_8bit`, `error_figures`), the code the error-vs-time study measures with, so
for the same draw list the numbers agree exactly.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..compare import gpu_pass
from ..draw_list import DrawList
from ..metrics import ErrorFigures, error_figures, signed_difference_8bit
from ..shader_source import mode_features
from . import TARGETS

if TYPE_CHECKING:
    from ..gpu.renderer import Renderer
    from .exact import ExactSurfaces


@dataclass(frozen=True)
class ErrorMap:
    """One mode against one target: the signed difference, both coverages and the figures."""

    mode: str
    target: str
    difference: np.ndarray
    """float32 (H, W, 3): displayed(mode) − displayed(target) in 8-bit units, NaN where either has no surface."""
    covered: np.ndarray
    target_covered: np.ndarray
    figures: ErrorFigures

    @property
    def magnitude(self) -> np.ndarray:
        """(H, W) float32: |Δ| in 8-bit units, the largest over the channels; 0 where not both cover."""
        return np.nan_to_num(np.fmax.reduce(np.abs(self.difference), axis=2), nan=0.0)

    @property
    def mode_only(self) -> np.ndarray:
        return self.covered & ~self.target_covered

    @property
    def target_only(self) -> np.ndarray:
        return self.target_covered & ~self.covered


def error_map_of(image: np.ndarray, covered: np.ndarray, target: np.ndarray, target_covered: np.ndarray,
                 mode: str, target_name: str, gamma: float | None = None) -> ErrorMap:
    """The error map of two already rendered images (H, W, 3) with their coverage masks."""
    difference = signed_difference_8bit(image, covered, target, target_covered, gamma)
    figures = error_figures(image, covered, target, target_covered, gamma, difference=difference)
    return ErrorMap(mode, target_name, difference.astype(np.float32), covered, target_covered, figures)


def truth_draw_list(draw_list: DrawList) -> DrawList:
    """The draw list lit as its mode lights it (ambient mode: the ambient term only), for the exact surface."""
    return dataclasses.replace(draw_list, features=mode_features(draw_list.mode, draw_list.features))


def target_image(renderer: Renderer, draw_list: DrawList, target: str,
                 exact: ExactSurfaces | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The target of a draw list and its coverage: `truth` from `exact` on the GPU when given, else float64 truth.py."""
    if target == "truth":
        if exact is not None:
            return exact.render(draw_list)
        from ..truth import render_truth

        truth = render_truth(truth_draw_list(draw_list))
        return truth.radiance, truth.covered
    if target == "phong":
        image, covered, _ = gpu_pass(renderer, dataclasses.replace(draw_list, mode="phong"))
        return image, covered
    if target == "reference":
        from ..reference.render import render_draw_list

        image, owner = render_draw_list(draw_list, return_coverage=True)
        return image, owner >= 0
    raise ValueError(f"unknown error target {target!r}; one of {TARGETS}")


def error_map(renderer: Renderer, draw_list: DrawList, target: str, exact: ExactSurfaces | None = None) -> ErrorMap:
    """Render `draw_list` on the GPU and its target, and measure the mode against it.

    Works in a headless renderer or one made on a window's context (`Renderer(ctx=...)`); pass an
    `ExactSurfaces` of the same context to take the truth from the GPU (the live view), or none for the
    float64 truth (the headless command and the study)."""
    if target == "truth":
        from .exact import require_exact

        require_exact(draw_list)
    image, covered, _ = gpu_pass(renderer, draw_list)
    reference, reference_covered = target_image(renderer, draw_list, target, exact)
    return error_map_of(image, covered, reference, reference_covered, draw_list.mode, target,
                        draw_list.scene.render.gamma)
