"""Saving from the window: Ctrl+S writes the shown state as a new scene file, P the frame as a PNG with the shown
scene in its text chunks (both numbered, never overwriting: `screenshot.py`). Each save, and each failure, is told
through `Session.notify` (on screen and printed)."""

from __future__ import annotations

from ..errors import LabError
from ..scene import Scene
from ..scene.write import scene_toml
from .hud import status_parts
from .screenshot import SCENE_KEY, save_scene_as, save_screenshot


class Saving:
    """The saving half of `View` (a mixin: it reads the view's session, scene path, frame and title figures)."""

    def saved_scene(self) -> Scene:
        """What Ctrl+S writes: the session's scene to save, at the framebuffer's size (the picture on screen)."""
        return self.session.saved().with_render(size=tuple(self.framebuffer_size()))

    def save_scene(self) -> None:
        """Ctrl+S: the shown state as a new `NAME-edited-N.toml` beside the scene file."""
        note = self.session.saved_note()
        text = scene_toml(self.saved_scene(), self.scene_path.parent,
                          f"saved by shading-lab view from {self.scene_path.name}" + (f"\n{note}" if note else ""))
        try:
            path = save_scene_as(self.scene_path, text)
        except LabError as exc:
            self._report(exc, "the window open; the scene was not saved")
            return
        self.session.notify(f"saved {path.name}" + (" (the light shown alone only)" if note else ""), "saved",
                            f"shading-lab: view: saved {path}" + (f" ({note})" if note else ""))

    def screenshot_text(self, size: tuple[int, int]) -> dict[str, str]:
        """PNG text chunks: the shown scene at the frame's size (`render` of it gives the frame) and the view."""
        shown = self.session.shown().with_render(size=tuple(size))
        view = " · ".join(status_parts(self.session, self.triangles, self._fps, long=True)[:-1])
        return {"Software": "shading-lab view", "Source": str(self.scene_path), "shading-lab:view": view,
                SCENE_KEY: scene_toml(shown, comment=f"shown by shading-lab view from {self.scene_path.name}")}

    def _save_screenshot(self, size: tuple[int, int]) -> None:
        try:
            path = save_screenshot(self.out_dir, self.read_screen(size), self.screenshot_text(size))
        except OSError as exc:
            self.session.notify(f"the screenshot could not be saved in {self.out_dir} ({exc.strerror}).", "error")
            return
        except LabError as exc:
            self._report(exc, "the window open; no screenshot was saved")
            return
        self.session.notify(f"saved {path.name} ({size[0]}x{size[1]})", "saved",
                            f"shading-lab: view: saved {path} ({size[0]}x{size[1]})")

