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
EDGE_INSET = 14.0
"""An off-screen light's arrow sits this far (window units, times the UI scale) inside the view's edge."""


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
    the camera), a segment for its direction (None: a point light), the point a drag grabs (the position while
    it is in view, or a directional arrow's tail), and for a point or spot light outside the view the place and
    outward unit direction of an arrow at the view's edge (None while it is inside)."""

    index: int
    type: str
    at: tuple[float, float] | None
    arrow: tuple[tuple[float, float], tuple[float, float]] | None
    handle: tuple[float, float] | None = None
    edge: tuple[tuple[float, float], tuple[float, float]] | None = None


def marker_at(markers: list[Marker], x: float, y: float, radius: float) -> int | None:
    """The light whose handle (position, or directional arrow's tail) is nearest (x, y) within `radius` (window
    units), or None."""
    best = None
    for m in markers:
        if m.handle is not None:
            d = float(np.hypot(m.handle[0] - x, m.handle[1] - y))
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


def edge_arrow(eye_point: np.ndarray, projection: np.ndarray, size: tuple[float, float],
               inset: float) -> tuple[tuple[float, float], tuple[float, float]] | None:
    """For an eye-space point outside the view (beside it, or behind the camera): where on the view's edge, `inset`
    inside it, an arrow points towards it, and that outward unit direction (y down); None for a point in view."""
    x, y, z = (float(v) for v in eye_point[:3])
    w, h = size
    direction = np.array([x * projection[0, 0] * w / 2, -y * projection[1, 1] * h / 2])
    if -z > 0:
        sx, sy = direction / -z + (w / 2, h / 2)
        if 0 <= sx <= w and 0 <= sy <= h:
            return None
    length = float(np.linalg.norm(direction))
    if length == 0.0:
        direction, length = np.array([0.0, 1.0]), 1.0
    unit = direction / length
    half = np.array([max(w / 2 - inset, 0.0), max(h / 2 - inset, 0.0)])
    reach = min((half[i] / abs(unit[i]) for i in (0, 1) if unit[i] != 0.0), default=0.0)
    at = np.array([w / 2, h / 2]) + reach * unit
    return (float(at[0]), float(at[1])), (float(unit[0]), float(unit[1]))


def light_markers(scene: Scene, window_size: tuple[float, float], fb_size: tuple[int, int],
                  inset: float = EDGE_INSET) -> list[Marker]:
    """Where each light of `scene` (its camera, the framebuffer's aspect) is drawn in the window; a point or spot
    light outside the view gets an arrow `inset` inside the view's edge."""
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
            out.append(Marker(i, light.type, None, (a, b) if a and b else None, a if a and b else None))
            continue
        pos = np.asarray(light.position, float)
        points = [pos]
        if light.type == "spot":
            d = np.asarray(light.direction, float)
            points.append(pos + SPOT_ARROW * distance * d / np.linalg.norm(d))
        got = _to_window(np.array(points), view, projection, window_size, cam.near)
        arrow = (got[0], got[1]) if len(got) == 2 and got[0] and got[1] else None
        edge = edge_arrow(view @ np.r_[pos, 1.0], projection, window_size, inset)
        out.append(Marker(i, light.type, got[0], arrow, got[0] if edge is None else None, edge))
    return out


def _shift(point: tuple[float, float] | None, dx: float, dy: float) -> tuple[float, float] | None:
    return None if point is None else (point[0] + dx, point[1] + dy)


def panel_markers(scene: Scene, viewports: list[Viewport], fb_height: int,
                  scale: tuple[float, float], inset: float = EDGE_INSET) -> tuple[list[Marker], float]:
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
            projected[(w, h)] = light_markers(scene, size, (w, h), inset)
        for m in projected[(w, h)]:
            arrow = None if m.arrow is None else (_shift(m.arrow[0], dx, dy), _shift(m.arrow[1], dx, dy))
            edge = None if m.edge is None else (_shift(m.edge[0], dx, dy), m.edge[1])
            out.append(replace(m, at=_shift(m.at, dx, dy), arrow=arrow, handle=_shift(m.handle, dx, dy), edge=edge))
        height = size[1]
    return out, height
