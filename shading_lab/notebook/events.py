"""Browser events (jupyter-rfb's renderview spec) as the window's gestures and key-table actions.

Keys: the browser names a key by the character it types (`"b"`, `"["`, `"1"`) or by a word (`"Tab"`); the key
table names it as glfw does (`"B"`, `"LEFT_BRACKET"`, `"1"`, `"TAB"`), so one small table maps the words and
punctuation and letters are upper-cased. Pointer: left drag orbits, right drag (or shift + left) pans, the wheel
zooms, as in the window (`window.camera`); positions are CSS pixels, as the window's are screen pixels.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..scene import MAX_SIZE

from ..window.keys import CONTROL, action_for_key
from ..window.session import Session

BROWSER_TO_GLFW: dict[str, str] = {
    "Tab": "TAB", "Escape": "ESCAPE", "[": "LEFT_BRACKET", "]": "RIGHT_BRACKET", "{": "LEFT_BRACKET",
    "}": "RIGHT_BRACKET", "Enter": "ENTER", " ": "SPACE",
}
"""Browser key names that are not the glfw name upper-cased ('{' is shift+[ on US layouts)."""

LEFT, RIGHT, MIDDLE = 1, 2, 3
"""jupyter-rfb's button numbers."""
WHEEL_PX_PER_STEP = 100.0
"""One wheel notch scrolls 100 CSS pixels in Chromium and Firefox: one zoom step, as one glfw scroll unit."""


MAX_POINTER_PX = 1e6
"""The largest pointer coordinate taken (CSS pixels): beyond any screen, small enough for float64 camera math."""
MAX_WHEEL_PX = 10 * WHEEL_PX_PER_STEP
"""One wheel event moves at most ten notches (a dy of 1e9 would overflow the zoom's power)."""
EVENT_TYPES = frozenset({"resize", "pointer_down", "pointer_move", "pointer_up", "wheel", "key_down", "close"})


class BadEvent(ValueError):
    """A browser event whose fields cannot be used; the message says which (`checked_event`)."""


def _finite(event: dict, name: str, default: float | None = None, limit: float = math.inf) -> float:
    value = event.get(name, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise BadEvent(f"its {name} is {value!r}, not a number")
    value = float(value)
    if not math.isfinite(value) or abs(value) > limit:
        raise BadEvent(f"its {name} is {value!r}, not a finite number of magnitude at most {limit:g}")
    return value


def _modifiers(event: dict) -> tuple[str, ...]:
    mods = event.get("modifiers", ())
    if not isinstance(mods, (list, tuple)) or not all(isinstance(m, str) for m in mods):
        raise BadEvent(f"its modifiers are {mods!r}, not a list of names")
    return tuple(mods)


def checked_event(event: Any) -> dict[str, Any]:
    """The fields of one browser event that the viewer uses, checked and converted (numbers finite and in range,
    sizes whole pixels from 1 to MAX_SIZE, a wheel's dy clamped to MAX_WHEEL_PX); BadEvent says what is wrong."""
    if not isinstance(event, dict):
        raise BadEvent(f"it is {type(event).__name__}, not a dict")
    kind = event.get("type") or event.get("event_type")
    if kind not in EVENT_TYPES:
        raise BadEvent(f"its type is {kind!r}, not one of {', '.join(sorted(EVENT_TYPES))}")
    out: dict[str, Any] = {"type": kind}
    if kind == "resize":
        width = _finite(event, "pwidth", None) if event.get("pwidth") else _finite(event, "width")
        height = _finite(event, "pheight", None) if event.get("pheight") else _finite(event, "height")
        size = (round(width), round(height))
        if not all(1 <= n <= MAX_SIZE for n in size):
            raise BadEvent(f"its size {width:g}x{height:g} is not from 1x1 to {MAX_SIZE}x{MAX_SIZE} pixels")
        css = _finite(event, "height", height)
        out.update(size=size, css_height=css if css >= 1 else float(size[1]))
    elif kind in ("pointer_down", "pointer_move", "pointer_up", "wheel"):
        out.update(x=_finite(event, "x", 0.0, MAX_POINTER_PX), y=_finite(event, "y", 0.0, MAX_POINTER_PX),
                   modifiers=_modifiers(event), button=event.get("button"))
        if kind == "wheel":
            out["dy"] = max(-MAX_WHEEL_PX, min(MAX_WHEEL_PX, _finite(event, "dy", 0.0)))
    elif kind == "key_down":
        key = event.get("key")
        if not isinstance(key, str) or not 0 < len(key) <= 32:
            raise BadEvent(f"its key is {key!r}, not a key name")
        out.update(key=key, modifiers=_modifiers(event))
    return out


def glfw_key(browser_key: str, modifiers: tuple[str, ...] = ()) -> str:
    """The key table's name of a browser key (glfw's, without `KEY_`; `CONTROL+` in front when Ctrl is held)."""
    name = BROWSER_TO_GLFW.get(browser_key, browser_key.upper())
    return CONTROL + name if "Control" in modifiers else name


def key_action(browser_key: str, modifiers: tuple[str, ...] = (), table: dict[str, str] | None = None) -> str | None:
    """The key table's action for a browser key, or None when the key is not bound (Ctrl+B is not B)."""
    return (table if table is not None else action_for_key()).get(glfw_key(browser_key, modifiers))


@dataclass
class Pointer:
    """The drag in progress: the button it started with, whether it pans, and the last position."""

    button: int | None = None
    pans: bool = False
    x: float = 0.0
    y: float = 0.0

    def apply(self, event: dict[str, Any], session: Session, height_px: int) -> bool:
        """Feed a pointer or wheel event (checked by `checked_event`) to the session's camera; True when the camera
        moved."""
        kind = event["type"]
        x, y = event["x"], event["y"]
        if kind == "pointer_down":
            button = event.get("button")
            if button in (LEFT, RIGHT, MIDDLE):
                self.button, self.x, self.y = button, x, y
                self.pans = button != LEFT or "Shift" in event["modifiers"]
            return False
        if kind == "pointer_up":
            self.button = None
            return False
        if kind == "pointer_move" and self.button is not None:
            dx, dy = x - self.x, y - self.y
            self.x, self.y = x, y
            if dx == 0 and dy == 0:
                return False
            if self.pans:
                session.pan(dx, dy, height_px)
            else:
                session.orbit(dx, dy)
            return True
        if kind == "wheel":
            steps = -event["dy"] / WHEEL_PX_PER_STEP
            if steps:
                session.zoom(steps)
                return True
        return False
