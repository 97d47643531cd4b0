"""One viewing session's state, shared by the glfw window and the notebook viewer: the scene file, the user's
edits to it, the toggles and the camera.

Every change goes through one of three doors: `do(action)` (a key of the table, by action name),
the camera moves (`orbit`, `pan`, `zoom`, `reset_camera`), and `set_value(key, value)` (a panel or widget
control, by the `--set` key path). `set_value` validates with the scene loader's own rules
(`Scene.with_values`), so a value the file could not hold cannot be set either, and a refused value leaves
the session as it was. Plain Python: no glfw, no GL, so every control's effect is tested without a display.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any, Callable

from .. import modes
from ..draw_list import check_drawable
from ..errors import SceneError
from ..meshes import clear_mesh_cache
from ..scene import SPECULAR_MODELS, TERMS, Camera, Scene, load_scene
from ..scene.edit import parse_path, show_path, to_data
from ..truth import SURFACES
from . import camera as moves
from .notices import Notices
from .state import ViewState, merge_reload, transitions, view_scene

ORIGIN = "the viewer's controls"
"""Where a refused value came from, in the loader's message."""


class Session:
    """The scene as the user is looking at it: `edited` is the file's scene with the user's edits (its camera
    the one the mouse moved), `state` the key toggles; `shown()` is what is drawn."""

    def __init__(self, file_scene: Scene, *, mode: str | None = None, specular: str | None = None):
        self.file_scene = file_scene
        self.edited = file_scene
        self.edits: dict[str, Any] = {}
        state = ViewState.of(file_scene)
        self.state = replace(state, mode=mode or state.mode, specular=specular or state.specular)
        self._transitions: dict[str, Callable[[ViewState], ViewState]] = transitions()
        self.notices = Notices()

    def notify(self, text: str, kind: str = "info", detail: str | None = None, pin: str | None = None) -> None:
        """Tell the user something: `text` one line, drawn over the scene for a few seconds (with `pin`, until
        `notices.unpin(pin)`), `detail` (default `text`) printed; `kind` one of `notices.KINDS` (info, saved,
        refused, error). Every message of the window (reloads, shader and scene errors, saves and their failures,
        refused values, notes) goes through here."""
        self.notices.add(text, kind, detail, pin)

    # -- what is shown --------------------------------------------------------------------------

    @property
    def camera(self) -> Camera:
        return self.edited.camera

    def shown(self, state: ViewState | None = None) -> Scene:
        """The scene as drawn: the edits, the state's mode, variant, terms, p and lights, the camera."""
        return view_scene(self.edited, state or self.state, self.edited.camera)

    def saved(self) -> Scene:
        """The scene a file should hold to draw what is shown (p scaled, the toggles as settings): with a light
        shown alone (L) that light only, so the file draws the picture on screen (`saved_note` says so)."""
        return self.shown()

    def saved_note(self) -> str | None:
        """What a saved file leaves out of the session's scene, in words; None when it holds every light."""
        s = self.state
        if s.light is None or s.light_count <= 1:
            return None
        return (f"light {s.light + 1} of {s.light_count} was shown alone (L), so the file holds that light only, "
                "as the picture does; press L until all lights are shown to save every light")

    # -- the key table --------------------------------------------------------------------------

    def actions(self) -> tuple[str, ...]:
        """The action names `do` knows: those of the key table that change the state or the camera."""
        return (*self._transitions, "reset_camera")

    def do(self, action: str) -> bool:
        """Run a key-table action by name; True when the state or the camera changed (a redraw is due)."""
        if action == "reset_camera":
            before = self.camera
            self.reset_camera()
            return self.camera != before
        if action not in self._transitions:
            raise KeyError(f"no such action {action!r}; known: {', '.join(self._transitions)}")
        before = self.state
        self.state = self._transitions[action](self.state)
        if action == "cycle_error" and self.state.error == "truth":
            self._skip_truth()
        return self.state != before

    def _skip_truth(self) -> None:
        """E on a scene with an object that has no exact surface: the error view starts at the next target it can
        show, with a one-line note; not the mode itself (Phong against Phong is a map of zeros)."""
        missing = next((o for o in self.edited.objects if o.primitive not in SURFACES), None)
        if missing is None:
            return
        self.state = self._transitions["cycle_error"](self.state)
        if self.state.error == self.state.mode:
            self.state = self._transitions["cycle_error"](self.state)
        what = missing.name or (Path(missing.mesh).name if missing.mesh else missing.primitive)
        self.notify(f"E: {what} has no exact surface, so the error view starts against {self.state.error} "
                    "(E again for the next target)", "info")

    def set_view(self, **changes: Any) -> None:
        """Set toggles directly (a menu, not a key): mode, specular, terms, light; unknown values are refused."""
        if "mode" in changes and changes["mode"] not in modes.names():
            raise SceneError(f"{ORIGIN}: mode {changes['mode']!r} is not one of {', '.join(modes.names())}.")
        if "specular" in changes and changes["specular"] not in SPECULAR_MODELS:
            raise SceneError(f"{ORIGIN}: specular {changes['specular']!r} is not one of {', '.join(SPECULAR_MODELS)}.")
        if "terms" in changes:
            unknown = set(changes["terms"]) - set(TERMS)
            if unknown:
                raise SceneError(f"{ORIGIN}: terms {sorted(unknown)} are not among {', '.join(TERMS)}.")
            changes["terms"] = tuple(t for t in TERMS if t in set(changes["terms"]))
        light = changes.get("light")
        if light is not None and not 0 <= light < len(self.edited.lights):
            raise SceneError(f"{ORIGIN}: light {light} does not exist; the scene has {len(self.edited.lights)}.")
        allowed = {"mode", "specular", "terms", "light", "p_steps", "wireframe", "normals", "compare"}
        extra = set(changes) - allowed
        if extra:
            raise TypeError(f"set_view() takes {', '.join(sorted(allowed))}, not {', '.join(sorted(extra))}")
        self.state = replace(self.state, **changes)

    # -- the camera -----------------------------------------------------------------------------

    def _move(self, camera: Camera) -> None:
        self.edited = replace(self.edited, camera=camera)

    def orbit(self, dx: float, dy: float) -> None:
        self._move(moves.orbit(self.camera, dx, dy))

    def pan(self, dx: float, dy: float, height_px: int) -> None:
        self._move(moves.pan(self.camera, dx, dy, height_px))

    def zoom(self, steps: float) -> None:
        self._move(moves.zoom(self.camera, steps))

    def reset_camera(self) -> None:
        """Back to the file's camera."""
        self._move(self.file_scene.camera)

    # -- edits ----------------------------------------------------------------------------------

    def value(self, key: str) -> Any:
        """The current value at a `--set` key path, as TOML-shaped data (lists, not tuples)."""
        node: Any = to_data(self.edited)
        for part in parse_path(key, ORIGIN):
            node = node[part]
        return node

    def set_value(self, key: str, value: Any) -> None:
        """Change one value by key path (`objects[0].material.shininess`, `lights[1].position`, `lights`,
        `camera.fov_y`, ...), validated by the loader; a refused value raises SceneError and changes nothing."""
        canonical = show_path(parse_path(key, ORIGIN))
        edited = self.edited.with_values({canonical: value}, origin=ORIGIN)
        self.edited = edited
        self.edits = {k: v for k, v in self.edits.items() if not _under(k, canonical)}
        self.edits[canonical] = value
        self._lights_changed()

    def _lights_changed(self) -> None:
        count = len(self.edited.lights)
        light = self.state.light if self.state.light is not None and self.state.light < count else None
        self.state = replace(self.state, light_count=count, light=light)

    def add_light(self, light: dict) -> None:
        """Append a light given as its TOML table (`{"type": "point", "position": [...], ...}`)."""
        self.set_value("lights", [*self.value("lights"), light])

    def duplicate_light(self, index: int) -> None:
        lights = self.value("lights")
        self.set_value("lights", [*lights[:index + 1], dict(lights[index]), *lights[index + 1:]])

    def remove_light(self, index: int) -> None:
        lights = self.value("lights")
        self.set_value("lights", lights[:index] + lights[index + 1:])

    # -- the file changed -----------------------------------------------------------------------

    def reload_file(self, path: Path, load: Callable[[Path], Scene] = load_scene,
                    fresh_meshes: bool = True) -> tuple[Scene, str | None]:
        """R (window and notebook): read the scene file again and take it (`reload`); with `fresh_meshes` its
        meshes are read again too. A file that does not load, or loads but cannot be drawn (a broken mesh, too
        many triangles), raises LabError and leaves the session as it was. Returns the new file scene and
        `reload`'s message."""
        if fresh_meshes:
            clear_mesh_cache()
        new = load(path)
        check_drawable(new)
        return new, self.reload(new)

    def reload(self, new: Scene) -> str | None:
        """Take a changed file: settings the file changed win, the user's toggles and camera stay, the edits are
        applied again. Returns a message when the edits no longer fit the file (they are then dropped)."""
        camera = new.camera if new.camera != self.file_scene.camera else self.camera
        state = merge_reload(self.state, self.file_scene, new)
        message = None
        try:
            edited = new.with_values(self.edits, origin=ORIGIN) if self.edits else new
        except SceneError as exc:
            edited, message = new, f"the viewer's edits were dropped: {exc}"
            self.edits = {}
        self.file_scene, self.edited, self.state = new, replace(edited, camera=camera), state
        self._lights_changed()
        return message


def _under(key: str, prefix: str) -> bool:
    """Whether `key` is `prefix` or lies inside it (`lights[0].color` under `lights`)."""
    return key == prefix or key.startswith(prefix + ".") or key.startswith(prefix + "[")
