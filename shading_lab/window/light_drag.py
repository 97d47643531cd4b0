"""Dragging a light by its marker: a point or spot light moves parallel to the view plane under the cursor; a
directional light turns, its arrow's tail following the cursor on a sphere around the camera target (a small
arcball). Changes go through `Session.set_value`, as the panel's do."""

from __future__ import annotations

import numpy as np

from .camera import drag_direction, drag_point
from .hud import DIRECTIONAL_ARROW
from .session import Session


def drag_light(session: Session, index: int, dx: float, dy: float, height: float) -> None:
    """Move light `index` by a drag of (dx, dy) window units on a view `height` window units tall."""
    light, camera = session.edited.lights[index], session.camera
    if light.type == "directional":
        length = DIRECTIONAL_ARROW * float(np.linalg.norm(np.subtract(camera.position, camera.target)))
        turned = drag_direction(camera, light.direction, length, dx, dy, height)
        session.set_value(f"lights[{index}].direction", list(turned))
        return
    session.set_value(f"lights[{index}].position", list(drag_point(camera, light.position, dx, dy, height)))
