"""The interactive window: a glfw OpenGL 3.3 core window drawing with the same `Renderer` as `render`.

Frames are drawn when something changed (a key, the mouse, a resize, a file), so an idle window costs
nothing; the title's fps is 1 / (median time of the last frames), the rate the window sustains while
drawing. Live editing: every `POLL_SECONDS` the shader folder, the scene and its meshes are checked; a
change rebuilds into a fresh renderer (or scene) that replaces the running one only if it builds, so an
error keeps the last good picture while its message (mapped to file:line) is printed.
"""

from __future__ import annotations

import statistics
import sys
import time
from collections import deque
from dataclasses import replace
from functools import partial
from pathlib import Path
from typing import Callable

import moderngl
import numpy as np

from .. import modes
from ..errors import ContextError, LabError, ShaderError
from ..features import Features, features_of
from ..frame import prepare
from ..geometry import clear_mesh_cache
from ..gpu.renderer import Renderer
from ..scene import Scene, load_scene
from . import camera as orbit_camera
from .error_layer import ErrorLayer
from .keys import REPEATING, action_for_key, bindings, help_text
from .overlay import Overlay
from .panels import compare_title, panels
from .screenshot import save_screenshot
from .state import ViewState, merge_reload, shininess_values, transitions, view_scene
from .watch import POLL_SECONDS, Watcher

try:
    import glfw
except ImportError as exc:  # the Python package is a dependency, but its shared library may be missing
    raise ContextError(f"the glfw library could not be loaded ({exc}); install it with 'pip install glfw'. "
                       "To render without a window use 'shading-lab render SCENE -o out.png'.") from None

TITLE_EVERY_SECONDS = 0.5
NO_DISPLAY_HINT = ("To render without a window use 'shading-lab render SCENE -o out.png' "
                   "(headless, EGL or OSMesa), or run the window under a virtual display such as "
                   "'xvfb-run shading-lab view SCENE'.")


def say(text: str, err: bool = False) -> None:
    print(text, file=sys.stderr if err else sys.stdout, flush=True)


def open_window(size: tuple[int, int], title: str, visible: bool = True):
    """A glfw window with a current OpenGL 3.3 core context: no MSAA, no sRGB, 8-bit RGB, 24-bit depth."""
    messages: list[str] = []
    glfw.set_error_callback(lambda code, text: messages.append(
        text.decode(errors="replace") if isinstance(text, bytes) else str(text)))
    if not glfw.init():
        detail = "; ".join(messages) or "no display could be opened"
        raise ContextError(f"shading-lab view needs a display, but the window system could not be started "
                           f"({detail}). {NO_DISPLAY_HINT}")
    hints = {
        glfw.CONTEXT_VERSION_MAJOR: 3, glfw.CONTEXT_VERSION_MINOR: 3,
        glfw.OPENGL_PROFILE: glfw.OPENGL_CORE_PROFILE, glfw.OPENGL_FORWARD_COMPAT: True,
        glfw.SAMPLES: 0, glfw.SRGB_CAPABLE: False, glfw.DOUBLEBUFFER: True,
        glfw.RED_BITS: 8, glfw.GREEN_BITS: 8, glfw.BLUE_BITS: 8, glfw.DEPTH_BITS: 24,
        glfw.VISIBLE: visible,
    }
    for hint, value in hints.items():
        glfw.window_hint(hint, value)
    window = glfw.create_window(size[0], size[1], title, None, None)
    if not window:
        detail = "; ".join(messages) or "unknown reason"
        glfw.terminate()
        raise ContextError(f"no OpenGL 3.3 core window could be opened ({detail}). {NO_DISPLAY_HINT}")
    glfw.make_context_current(window)
    return window


