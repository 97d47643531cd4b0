"""How far the float32 exact surfaces (shaders/exact.frag) may lie from truth.py's float64, pixel by pixel.

The stability study's bound (docs/numerics.md) with the ray cast in place of the mesh:

    bound = TAU·(1 + |R|) + S·expm1(p·EPS_S) + max_k |R_k − R|

R is the float64 truth, S its specular part alone, and R_k the truth with every light nudged as the study
nudges it and the object moved by EPS_INPUT times its distance from the eye along ±x, ±y, ±z: a float32 ray
(or inverse model-view) is off by far less than that angle, so R_k spans what rounding the ray can do,
including the steep change of the hit point near a silhouette. Where a nudged truth misses a pixel the truth
covers, that pixel lies on a silhouette within float32 of its centre and is unbounded (inf).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from shading_lab.draw_list import DrawList
from shading_lab.errorview.errormap import truth_draw_list
from shading_lab.numerics import (CONDITIONING_NUDGES, EPS_INPUT, EPS_S, MAX_EXPONENT_OF_E, TAU, perturbed,
                                  specular_exponent, specular_only)
from shading_lab.truth import render_truth


def _moved(draw_list: DrawList, k: int) -> DrawList:
    """Lights nudged as the stability study does it, every object moved by EPS_INPUT·(distance) along axis k."""
    axis = np.eye(3)[k // 2] * (1.0 if k % 2 == 0 else -1.0)
    nudged = perturbed(draw_list, k)
    items = []
    for item in nudged.items:
        mv = item.modelview.copy()
        mv[:3, 3] += EPS_INPUT * float(np.linalg.norm(mv[:3, 3])) * axis
        items.append(dataclasses.replace(item, modelview=mv))
    return dataclasses.replace(nudged, items=tuple(items))


def exact_bound(draw_list: DrawList) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """float64 truth (H, W, 3), its coverage, and the per-pixel, per-channel float32 bound of the GPU's exact image."""
    draw_list = truth_draw_list(draw_list)
    truth = render_truth(draw_list)
    R = truth.radiance
    p = specular_exponent(draw_list)
    lobe = np.expm1(min(p * EPS_S, MAX_EXPONENT_OF_E)) if p > 0 else 0.0
    bound = TAU * (1.0 + np.abs(R)) + render_truth(specular_only(draw_list)).radiance * lobe
    spread = np.zeros_like(R)
    for k in range(CONDITIONING_NUDGES):
        moved = render_truth(_moved(draw_list, k))
        spread = np.maximum(spread, np.where(moved.covered[..., None], np.abs(moved.radiance - R), np.inf))
    bound = bound + np.where(truth.covered[..., None], spread, 0.0)
    return R, truth.covered, bound
