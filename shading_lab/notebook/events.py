"""Browser events (jupyter-rfb's renderview spec) as the window's gestures and key-table actions.

Keys: the browser names a key by the character it types (`"b"`, `"["`, `"1"`) or by a word (`"Tab"`); the key
table names it as glfw does (`"B"`, `"LEFT_BRACKET"`, `"1"`, `"TAB"`), so one small table maps the words and
punctuation and letters are upper-cased. Pointer: left drag orbits, right drag (or shift + left) pans, the wheel
zooms, as in the window (`window.camera`); positions are CSS pixels, as the window's are screen pixels.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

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
        """Feed a pointer or wheel event to the session's camera; True when the camera moved."""
        kind = event.get("type") or event.get("event_type")
        x, y = float(event.get("x", 0.0)), float(event.get("y", 0.0))
        if kind == "pointer_down":
            button = event.get("button")
            if button in (LEFT, RIGHT, MIDDLE):
                self.button, self.x, self.y = button, x, y
                self.pans = button != LEFT or "Shift" in event.get("modifiers", ())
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
            steps = -float(event.get("dy", 0.0)) / WHEEL_PX_PER_STEP
            if steps:
                session.zoom(steps)
                return True
        return False
