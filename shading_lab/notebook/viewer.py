"""`Viewer`: the lab's interactive view in a notebook, rendered headless (EGL) in the kernel.

A `jupyter_rfb.RemoteFrameBuffer` whose frames are drawn by one `PictureMaker` (a context, a `Renderer` and an
offscreen framebuffer of the widget's size), from a `window.session.Session`, the same state and actions the
glfw window uses: the mouse orbits, pans and zooms, keys run the window's key table, and ipywidgets controls
beside the picture edit the session (see `controls.py`). Displayed, it shows the picture and the controls
side by side, with a PNG of the current frame as the static snapshot a saved notebook keeps.
"""

from __future__ import annotations

import asyncio
import base64
import html
from pathlib import Path
from typing import Any

import numpy as np

from .. import budget
from ..errors import LabError
from ..image import png_bytes
from ..paths import SHADER_DIR
from ..scene import Scene, load_scene
from ..window.keys import action_for_key, help_text
from ..window.exercise_view import NO_EXERCISE, ExerciseView, flip_shown
from ..window.notices import TO_STDERR
from ..window.reloading import programs_needed
from ..window.session import Session
from . import require

ipywidgets = require("ipywidgets")
RemoteFrameBuffer = require("jupyter_rfb").RemoteFrameBuffer

from .controls import Controls  # noqa: E402  (imports ipywidgets: after the extra's check)
from .events import BadEvent, Pointer, checked_event, key_action  # noqa: E402
from .pictures import PictureMaker  # noqa: E402

POINTER_EVENTS = frozenset({"pointer_down", "pointer_move", "pointer_up", "wheel"})


