"""The UI scale: one factor for the panel, the HUD, the comparison labels, the markers and the on-screen messages,
so they can be read from the back of a lecture hall.

By default it follows the screen and the window: the part of the monitor's content scale that window units do
not already hold (2 on X11 at 200 %, 1 where the window's units are points, as on macOS), times the window's
height over `REFERENCE_HEIGHT` (never below 1), so a 1280 × 800 window draws the HUD at 13 × 800 / 480 ≈ 22 px.
`--ui-scale` or the `=` / `-` keys set it instead. Plain arithmetic: no glfw, no ImGui.
"""

from __future__ import annotations

import argparse
import math

BASE_FONT_PX = 13.0
"""ImGui's font size at scale 1 (window units)."""
REFERENCE_HEIGHT = 480.0
"""A window this tall (in the screen's points) draws at scale 1; a taller one scales with its height."""
MIN_SCALE, MAX_SCALE = 0.5, 4.0
STEP = 2.0 ** 0.25
"""One `=` or `-` press multiplies or divides the scale by this (four presses double it)."""


def default_ui_scale(window_height: float, content_scale: float = 1.0, framebuffer_scale: float = 1.0) -> float:
    """The scale for a window `window_height` units tall on a screen of `content_scale` (glfw's window content
    scale) whose framebuffer has `framebuffer_scale` pixels per window unit."""
    density = max(1.0, content_scale / max(framebuffer_scale, 1e-6))
    points = window_height / density
    return clamp_ui_scale(density * max(1.0, points / REFERENCE_HEIGHT))


def clamp_ui_scale(scale: float) -> float:
    return min(MAX_SCALE, max(MIN_SCALE, scale))


def step_ui_scale(scale: float, steps: int) -> float:
    """The scale after `steps` presses of `=` (positive) or `-` (negative), on the grid of STEP's powers."""
    k = round(math.log(scale, STEP)) + steps
    return clamp_ui_scale(STEP ** k)


def parse_ui_scale(text: str) -> float:
    """`--ui-scale`'s value: a number from MIN_SCALE to MAX_SCALE."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not MIN_SCALE <= value <= MAX_SCALE:
        raise argparse.ArgumentTypeError(f"ui scale {text!r}: a number from {MIN_SCALE:g} to {MAX_SCALE:g} was "
                                         "expected (1 draws the panel's text 13 px high, 2 twice that)")
    return value
