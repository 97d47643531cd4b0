"""Saving from the window: Ctrl+S writes the shown state as a new scene file, P the frame as a PNG with the shown
scene in its text chunks (both numbered, never overwriting: `screenshot.py`). Each save, and each failure, is told
through `Session.notify` (on screen and printed).

A save never ends the window. Where the first folder cannot take the file (read-only, a full disk), the next of
`fallback_folders` does (the current folder, then $XDG_DATA_HOME/shading-lab), and the notice says where it went
and why; where none can, it says so and the edits stay in the window for another try."""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np

from ..errors import LabError
from ..scene import Scene
from ..scene.write import scene_toml
from .notices import ECHO_PREFIX
from .reloading import Reporter
from .screenshot import SCENE_KEY, fallback_folders, save_scene_in, save_screenshot
from .session import Session


def save_with_fallback(first: Path, write_in: Callable[[Path], Path]) -> tuple[Path | None, list[str]]:
    """`write_in(folder)` for `first`, then each fallback folder until one works (made if missing): the path written,
    or None, and why each folder tried before it failed ('FOLDER: reason')."""
    failures: list[str] = []
    for folder in fallback_folders(first):
        try:
            folder.mkdir(parents=True, exist_ok=True)
            return write_in(folder), failures
        except LabError as exc:
            failures.append(str(exc).rstrip("."))
        except OSError as exc:
            failures.append(f"{folder}: {exc.strerror or exc}")
    return None, failures


def reload_problem(text: str, scene_path: Path) -> str | None:
    """Why `text` would fail to load as a scene file beside `scene_path`, or None: Ctrl+S writes only files that
    load (a value the keys pushed past the loader's limits would otherwise make a file that cannot be opened)."""
    import tomllib

    from ..scene import parse_scene

    try:
        parse_scene(tomllib.loads(text), scene_path)
    except (LabError, tomllib.TOMLDecodeError) as exc:
        return str(exc)
    return None


class Saver:
    """Ctrl+S and P for one window: `status()` is the view's words for the PNG (the HUD's, without fps)."""

    def __init__(self, session: Session, scene_path: Path, out_dir: Path, reporter: Reporter,
                 status: Callable[[], list[str]]):
        self.session, self.scene_path, self.out_dir = session, scene_path, out_dir
        self.reporter, self.status = reporter, status

    def _saved_where(self, what: str, first: Path, write_in: Callable[[Path], Path], detail: str = "",
                     short: str = "") -> Path | None:
        """Write through `save_with_fallback` and tell the user where the file went, or why it went nowhere."""
        path, failures = save_with_fallback(first, write_in)
        why = "; ".join(failures)
        if path is None:
            self.session.notify(f"{what} was not saved: no folder could take it", "error",
                                f"{ECHO_PREFIX}{what} was not saved: {why}. The window stays open with every edit; "
                                "fix a folder and press the key again.")
        elif failures:
            self.session.notify(f"saved {path} instead: {first} cannot take it", "refused",
                                f"{ECHO_PREFIX}saved {path}{detail} instead ({why}).")
        else:
            self.session.notify(f"saved {path.name}{short}", "saved", f"{ECHO_PREFIX}saved {path}{detail}")
        return path

    def saved_scene(self, size: tuple[int, int]) -> Scene:
        """What Ctrl+S writes: the session's scene to save, at `size` (the scene's area: the picture on screen)."""
        return self.session.saved().with_render(size=tuple(size))

    def save_scene(self, size: tuple[int, int]) -> None:
        """Ctrl+S: the shown state as a new `NAME-edited-N.toml` beside the scene file (or in a fallback folder,
        its mesh paths then relative to that folder); never a file that would not load again."""
        note = self.session.saved_note()
        comment = f"saved by shading-lab view from {self.scene_path.name}" + (f"\n{note}" if note else "")
        try:
            scene = self.saved_scene(size)
            problem = reload_problem(scene_toml(scene, self.scene_path.parent, comment), self.scene_path)
        except (LabError, ValueError) as exc:  # a size of 0 (minimized), a NaN the TOML writer refuses
            problem = str(exc)
        if problem is not None:
            self.session.notify("the scene was not saved: the file would not load again", "error",
                                f"{ECHO_PREFIX}the scene was not saved: the file would not load again ({problem}). "
                                "The window stays open with every edit.")
            return
        self._saved_where("the scene", self.scene_path.parent,
                          lambda folder: save_scene_in(folder, self.scene_path, scene_toml(scene, folder, comment)),
                          f" ({note})" if note else "", " (the light shown alone only)" if note else "")

    def screenshot_text(self, size: tuple[int, int]) -> dict[str, str]:
        """PNG text chunks: the shown scene at the picture's size (`render` of it gives the picture) and the view."""
        shown = self.session.shown().with_render(size=tuple(size))
        view = " · ".join(self.status()[:-1])
        return {"Software": "shading-lab view", "Source": str(self.scene_path), "shading-lab:view": view,
                SCENE_KEY: scene_toml(shown, comment=f"shown by shading-lab view from {self.scene_path.name}")}

    def save_screenshot(self, rgb8: np.ndarray) -> None:
        """P: `rgb8` (the scene's area of the frame) as the next shading-lab-NNNN.png."""
        size = (rgb8.shape[1], rgb8.shape[0])
        text = self.screenshot_text(size)
        self._saved_where("the screenshot", self.out_dir, lambda folder: save_screenshot(folder, rgb8, text),
                          f" ({size[0]}x{size[1]})")
