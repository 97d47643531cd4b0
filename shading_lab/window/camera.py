"""Mouse camera controls: orbit, pan and zoom, each returning a new scene `Camera` (float64 math).

The mouse moves the scene as if grabbed: dragging right turns the object right (the camera goes left),
dragging down tips its top towards the viewer. The camera's `up` stays the scene's up; the elevation is
kept at least `MIN_POLAR_DEG` away from it, so the view never becomes parallel to `up` (which the scene
loader refuses too).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..scene import Camera

ORBIT_RAD_PER_PX = math.radians(0.4)
ZOOM_PER_STEP = 0.9
MIN_POLAR_DEG = 1.0


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _rotate(v: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' rotation of v about the unit axis."""
    c, s = math.cos(angle), math.sin(angle)
    return v * c + np.cross(axis, v) * s + axis * float(axis @ v) * (1.0 - c)


def _vec(v: np.ndarray) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def orbit(camera: Camera, dx: float, dy: float, rad_per_px: float = ORBIT_RAD_PER_PX) -> Camera:
    """Move the camera on the sphere around its target by a drag of (dx, dy) pixels (y down)."""
    target = np.array(camera.target, float)
    offset = np.array(camera.position, float) - target
    up = _unit(np.array(camera.up, float))
    offset = _rotate(offset, up, -dx * rad_per_px)
    polar = math.acos(max(-1.0, min(1.0, float(_unit(offset) @ up))))
    lo = math.radians(MIN_POLAR_DEG)
    new_polar = min(math.pi - lo, max(lo, polar - dy * rad_per_px))
    right = np.cross(offset, up)
    if np.linalg.norm(right) > 0 and new_polar != polar:
        offset = _rotate(offset, _unit(right), polar - new_polar)
    return replace(camera, position=_vec(target + offset))


def _view_plane_shift(camera: Camera, depth: float, dx: float, dy: float, height_px: int) -> np.ndarray:
    """The world shift that moves a point `depth` in front of the camera by (dx, dy) pixels on screen (y down)."""
    forward = _unit(np.array(camera.target, float) - np.array(camera.position, float))
    right = _unit(np.cross(forward, np.array(camera.up, float)))
    true_up = np.cross(right, forward)
    per_px = 2.0 * depth * math.tan(math.radians(camera.fov_y) / 2.0) / max(1, height_px)
    return (dx * right - dy * true_up) * per_px


def pan(camera: Camera, dx: float, dy: float, height_px: int) -> Camera:
    """Shift camera and target in the view plane so the point at the target follows the cursor."""
    position, target = np.array(camera.position, float), np.array(camera.target, float)
    shift = -_view_plane_shift(camera, float(np.linalg.norm(target - position)), dx, dy, height_px)
    return replace(camera, position=_vec(position + shift), target=_vec(target + shift))


def drag_point(camera: Camera, point: tuple[float, float, float], dx: float, dy: float,
               height_px: int) -> tuple[float, float, float]:
    """A point (a light) moved parallel to the view plane so that it follows the cursor by (dx, dy) pixels."""
    p = np.array(point, float)
    forward = _unit(np.array(camera.target, float) - np.array(camera.position, float))
    depth = float((p - np.array(camera.position, float)) @ forward)
    return _vec(p + _view_plane_shift(camera, depth, dx, dy, height_px))


def zoom(camera: Camera, steps: float) -> Camera:
    """Move towards the target by a factor ZOOM_PER_STEP per wheel step (negative steps move away)."""
    position, target = np.array(camera.position, float), np.array(camera.target, float)
    offset = position - target
    distance = float(np.linalg.norm(offset))
    new = min(max(distance * ZOOM_PER_STEP ** steps, camera.near), max(camera.far, distance))
    return replace(camera, position=_vec(target + offset * (new / distance)))


def drag_direction(camera: Camera, direction: tuple[float, float, float], length: float, dx: float, dy: float,
                   height_px: int) -> tuple[float, float, float]:
    """A directional light's direction d after a drag of (dx, dy) pixels on its arrow's tail, the point
    target − length·d on a sphere around the camera target: the tail follows the cursor on that sphere (on the half
    it is on, seen from the camera or hidden behind it), and stops at the sphere's outline when the cursor leaves it."""
    target, eye = np.array(camera.target, float), np.array(camera.position, float)
    tail = target - length * _unit(np.array(direction, float))
    ray = _unit(np.array(drag_point(camera, _vec(tail), dx, dy, height_px)) - eye)
    oc = eye - target
    b = float(oc @ ray)
    disc = b * b - (float(oc @ oc) - length * length)
    if disc >= 0:
        facing = float((tail - target) @ (eye - tail)) >= 0  # the tail on the sphere's visible half
        point = eye + (-b - math.sqrt(disc) if facing else -b + math.sqrt(disc)) * ray
    else:
        point = target + length * _unit(eye - b * ray - target)
    return _vec(_unit(target - point))
