"""What the window says about the view, as plain data: the status words (title and HUD line), the comparison
view's quadrant labels, the light markers' screen geometry, and the window-to-framebuffer scale.

No glfw, no GL, no ImGui: the words and the geometry are tested without a display; `gui.py` draws them.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .. import modes
from ..draw_list import projection_matrix, view_matrix
from ..scene import TERMS, Scene
from .panels import Viewport, compare_title
from .session import Session
from .state import shininess_values

SPOT_ARROW = 0.25
"""A spot's direction is drawn this fraction of the camera's distance to its target long (world units)."""
DIRECTIONAL_ARROW = 0.35
"""A directional light is an arrow ending at the camera target, this fraction of that distance long."""


def framebuffer_scale(window_size: tuple[int, int], fb_size: tuple[int, int]) -> tuple[float, float]:
    """Framebuffer pixels per window unit (2 on a HiDPI screen at 200 %): mouse positions arrive in window
    units, viewports and screenshots are in framebuffer pixels."""
    if window_size[0] <= 0 or window_size[1] <= 0:
        return 1.0, 1.0
    return fb_size[0] / window_size[0], fb_size[1] / window_size[1]


def p_text(scene: Scene) -> str:
    p = shininess_values(scene)
    return f"{p[0]:g}" if len(p) == 1 else (f"{p[0]:g}..{p[-1]:g}" if p else "-")


def status_parts(session: Session, triangles: int, fps: float, long: bool = False) -> list[str]:
    """Mode, variant, p, terms, active light, triangles, fps; `long` (the HUD) names terms and light always,
    the title only when they are not at their defaults."""
    s = session.state
    parts = [compare_title() if s.compare else s.mode, f"specular {s.specular}", f"p {p_text(session.shown())}"]
    if long or s.terms != TERMS:
        parts.append("terms " + ("+".join(s.terms) or "none"))
    if s.light is not None:
        parts.append(f"light {s.light + 1}/{s.light_count} ({session.edited.lights[s.light].type})")
    elif long:
        parts.append({0: "no lights", 1: "1 light"}.get(s.light_count, f"all {s.light_count} lights"))
    parts += [f"{triangles} triangles", f"{fps:.0f} fps"]
    return parts


def quadrant_labels(panels: list[tuple[str, Viewport]], fb_height: int,
                    scale: tuple[float, float]) -> list[tuple[str, tuple[float, float, float, float]]]:
    """(label, (x0, y0, x1, y1) in window units, y down) of each comparison panel: the mode's name and words."""
    out = []
    for mode, (x, y, w, h) in panels:
        entry = modes.mode(mode)
        top = fb_height - (y + h)
        out.append((f"{entry.term}", (x / scale[0], top / scale[1], (x + w) / scale[0], (top + h) / scale[1])))
    return out


@dataclass(frozen=True)
class Marker:
    """One light on screen, in window units (y down): a dot where it is (None: a directional light or behind
    the camera) and a segment for its direction (None: a point light)."""

    index: int
    type: str
    at: tuple[float, float] | None
    arrow: tuple[tuple[float, float], tuple[float, float]] | None


def marker_at(markers: list[Marker], x: float, y: float, radius: float) -> int | None:
    """The light whose position marker is nearest (x, y) within `radius` (window units), or None."""
    best = None
    for m in markers:
        if m.at is not None:
            d = float(np.hypot(m.at[0] - x, m.at[1] - y))
            if d <= radius and (best is None or d < best[0]):
                best = (d, m.index)
    return None if best is None else best[1]


def _to_window(points: np.ndarray, view: np.ndarray, projection: np.ndarray, size: tuple[float, float],
               near: float) -> list[tuple[float, float] | None]:
    """World points → window units, None for a point closer than the near plane (it would not project)."""
    eye = np.c_[points, np.ones(len(points))] @ view.T
    clip = eye @ projection.T
    out: list[tuple[float, float] | None] = []
    for e, c in zip(eye, clip):
        if -e[2] < near:
            out.append(None)
            continue
        x, y = c[0] / c[3], c[1] / c[3]
        out.append((float((x + 1) / 2 * size[0]), float((1 - y) / 2 * size[1])))
    return out


def light_markers(scene: Scene, window_size: tuple[float, float], fb_size: tuple[int, int]) -> list[Marker]:
    """Where each light of `scene` (its camera, the framebuffer's aspect) is drawn in the window."""
    view, projection = view_matrix(scene), projection_matrix(scene, fb_size)
    cam = scene.camera
    distance = float(np.linalg.norm(np.subtract(cam.position, cam.target)))
    out = []
    for i, light in enumerate(scene.lights):
        if light.type == "directional":
            d = np.asarray(light.direction, float)
            d = d / np.linalg.norm(d)
            end = np.asarray(cam.target, float)
            a, b = _to_window(np.array([end - DIRECTIONAL_ARROW * distance * d, end]), view, projection,
                              window_size, cam.near)
            out.append(Marker(i, light.type, None, (a, b) if a and b else None))
            continue
        pos = np.asarray(light.position, float)
        points = [pos]
        if light.type == "spot":
            d = np.asarray(light.direction, float)
            points.append(pos + SPOT_ARROW * distance * d / np.linalg.norm(d))
        got = _to_window(np.array(points), view, projection, window_size, cam.near)
        arrow = (got[0], got[1]) if len(got) == 2 and got[0] and got[1] else None
        out.append(Marker(i, light.type, got[0], arrow))
    return out


def _shift(point: tuple[float, float] | None, dx: float, dy: float) -> tuple[float, float] | None:
    return None if point is None else (point[0] + dx, point[1] + dy)


def panel_markers(scene: Scene, viewports: list[Viewport], fb_height: int,
                  scale: tuple[float, float]) -> tuple[list[Marker], float]:
    """The light markers of every panel (the comparison view's quadrants, each its own projection of the scene),
    in window units, and the height in window units of one panel (a drag of a marker moves the light as far as
    that panel's projection says)."""
    out: list[Marker] = []
    height = 0.0
    projected: dict[tuple[int, int], list[Marker]] = {}  # the comparison view's panels share one size
    for x, y, w, h in viewports:
        size = (w / scale[0], h / scale[1])
        dx, dy = x / scale[0], (fb_height - (y + h)) / scale[1]
        if (w, h) not in projected:
            projected[(w, h)] = light_markers(scene, size, (w, h))
        for m in projected[(w, h)]:
            arrow = None if m.arrow is None else (_shift(m.arrow[0], dx, dy), _shift(m.arrow[1], dx, dy))
            out.append(replace(m, at=_shift(m.at, dx, dy), arrow=arrow))
        height = size[1]
    return out, height
