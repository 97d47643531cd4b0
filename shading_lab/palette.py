"""The colours of the lab's diagnostic pictures, in one place: compare's diff heatmap (`figures.diff_image`) and the
error view's maps, on the CPU (`errorview.heatmap`) and on the GPU (`errorview.pixel`, the window, the notebook).
Silhouette mismatches share one cyan in both, so a reader who knows one picture can read the other."""

from __future__ import annotations

import numpy as np

COLOR_OVER = (255, 0, 0)
"""compare: a compared pixel over the tolerance."""
COLOR_TRIANGLE_FLIP = (255, 160, 0)
"""compare: a flat-mode pixel drawn from the triangle across an edge."""
COLOR_GPU_ONLY = (0, 230, 255)
"""compare: covered by the GPU only."""
COLOR_REFERENCE_ONLY = (255, 0, 230)
"""compare: covered by the reference only."""
COLOR_EDGE_BAND = (48, 48, 48)
"""compare: the eroded band along edges, not compared."""
COLOR_BACKGROUND = (0, 0, 0)
"""Both pictures: background in both images."""

COLOR_MODE_ONLY = COLOR_GPU_ONLY
"""Error view: pixels the mode covers and the target does not (silhouette mismatch): the cyan `compare` uses for
the GPU's."""
COLOR_TARGET_ONLY = (0, 255, 80)
"""Error view: pixels the target covers and the mode does not (silhouette mismatch)."""
TEXT = (235, 235, 235)
"""Error view: the words on a sheet."""
SHEET = (24, 24, 24)
"""Error view: the sheet around the maps."""

SCALE_ANCHORS = np.array([(13, 8, 135), (126, 3, 168), (204, 71, 120), (248, 149, 64), (240, 249, 33)], float)
"""The error view's colour scale from 0 to the top, evenly spaced anchors interpolated linearly (matplotlib's
'plasma' samples)."""
LEVELS = 256


def colour_scale() -> np.ndarray:
    """uint8 (LEVELS, 3): the colour of |Δ| = scale·i/(LEVELS − 1)."""
    x = np.linspace(0.0, len(SCALE_ANCHORS) - 1, LEVELS)
    return np.stack([np.interp(x, np.arange(len(SCALE_ANCHORS)), SCALE_ANCHORS[:, c]) for c in range(3)],
                    axis=1).round().astype(np.uint8)