class Viewer(RemoteFrameBuffer):
    """`Viewer("scenes/teapot.toml", mode="phong", size=(640, 480))`: the scene, interactive, in a notebook cell.

    `session` is the viewing state (toggles, camera, edits), `controls` the widgets beside the picture,
    `frame()` the current picture as uint8 (H, W, 3)."""

    def __init__(self, scene_or_path: Scene | str | Path | None = None, mode: str | None = None,
                 specular: str | None = None, size: tuple[int, int] | None = None, backend: str = "auto",
                 shader_dir: Path = SHADER_DIR, exercise: str | Path | None = None,
                 submission: str | Path | None = None, **kwargs: Any):
        self.exercise = _exercise(exercise, submission, shader_dir)
        """With `exercise=`: the student's and the solution's composed folders (X flips; the student's first)."""
        if self.exercise is not None:
            shader_dir = self.exercise.shader_dir
            if scene_or_path is None:
                scene_or_path = self.exercise.first_scene()
        if isinstance(scene_or_path, Scene):
            scene, self.path = scene_or_path, scene_or_path.path
        elif isinstance(scene_or_path, (str, Path)):
            self.path = Path(scene_or_path)
            scene = load_scene(self.path)
        else:
            raise TypeError(f"Viewer() takes a Scene or the path of a scene file, not {type(scene_or_path).__name__}")
        self.session = Session(scene, mode=mode, specular=specular)
        width, height = size or scene.render.size
        budget.check(budget.Need("the notebook viewer", (int(width), int(height)), budget.WINDOW))
        super().__init__(css_width=f"{width}px", css_height=f"{height}px", **kwargs)
        self.size: tuple[int, int] = (int(width), int(height))
        """The frame's size in device pixels: the widget's, as its last resize event gave it."""
        self._css_height = float(height)
        self._loop: asyncio.AbstractEventLoop | None = None
        self._pictures: PictureMaker | None = PictureMaker(backend=backend, shader_dir=shader_dir, wake=self._wake)
        self._frame: np.ndarray | None = None
        self._pointer = Pointer()
        self._keys = action_for_key()
        self.dropped_events = 0
        """Browser events dropped because a field could not be used (`handle_event`)."""
        self.last_dropped = ""
        self.controls = Controls(self.session, self.changed)
        self.session.notices.echo = lambda notice, _: self.controls.say(notice.text, refused=notice.kind in TO_STDERR)
        self.box = ipywidgets.HBox([self, self.controls.widget])

    # -- events ---------------------------------------------------------------------------------

    def handle_event(self, event: dict[str, Any]) -> None:
        """One browser event (jupyter-rfb's renderview spec): resize, pointer, wheel or key_down.

        Every field is checked first (`events.checked_event`): an event that cannot be used is dropped and
        counted (`dropped_events`, the reason in `last_dropped`), and the widget goes on as before it."""
        try:
            event = checked_event(event)
        except BadEvent as exc:
            self.dropped_events += 1
            self.last_dropped = f"a browser event was dropped: {exc}"
            return
        kind = event["type"]
        if kind == "resize":
            self._resize(event["size"], event["css_height"])
        elif kind in POINTER_EVENTS:
            if self._pointer.apply(event, self.session, max(1, round(self._css_height))):
                self.changed(controls=False)
        elif kind == "key_down":
            self.press(event["key"], event["modifiers"])
        elif kind == "close":
            self._release()

    def _resize(self, size: tuple[int, int], css_height: float) -> None:
        """A new widget size, if the memory budget allows its frames (as `view` checks its window); a size over
        the budget keeps the last one and says why in the widget."""
        if size == self.size:
            self._css_height = css_height
            return
        try:
            budget.check(budget.Need("the notebook viewer", size, budget.WINDOW))
        except LabError as exc:
            self.controls.say(f"{exc} The viewer keeps {self.size[0]}x{self.size[1]}.", refused=True)
            return
        self.size, self._css_height = size, css_height
        self.changed(controls=False)

    def press(self, browser_key: str, modifiers: tuple[str, ...] = ()) -> None:
        """A key of the window's key table, named as the browser names it ('1', 'Tab', 'b', '['), with the
        modifiers held ('Control', 'Shift', ...)."""
        action = key_action(browser_key, modifiers, self._keys)
        if action is None:
            return
        if action in self.session.actions():
            if self.session.do(action):
                self.changed()
        elif action == "reload":
            self.reload()
        elif action == "flip_solution":
            self.flip_solution()
        elif action == "help":
            self.controls.say(help_text())
        else:
            self.controls.say(f"{browser_key!r} ({action}) needs the window (shading-lab view); "
                              "in a notebook use viewer.frame() or the snapshot.")

    def flip_solution(self) -> None:
        """X: draw the other program of the exercise (the student's folder composed again first, so an edit of
        the submission shows); a program that does not build keeps the last good picture, with its message."""
        if self.exercise is None:
            self.controls.say(NO_EXERCISE, refused=True)
            return
        if self._pictures is None:
            raise LabError("this viewer was closed; make a new Viewer to draw again.")
        try:
            self.exercise.refresh()
        except LabError as exc:
            self.controls.say(str(exc), refused=True)
        pictures = self._pictures
        flip_shown(self.exercise, self.session,
                   lambda folder: _said(self, pictures.switch_shaders(folder, programs_needed(self.session,
                                                                                             self.session.state))))
        self.changed()

    def reload(self) -> None:
        """R: read the scene file and its meshes again; the toggles, camera and edits stay where they still fit, and
        a file that does not load or draw leaves the last good scene."""
        if self.path is None:
            self.controls.say("this viewer was given a Scene, not a file: there is nothing to reload.")
            return
        try:
            _, note = self.session.reload_file(self.path)
        except LabError as exc:
            self.controls.say(f"{exc}\nkeeping the last good scene.", refused=True)
            return
        self.controls.say(note or "")
        self.changed()

    def changed(self, controls: bool = True) -> None:
        """The session changed: the frame is drawn again (on the next draw), the controls show the new state."""
        self._frame = None
        if controls:
            self.controls.sync()
        self.request_draw()

    # -- frames ---------------------------------------------------------------------------------

    def frame(self) -> np.ndarray:
        """The picture of the current state as uint8 (H, W, 3), drawn only when something changed."""
        if self._frame is None:
            if self._pictures is None:
                raise LabError("this viewer was closed; make a new Viewer to draw again.")
            self._frame = self._pictures.draw(self.session.shown(), self.session.state, self.size)
            if self.session.state.wireframe or self.session.state.normals:
                error = self._pictures.overlay_error
                if error:
                    self.controls.say(f"the overlays did not build, so W and N draw nothing:\n{error}", refused=True)
        return self._frame

    def _wake(self) -> None:
        """From the error view's worker thread: a reference map is ready, so draw again on the kernel's loop."""
        if self._loop is not None and not self._loop.is_closed():
            self._loop.call_soon_threadsafe(self._error_map_arrived)

    def _error_map_arrived(self) -> None:
        if self._pictures is not None and self._pictures.error_map_arrived():
            self.changed(controls=False)

    def get_frame(self) -> np.ndarray | None:
        """jupyter-rfb asks for the next frame; a scene or shader error keeps the last picture, with its message."""
        try:
            self._loop = asyncio.get_running_loop()
        except RuntimeError:
            self._loop = None
        try:
            return self.frame()
        except LabError as exc:
            self.controls.say(str(exc), refused=True)
            return None
        except MemoryError:
            self.controls.say(f"a {self.size[0]}x{self.size[1]} frame needs more memory than there is; keeping the last "
                              "picture (make the widget smaller).", refused=True)
            return None

    def snapshot(self, pixel_ratio: float | None = None):
        """The current frame as jupyter-rfb's snapshot (an IPython display object holding the array)."""
        snap = super().snapshot()
        snap.data = self.frame()
        return snap

    def snapshot_html(self) -> str:
        """The current frame as an HTML <img> (a lossless PNG): what a saved notebook shows without a kernel."""
        data = base64.b64encode(png_bytes(self.frame())).decode("ascii")
        name = html.escape(self.path.name if self.path else "scene")
        return (f"<div class='snapshot-shading-lab'><img src='data:image/png;base64,{data}' width='{self.size[0]}' "
                f"height='{self.size[1]}' alt='shading-lab viewer: {name} ({self.session.state.mode})'/></div>")

    def _repr_mimebundle_(self, **kwargs: Any):
        """Shown in a cell: the picture and its controls side by side, and the snapshot for saved notebooks."""
        bundle = self.box._repr_mimebundle_(**kwargs)
        data = bundle[0] if isinstance(bundle, tuple) else bundle
        if isinstance(data, dict):
            data["text/html"] = self.snapshot_html()
        return bundle

    # -- lifetime -------------------------------------------------------------------------------

    def _release(self) -> None:
        if self._pictures is not None:
            self._pictures.release()
            self._pictures = None
        if self.__dict__.get("exercise") is not None:
            self.exercise.close()

    def close(self, *args: Any, **kwargs: Any) -> None:
        """Close the widget and its controls and release the GL context."""
        if "controls" not in self.__dict__:
            if self.__dict__.get("exercise") is not None:
                self.exercise.close()
            return  # refused while it was made (a size over the memory budget): nothing was opened
        super().close(*args, **kwargs)
        self._release()
        self.controls.widget.close()
        self.box.close()


def _exercise(exercise: str | Path | None, submission: str | Path | None, shader_dir: Path) -> ExerciseView | None:
    if exercise is None:
        if submission is not None:
            raise LabError("Viewer(submission=...) needs exercise=EXERCISE_DIR (the exercise it is a submission for).")
        return None
    if Path(shader_dir) != SHADER_DIR:
        raise LabError("Viewer(exercise=..., shader_dir=...) cannot be combined: the exercise composes the shaders it "
                       "draws with (the student's and the solution's), so leave out shader_dir.")
    return ExerciseView(exercise, submission)


def _said(viewer: Viewer, error: LabError | None) -> bool:
    """A flip's compile error, told in the widget; True when the programs built."""
    if error is not None:
        shown = viewer.exercise.student_paths(error) if viewer.exercise is not None else error
        viewer.controls.say(f"{shown}\nkeeping the last good program.", refused=True)
    return error is None
