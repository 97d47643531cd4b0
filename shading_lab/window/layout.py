"""Where the window puts things in window units: the scene's area beside the panel, and each comparison
quadrant's light markers clipped to that quadrant. Plain arithmetic (no glfw, no GL, no ImGui)."""

from __future__ import annotations

import math
from dataclasses import replace

from ..scene import Scene
from .hud import EDGE_INSET, Marker, panel_markers
from .panels import Viewport

Rect = tuple[float, float, float, float]
"""x0, y0, x1, y1 in window units, y down."""
Point = tuple[float, float]


def panel_left(panel: Rect | None, scale: tuple[float, float]) -> int:
    """Framebuffer pixels the panel (its window rectangle, or None: none shown) takes from the left."""
    return 0 if panel is None else math.ceil(panel[2] * scale[0])


def to_window_rect(viewport: Viewport, fb_height: int, scale: tuple[float, float]) -> Rect:
    """A GL viewport (framebuffer pixels, y up) as a window rectangle (window units, y down)."""
    x, y, w, h = viewport
    top = fb_height - (y + h)
    return (x / scale[0], top / scale[1], (x + w) / scale[0], (top + h) / scale[1])


def inside(point: Point | None, rect: Rect) -> bool:
    return point is not None and rect[0] <= point[0] <= rect[2] and rect[1] <= point[1] <= rect[3]


def clip_segment(a: Point, b: Point, rect: Rect) -> tuple[Point, Point] | None:
    """The part of segment ab inside `rect` (Liang-Barsky), or None if none is."""
    t0, t1 = 0.0, 1.0
    dx, dy = b[0] - a[0], b[1] - a[1]
    for p, q in ((-dx, a[0] - rect[0]), (dx, rect[2] - a[0]), (-dy, a[1] - rect[1]), (dy, rect[3] - a[1])):
        if p == 0:
            if q < 0:
                return None
            continue
        t = q / p
        if p < 0:
            t0 = max(t0, t)
        else:
            t1 = min(t1, t)
        if t0 > t1:
            return None
    return (a[0] + t0 * dx, a[1] + t0 * dy), (a[0] + t1 * dx, a[1] + t1 * dy)


def clip_marker(marker: Marker, rect: Rect) -> Marker | None:
    """The marker as far as it lies in `rect`: its dot, its grab handle and its edge arrow (a light off screen)
    only inside, its direction cut at the edge; None if nothing of it is inside."""
    at = marker.at if inside(marker.at, rect) else None
    arrow = None if marker.arrow is None else clip_segment(*marker.arrow, rect)
    edge = marker.edge if marker.edge is not None and inside(marker.edge[0], rect) else None
    if at is None and arrow is None and edge is None:
        return None
    handle = marker.handle if inside(marker.handle, rect) else None
    return replace(marker, at=at, arrow=arrow, edge=edge, handle=handle)


def area_markers(scene: Scene, viewports: list[Viewport], fb_height: int, scale: tuple[float, float],
                 inset: float = EDGE_INSET) -> tuple[list[Marker], float]:
    """Each panel's light markers (`hud.panel_markers`: `inset` is how far inside its edge a light off screen is
    pointed at), clipped to its own panel, and one panel's height."""
    markers, height = panel_markers(scene, viewports, fb_height, scale, inset)
    n = len(scene.lights)
    out: list[Marker] = []
    for i, viewport in enumerate(viewports):
        rect = to_window_rect(viewport, fb_height, scale)
        out += [m for m in (clip_marker(m, rect) for m in markers[i * n:(i + 1) * n]) if m is not None]
    return out, height