class View:
    """One window showing one scene file; `run()` loops until Esc/Q or the window is closed."""

    def __init__(self, scene_path: Path, *, mode: str | None = None, specular: str | None = None,
                 size: tuple[int, int] | None = None, shader_dir: Path, out_dir: Path | None = None,
                 vsync: bool = True, visible: bool = True, loader: Callable[[Path], Scene] = load_scene):
        self.scene_path = Path(scene_path)
        self.load = loader
        self.shader_dir = shader_dir
        self.out_dir = out_dir or Path.cwd()
        self.size_override = size
        self.file_scene = self.load(self.scene_path)
        state = ViewState.of(self.file_scene)
        self.state = replace(state, mode=mode or state.mode, specular=specular or state.specular)
        self.camera = self.file_scene.camera
        prepare(self.shown_scene(), size=(1, 1))
        self.window = open_window(size or self.file_scene.render.size, "shading-lab", visible=visible)
        glfw.swap_interval(1 if vsync else 0)
        self.ctx = moderngl.create_context(require=330)
        self.renderer = Renderer(ctx=self.ctx, shader_dir=shader_dir)
        self.overlay: Overlay | None = None
        self.error_layer = ErrorLayer(self.ctx, glfw.post_empty_event)
        self.watcher = Watcher(shader_dir, self.scene_path)
        self.watcher.track_scene(self.file_scene)
        self._good: ViewState | None = None
        self._last_error = ""
        self._dirty = True
        self._shot_requested = False
        self._frame_times: deque[float] = deque(maxlen=30)
        self._fps = 0.0
        self._title = ""
        self._title_at = 0.0
        self._drag: tuple[int, float, float] | None = None
        self._cursor: tuple[float, float] = glfw.get_cursor_pos(self.window)
        self.triangles = 0
        self._fallback = False
        self._build_overlay()
        self._actions = self._action_table()
        self._keys = {getattr(glfw, f"KEY_{name}"): action for name, action in action_for_key().items()}
        self._install_callbacks()

    # -- actions --------------------------------------------------------------------------------

    def _action_table(self) -> dict[str, Callable[[], None]]:
        actions: dict[str, Callable[[], None]] = {name: partial(self._transition, t)
                                                  for name, t in transitions().items()}
        actions.update(reload=self.reload, screenshot=self.request_screenshot, help=self.print_help, quit=self.quit)
        missing = [b.action for b in bindings() if b.action not in actions]
        if missing:
            raise RuntimeError(f"key table names actions that do not exist: {missing}")
        return actions

    def _transition(self, step: Callable[[ViewState], ViewState]) -> None:
        self.state = step(self.state)
        self._dirty = True

    def do(self, action: str) -> None:
        """Run a bound action by name (what a key press does)."""
        self._actions[action]()

    def reload(self) -> None:
        """R: read the scene, its meshes and the shaders again, changed or not."""
        clear_mesh_cache()
        self._reload_scene()
        self._reload_shaders()

    def request_screenshot(self) -> None:
        self._shot_requested = True
        self._dirty = True

    def print_help(self) -> None:
        say("shading-lab view: keys and mouse\n" + help_text())

    def quit(self) -> None:
        glfw.set_window_should_close(self.window, True)

    # -- glfw callbacks -------------------------------------------------------------------------

    def _install_callbacks(self) -> None:
        glfw.set_key_callback(self.window, self._on_key)
        glfw.set_framebuffer_size_callback(self.window, lambda *_: self._mark_dirty())
        glfw.set_window_refresh_callback(self.window, lambda *_: self._mark_dirty())
        glfw.set_mouse_button_callback(self.window, self._on_button)
        glfw.set_cursor_pos_callback(self.window, self._on_cursor)
        glfw.set_scroll_callback(self.window, self._on_scroll)

    def _mark_dirty(self) -> None:
        self._dirty = True

    def _on_key(self, window, key: int, scancode: int, action: int, mods: int) -> None:
        name = self._keys.get(key)
        if name is None:
            return
        if action == glfw.PRESS or (action == glfw.REPEAT and name in REPEATING):
            self.do(name)

    def _on_button(self, window, button: int, action: int, mods: int) -> None:
        """A drag starts where the last motion event put the cursor (a live query may be later than the press)."""
        if action == glfw.PRESS and button in (glfw.MOUSE_BUTTON_LEFT, glfw.MOUSE_BUTTON_RIGHT):
            self._drag = (button, *self._cursor)
        elif action == glfw.RELEASE and self._drag is not None and self._drag[0] == button:
            self._drag = None

    def _on_cursor(self, window, x: float, y: float) -> None:
        self._cursor = (x, y)
        if self._drag is None:
            return
        button, x0, y0 = self._drag
        dx, dy = x - x0, y - y0
        if button == glfw.MOUSE_BUTTON_LEFT:
            self.camera = orbit_camera.orbit(self.camera, dx, dy)
        else:
            height = glfw.get_window_size(window)[1]
            self.camera = orbit_camera.pan(self.camera, dx, dy, height)
        self._drag = (button, x, y)
        self._dirty = True

    def _on_scroll(self, window, xoffset: float, yoffset: float) -> None:
        self.camera = orbit_camera.zoom(self.camera, yoffset)
        self._dirty = True

    # -- live editing ---------------------------------------------------------------------------

    def _report(self, exc: LabError, keeping: str) -> None:
        from ..cli import format_error

        text = format_error(exc)
        if text != self._last_error:
            say(f"{text}\nshading-lab: view: keeping {keeping}; it reloads when the file is fixed.", err=True)
            self._last_error = text

    def shown_scene(self, state: ViewState | None = None) -> Scene:
        return view_scene(self.file_scene, state or self.state, self.camera)

    def _reload_scene(self) -> None:
        try:
            new = self.load(self.scene_path)
            state = merge_reload(self.state, self.file_scene, new)
            cam = new.camera if new.camera != self.file_scene.camera else self.camera
            prepare(view_scene(new, state, cam), size=(1, 1))
        except LabError as exc:
            self._report(exc, "the last good scene")
            return
        old, self.file_scene, self.state, self.camera = self.file_scene, new, state, cam
        self.watcher.track_scene(new)
        if self.size_override is None and new.render.size != old.render.size:
            glfw.set_window_size(self.window, *new.render.size)
        self._last_error = ""
        self._dirty = True
        say(f"shading-lab: view: reloaded {self.scene_path}")

    def _programs_needed(self, state: ViewState) -> list[tuple[str, Features]]:
        """(mode, features) of every program a state draws with, as `Renderer.program` takes them."""
        features = features_of(self.shown_scene(state))
        return [(m, features) for m in (modes.names() if state.compare else (state.mode,))]

    def _reload_shaders(self) -> None:
        fresh = Renderer(ctx=self.ctx, shader_dir=self.shader_dir)
        try:
            for mode, features in self._programs_needed(self.state):
                fresh.program(mode, features)
        except ShaderError as exc:
            fresh.release()
            self._report(exc, "the last good program")
            self.renderer.forget_failures()
        else:
            self.renderer.release()
            self.renderer = fresh
            self._last_error = ""
            say(f"shading-lab: view: reloaded shaders from {self.shader_dir}")
        self._build_overlay()
        self._dirty = True

    def _build_overlay(self) -> None:
        try:
            fresh = Overlay(self.ctx, self.shader_dir)
        except ShaderError as exc:
            self._report(exc, "the last good overlay programs" if self.overlay else "the window without overlays")
            return
        if self.overlay is not None:
            self.overlay.release()
        self.overlay = fresh

    def poll_files(self) -> None:
        changes = self.watcher.poll()
        if changes.meshes:
            clear_mesh_cache()
        if changes.scene or changes.meshes:
            self._reload_scene()
        if changes.shaders:
            self._reload_shaders()

    # -- drawing --------------------------------------------------------------------------------

    def _build(self, state: ViewState) -> bool:
        """Build every program the state needs before drawing any. A failure is remembered by the renderer
        (answered without compiling again) and reported once (`_report` skips the message last printed)."""
        for mode, features in self._programs_needed(state):
            try:
                self.renderer.program(mode, features)
            except ShaderError as exc:
                self._report(exc, "the last good program")
                return False
        return True

    def _draw_state(self, state: ViewState, size: tuple[int, int]) -> None:
        scene = self.shown_scene(state)
        if state.error is not None:
            self.error_layer.draw(self.renderer, scene, state.error, panels(size, state.compare, state.mode),
                                  self.ctx.screen, size)
            return
        gamma = scene.render.gamma if self.overlay is not None else None
        target = self.overlay.radiance_target(size) if gamma is not None else self.ctx.screen
        if state.compare:
            target.use()
            target.viewport = (0, 0, *size)
            target.clear(*scene.render.background, 1.0, depth=1.0)
        for mode, viewport in panels(size, state.compare, state.mode):
            frame = prepare(scene, mode=mode, size=viewport[2:])
            self.triangles = sum(item.mesh.triangle_count for item in frame.items)
            self.renderer.draw(frame, fbo=target, viewport=viewport)
            if self.overlay is not None and (state.wireframe or state.normals):
                self.overlay.draw(frame, target, viewport, state.wireframe, state.normals)
        if gamma is not None:
            self.overlay.present_gamma(self.ctx.screen, gamma)

    def draw(self) -> None:
        """Draw the current state (or, if its programs do not build, the last good one) and show it."""
        size = glfw.get_framebuffer_size(self.window)
        if size[0] <= 0 or size[1] <= 0:
            return
        start = time.perf_counter()
        try:
            self._fallback = not self._build(self.state)
            if not self._fallback:
                self._draw_state(self.state, size)
                self._good = self.state
            elif self._good is not None:
                self._draw_state(self._good, size)
            else:
                self.ctx.screen.use()
                self.ctx.screen.viewport = (0, 0, *size)
                self.ctx.screen.clear(*self.file_scene.render.background, 1.0)
        except LabError as exc:
            # A mesh file broken after the scene loaded (its cache was cleared to re-read it): the last
            # picture stays on screen, unswapped, until the file is fixed and the watcher reloads it.
            self._report(exc, "the last picture")
            self._shot_requested = False
            return
        if self._shot_requested:
            self._shot_requested = False
            self._save_screenshot(size)
        glfw.swap_buffers(self.window)
        self._frame_times.append(time.perf_counter() - start)

    def read_screen(self, size: tuple[int, int]) -> np.ndarray:
        """The back buffer as uint8 (H, W, 3), row 0 at the top: what the next swap shows."""
        data = self.ctx.screen.read(viewport=(0, 0, *size), components=3, alignment=1)
        return np.frombuffer(data, np.uint8).reshape(size[1], size[0], 3)[::-1]

    def _save_screenshot(self, size: tuple[int, int]) -> None:
        try:
            path = save_screenshot(self.out_dir, self.read_screen(size))
        except OSError as exc:
            say(f"shading-lab: view: the screenshot could not be saved in {self.out_dir} ({exc.strerror}).", err=True)
            return
        except LabError as exc:
            self._report(exc, "the window open; no screenshot was saved")
            return
        say(f"shading-lab: view: saved {path} ({size[0]}x{size[1]})")

    # -- title and loop -------------------------------------------------------------------------

    def title(self) -> str:
        """Mode, specular variant, p, triangles and fps, plus whatever toggles are not at their default."""
        s = self.state
        scene = self.shown_scene()
        p = shininess_values(scene)
        p_text = f"{p[0]:g}" if len(p) == 1 else (f"{p[0]:g}..{p[-1]:g}" if p else "-")
        parts = ["shading-lab", self.scene_path.name, compare_title() if s.compare else s.mode,
                 f"specular {s.specular}", f"p {p_text}", f"{self.triangles} triangles", f"{self._fps:.0f} fps"]
        if s.terms != ("ambient", "diffuse", "specular"):
            parts.append("terms " + ("+".join(s.terms) or "none"))
        if s.light is not None:
            parts.append(f"light {s.light + 1}/{s.light_count} ({self.file_scene.lights[s.light].type})")
        parts += [name for name, on in (("wireframe", s.wireframe), ("normals", s.normals)) if on]
        if s.error is not None:
            parts.append(" | ".join(self.error_layer.last_text) or f"error vs {s.error}")
        if self._fallback:
            parts.append("shader error: showing the last good program" if self._good else "shader error")
        return " · ".join(parts)

    def _update_title(self) -> None:
        now = time.monotonic()
        if now - self._title_at >= TITLE_EVERY_SECONDS and self._frame_times:
            self._fps = 1.0 / max(1e-9, statistics.median(self._frame_times))
            self._title_at = now
        text = self.title()
        if text != self._title:
            glfw.set_window_title(self.window, text)
            self._title = text

    def step(self, wait: float) -> None:
        """One turn of the loop: files, drawing, title, then events (waiting up to `wait` s when idle)."""
        self._dirty |= self.error_layer.poll()
        if self._dirty:
            self._dirty = False
            self.draw()
        self._update_title()
        if self._dirty or wait <= 0:
            glfw.poll_events()
        else:
            glfw.wait_events_timeout(wait)

    def run(self) -> int:
        next_poll = time.monotonic() + POLL_SECONDS
        while not glfw.window_should_close(self.window):
            if time.monotonic() >= next_poll:
                self.poll_files()
                next_poll = time.monotonic() + POLL_SECONDS
            self.step(max(0.0, next_poll - time.monotonic()))
        return 0

    def close(self) -> None:
        self.error_layer.release()
        self.renderer.release()
        if self.overlay is not None:
            self.overlay.release()
        glfw.destroy_window(self.window)
        glfw.terminate()
