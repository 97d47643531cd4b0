"""The GL side of shaders/error_pixel.glsl, shared by every program that includes it: the ErrorView block's values
(its layout and binding are `shader_abi`'s) and the texture units of its samplers."""

from __future__ import annotations

import moderngl
import numpy as np

from ..compare import SENTINEL
from ..gpu.blocks import pack_block
from ..palette import COLOR_BACKGROUND, COLOR_MODE_ONLY, COLOR_TARGET_ONLY
from ..shader_abi import ERROR_VIEW, ERROR_VIEW_BINDING

SAMPLER_UNITS = {"mode_image": 0, "colour_scale": 1, "target_image": 2, "figures_image": 3, "mode_depth": 4,
                 "target_depth": 5}
"""Texture unit of each sampler the error programs declare (a program sets those it uses)."""


def _rgba(colour: tuple[int, int, int]) -> np.ndarray:
    return np.array([*colour, 255]) / 255.0


def pack_error_view(scale: float, gamma: float | None, tile: int) -> bytes:
    """The ErrorView block: colour-scale top, 1/gamma, the sentinel, the reduction tile and the flat colours."""
    return pack_block(ERROR_VIEW, {
        "settings": np.array([scale, 1.0 / gamma if gamma else 1.0, SENTINEL, float(tile)]),
        "background_color": _rgba(COLOR_BACKGROUND), "mode_only_color": _rgba(COLOR_MODE_ONLY),
        "target_only_color": _rgba(COLOR_TARGET_ONLY)})


def bind_error_pixel(program: moderngl.Program) -> None:
    """Point a program's ErrorView block and samplers at the binding and units above."""
    if "ErrorView" in program:
        program["ErrorView"].binding = ERROR_VIEW_BINDING
    for name, unit in SAMPLER_UNITS.items():
        if name in program:
            program[name].value = unit
