"""Saving from the window: Ctrl+S writes the shown state as a new scene file, P the frame as a PNG with the shown
scene in its text chunks (both numbered, never overwriting: `screenshot.py`). Each save, and each failure, is told
through `Session.notify` (on screen and printed)."""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np

from ..errors import LabError
from ..scene import Scene
from ..scene.write import scene_toml
from .reloading import Reporter
from .screenshot import SCENE_KEY, save_scene_as, save_screenshot
from .session import Session


class Saver:
    """Ctrl+S and P for one window: `status()` is the view's words for the PNG (the HUD's, without fps)."""

    def __init__(self, session: Session, scene_path: Path, out_dir: Path, reporter: Reporter,
                 status: Callable[[], list[str]]):
        self.session, self.scene_path, self.out_dir = session, scene_path, out_dir
        self.reporter, self.status = reporter, status

    def saved_scene(self, size: tuple[int, int]) -> Scene:
        """What Ctrl+S writes: the session's scene to save, at `size` (the picture on screen)."""
        return self.session.saved().with_render(size=tuple(size))

    def save_scene(self, size: tuple[int, int]) -> None:
        """Ctrl+S: the shown state as a new `NAME-edited-N.toml` beside the scene file."""
        note = self.session.saved_note()
        text = scene_toml(self.saved_scene(size), self.scene_path.parent,
                          f"saved by shading-lab view from {self.scene_path.name}" + (f"\n{note}" if note else ""))
        try:
            path = save_scene_as(self.scene_path, text)
        except LabError as exc:
            self.reporter.report(exc, "the window open; the scene was not saved")
            return
        self.session.notify(f"saved {path.name}" + (" (the light shown alone only)" if note else ""), "saved",
                            f"shading-lab: view: saved {path}" + (f" ({note})" if note else ""))

    def screenshot_text(self, size: tuple[int, int]) -> dict[str, str]:
        """PNG text chunks: the shown scene at the picture's size (`render` of it gives the picture) and the view."""
        shown = self.session.shown().with_render(size=tuple(size))
        view = " · ".join(self.status()[:-1])
        return {"Software": "shading-lab view", "Source": str(self.scene_path), "shading-lab:view": view,
                SCENE_KEY: scene_toml(shown, comment=f"shown by shading-lab view from {self.scene_path.name}")}

    def save_screenshot(self, rgb8: np.ndarray) -> None:
        """P: `rgb8` (the scene's area of the frame) as the next shading-lab-NNNN.png."""
        size = (rgb8.shape[1], rgb8.shape[0])
        try:
            path = save_screenshot(self.out_dir, rgb8, self.screenshot_text(size))
        except OSError as exc:
            self.session.notify(f"the screenshot could not be saved in {self.out_dir} ({exc.strerror}).", "error")
            return
        except LabError as exc:
            self.reporter.report(exc, "the window open; no screenshot was saved")
            return
        self.session.notify(f"saved {path.name} ({size[0]}x{size[1]})", "saved",
                            f"shading-lab: view: saved {path} ({size[0]}x{size[1]})")
