"""The interactive window: a glfw OpenGL 3.3 core window drawing with the same `Renderer` as `render`, and (with
imgui-bundle) a Dear ImGui control panel, HUD line, comparison labels and light markers over it.

One `Session` holds what is shown (the scene file, the edits, the toggles, the camera); keys, mouse and the
panel's controls all change it. Frames are drawn when something changed (a key, the mouse, a resize, a
file, ImGui still taking queued input), so an idle window costs nothing; the title's fps is 1 / (median
time of the last frames), the rate the window sustains while drawing. Live editing is `reloading.py`, drawing `draw.py`.
"""

from __future__ import annotations

import statistics
import time
from collections import deque
from dataclasses import replace
from functools import partial
from pathlib import Path
from typing import Callable

import moderngl
import numpy as np

from .. import modes
from ..errors import LabError, ShaderError
from ..features import features_of
from ..draw_list import check_drawable, same_but_camera, with_camera
from .. import budget
from ..gpu.renderer import Renderer
from ..gpu.target import RenderTarget, TargetSlot, read_back
from ..scene import Scene, load_scene
from .glfw_window import KEPT_FRAMES, glfw, keeps_back_buffer, open_window, say
from .light_drag import drag_light
from .canvas import ScreenCanvas
from .damage import KeptDamage
from .draw import Drawers, draw_view, objects_box
from .exercise_view import ExerciseView, StudentReporter, flip_shown
from .hud import EDGE_INSET, Marker, framebuffer_scale, marker_at, quadrant_labels, status_parts
from .keys import REPEATING, action_for_key, bindings, help_text, split_key
from .layout import area_markers, panel_left
from .notices import TO_STDERR, terminal_text
from .panels import Viewport, free_area, panels
from .reloading import Reloader, Reporter
from .saving import Saver
from .session import Session
from .state import ViewState
from .watch import POLL_SECONDS

TITLE_EVERY_SECONDS = 0.5
GRAB_RADIUS = 8.0
"""A left press this close to a light marker (window units) drags the light instead of orbiting."""


class View:
    """One window showing one scene file; `run()` loops until Esc/Q or the window is closed. `panel`: start
    with the control panel and HUD shown (when imgui-bundle is installed; G and I toggle them).

    Its parts, each given what it uses: the `session` (what is shown), the `canvas` (the window's screen), the
    `drawers` (what draws on the window's context, through `draw_view`), the `gui` (ImGui), the `reloader`
    (live editing) and the `saver` (Ctrl+S and P), with one `reporter` printing their errors once."""

    def __init__(self, scene_path: Path, *, mode: str | None = None, specular: str | None = None,
                 size: tuple[int, int] | None = None, shader_dir: Path, out_dir: Path | None = None,
                 vsync: bool = True, visible: bool = True, loader: Callable[[Path], Scene] = load_scene,
                 panel: bool = True, ui_scale: float | None = None, exercise: ExerciseView | None = None):
        self.scene_path = Path(scene_path)
        self.exercise = exercise
        """With --exercise: the student's and the solution's folders (X flips; `shader_dir` is the student's)."""
        self.shader_dir = shader_dir
        self.session = Session(loader(self.scene_path), mode=mode, specular=specular)
        self.session.notices.echo = lambda notice, detail: say(terminal_text(notice, detail),
                                                               err=notice.kind in TO_STDERR)
        check_drawable(self.session.shown())
        window_size = size or self.session.file_scene.render.size
        budget.check(budget.Need("view", window_size, budget.WINDOW))
        self.window = open_window(window_size, "shading-lab", visible=visible)
        glfw.swap_interval(1 if vsync else 0)
        self.ctx = moderngl.create_context(require=330)
        self.canvas = ScreenCanvas(self.ctx, lambda: self.framebuffer_size(), lambda: glfw.swap_buffers(self.window))
        self.canvas.keeps_pixels = keeps_back_buffer(self.ctx.info["GL_RENDERER"])
        self.drawers = Drawers(Renderer(ctx=self.ctx, shader_dir=shader_dir), shader_dir, glfw.post_empty_event)
        self.reporter = Reporter(self.session) if exercise is None else StudentReporter(self.session, exercise)
        resize = None if size is not None else (lambda s: glfw.set_window_size(self.window, *s))
        self.reloader = Reloader(self.session, self.drawers, self.scene_path, loader, self.reporter,
                                 self._scene_changed, resize)
        self.saver = Saver(self.session, self.scene_path, out_dir or Path.cwd(), self.reporter,
                           lambda: status_parts(self.session, self.triangles, self._fps, long=True))
        self._scene = TargetSlot(self.ctx)
        """The scene's kept picture (`scene_picture`): a frame whose scene did not change (an ImGui hover) copies
        it instead of drawing the scene again."""
        self._sizes: tuple[tuple[int, int], tuple[int, int]] | None = None
        self._shown_key: tuple | None = None
        """What the screen's scene shows (`_scene_key`): a frame with the same key only ImGui changed."""
        self._kept_key: tuple | None = None
        """What the kept picture (`scene_picture`) shows."""
        self._shown_for: tuple | None = None
        self._features_for: tuple | None = None
        self._stale = True
        self._area: Viewport = (0, 0, 1, 1)
        self._good: ViewState | None = None
        self._dirty = True
        self._shot_requested = False
        self._frame_times: deque[float] = deque(maxlen=30)
        self._fps = 0.0
        self._title = ""
        self._title_at = 0.0
        self._drag: tuple[int, float, float] | None = None
        self._cursor: tuple[float, float] = glfw.get_cursor_pos(self.window)
        self.triangles = 0
        self._hud_inputs: tuple = ()
        self._fallback = False
        self._outside_kept = False
        """Whether the last scene drawn left the screen outside its area as it was (`_draw_scene`)."""
        self.damage = KeptDamage()
        """Of such frames, what the last one drew over the background, so the next clears and draws only that."""
        self._foreground_kept = False
        """Whether the last scene drawn left the ImGui foreground (HUD, labels, markers, notices) as it was."""
        self._panel_shown: tuple = (None, 0)
        """What the last frame left on the screen of the panel, ((size, layer version), frames in a row), or (None,
        0): a frame may leave it there once `KEPT_FRAMES` frames did (`_panel_held`)."""
        self._markers: list[Marker] = []
        self._light_drag: int | None = None
        self._marker_height = 1.0
        self.gui = self._open_gui(panel, ui_scale)
        self.reloader.build_overlays()
        self._actions = self._action_table()
        self._keys = {}
        for name, action in action_for_key().items():
            key, ctrl = split_key(name)
            self._keys[(getattr(glfw, f"KEY_{key}"), ctrl)] = action
        self._install_callbacks()

    @property
    def screen(self) -> moderngl.Framebuffer:
        """Where frames are shown: the window's default framebuffer (a test may put a larger offscreen one here,
        with `framebuffer_size` and `window_size` to match, to be a HiDPI window)."""
        return self.canvas.screen

    @screen.setter
    def screen(self, fbo: moderngl.Framebuffer) -> None:
        self.canvas.screen = fbo

    @property
    def renderer(self) -> Renderer:
        return self.drawers.renderer

    @property
    def error_layer(self):
        return self.drawers.errors

    def _scene_changed(self) -> None:
        self._stale = True
        self._dirty = True

    def _open_gui(self, shown: bool, ui_scale: float | None):
        from .gui import MISSING_HINT, imgui_available

        if not imgui_available():
            say(MISSING_HINT, err=True)
            return None
        from .gui import Gui

        gui = Gui(self.ctx, ui_scale, glfw.get_window_content_scale(self.window)[1], self.drawers.resources.programs)
        gui.panel = gui.hud = shown
        return gui

    @property
    def state(self) -> ViewState:
        return self.session.state

    # -- actions --------------------------------------------------------------------------------

    def _action_table(self) -> dict[str, Callable[[], None]]:
        actions: dict[str, Callable[[], None]] = {name: partial(self._transition, name)
                                                  for name in self.session.actions()}
        actions.update(reload=self.reloader.reload, screenshot=self.request_screenshot, help=self.print_help,
                       quit=self.quit, save_scene=self.save_scene, toggle_panel=partial(self._toggle_gui, "panel"),
                       toggle_hud=partial(self._toggle_gui, "hud"), toggle_markers=partial(self._toggle_gui, "markers"),
                       ui_larger=partial(self._scale_gui, 1), ui_smaller=partial(self._scale_gui, -1),
                       flip_solution=self.flip_solution)
        missing = [b.action for b in bindings() if b.action not in actions]
        if missing:
            raise RuntimeError(f"key table names actions that do not exist: {missing}")
        return actions

    def _transition(self, action: str) -> None:
        if self.session.do(action):
            self._dirty = True

    def _toggle_gui(self, part: str) -> None:
        if self.gui is None:
            say("shading-lab: view: " + MISSING_GUI, err=True)
            return
        setattr(self.gui, part, not getattr(self.gui, part))
        self._dirty = True

    def _scale_gui(self, steps: int) -> None:
        if self.gui is None:
            say("shading-lab: view: " + MISSING_GUI, err=True)
            return
        self.gui.step_scale(steps)
        self._dirty = True

    def do(self, action: str) -> None:
        """Run a bound action by name (what a key press does)."""
        self._actions[action]()

    def request_screenshot(self) -> None:
        self._shot_requested = True
        self._dirty = True

    def save_scene(self) -> None:
        """Ctrl+S: the shown state at the size of the scene's area (the picture on screen)."""
        self.saver.save_scene(self._area[2:])

    def flip_solution(self) -> None:
        if flip_shown(self.exercise, self.session, self.reloader.switch_shaders):
            self._dirty = True

    def poll_files(self) -> None:
        if self.exercise is not None:
            try:
                self.exercise.refresh()
            except LabError as exc:
                self.reporter.report(exc, "the last composed program")
        self.reloader.poll_files()

    def print_help(self) -> None:
        say("shading-lab view: keys and mouse\n" + help_text())

    def quit(self) -> None:
        glfw.set_window_should_close(self.window, True)

    def framebuffer_size(self) -> tuple[int, int]:
        """The framebuffer's size in pixels: what is drawn, projected and saved (as glfw's resize callbacks last
        said: asking the X server is a round trip, a few milliseconds a frame on a busy machine)."""
        if self._sizes is None:
            self._sizes = (tuple(glfw.get_framebuffer_size(self.window)), tuple(glfw.get_window_size(self.window)))
        return self._sizes[0]

    def window_size(self) -> tuple[int, int]:
        """The window's size in its units (those of mouse positions), smaller than the framebuffer at a HiDPI
        content scale."""
        self.framebuffer_size()
        return self._sizes[1]

    def _resized(self, *_: object) -> None:
        self._sizes = None
        self._dirty = True

    # -- glfw callbacks -------------------------------------------------------------------------

    def _install_callbacks(self) -> None:
        glfw.set_key_callback(self.window, self._on_key)
        glfw.set_char_callback(self.window, self._on_char)
        glfw.set_framebuffer_size_callback(self.window, self._resized)
        glfw.set_window_size_callback(self.window, self._resized)
        glfw.set_window_refresh_callback(self.window, lambda *_: self._mark_dirty())
        glfw.set_mouse_button_callback(self.window, self._on_button)
        glfw.set_cursor_pos_callback(self.window, self._on_cursor)
        glfw.set_scroll_callback(self.window, self._on_scroll)

    def _mark_dirty(self) -> None:
        self._dirty = True

    def _on_key(self, window, key: int, scancode: int, action: int, mods: int) -> None:
        if self.gui is not None:
            self.gui.key(key, action)
            self._dirty = True
            if self.gui.wants_keyboard():
                return
        name = self._keys.get((key, bool(mods & glfw.MOD_CONTROL)))
        if name is None:
            return
        if action == glfw.PRESS or (action == glfw.REPEAT and name in REPEATING):
            self.do(name)

    def _on_char(self, window, codepoint: int) -> None:
        if self.gui is not None:
            self.gui.char(codepoint)
            self._dirty = True

    def _gui_has(self, x: float, y: float) -> bool:
        return self.gui is not None and self.gui.wants_mouse(x, y)

    def _on_button(self, window, button: int, action: int, mods: int) -> None:
        """A drag starts where the last motion event put the cursor (a live query may be later than the press);
        not on the panel, whose press is ImGui's; a left press on a light marker drags that light."""
        if self.gui is not None:
            self.gui.button(button, action)
            self._dirty = True
        if action == glfw.PRESS and button in (glfw.MOUSE_BUTTON_LEFT, glfw.MOUSE_BUTTON_RIGHT):
            if not self._gui_has(*self._cursor):
                self._drag = (button, *self._cursor)
                radius = GRAB_RADIUS * (self.gui.scale if self.gui is not None else 1.0)
                grab = marker_at(self._markers, *self._cursor, radius) if button == glfw.MOUSE_BUTTON_LEFT else None
                self._light_drag = grab
        elif action == glfw.RELEASE and self._drag is not None and self._drag[0] == button:
            self._drag = None

    def _on_cursor(self, window, x: float, y: float) -> None:
        self._cursor = (x, y)
        if self.gui is not None:
            self.gui.cursor(x, y)
            self._dirty = True
        if self._drag is None:
            return
        button, x0, y0 = self._drag
        dx, dy = x - x0, y - y0
        if self._light_drag is not None:
            drag_light(self.session, self._light_drag, dx, dy, self._marker_height)
        elif button == glfw.MOUSE_BUTTON_LEFT:
            self.session.orbit(dx, dy)
        else:
            self.session.pan(dx, dy, self.window_size()[1])
        self._drag = (button, x, y)
        self._dirty = True

    def _on_scroll(self, window, xoffset: float, yoffset: float) -> None:
        if self.gui is not None:
            self.gui.scroll(xoffset, yoffset)
            self._dirty = True
            if self._gui_has(*self._cursor):
                return
        self.session.zoom(yoffset)
        self._dirty = True

    # -- drawing --------------------------------------------------------------------------------

    def _build(self, state: ViewState) -> bool:
        """Build every program the state needs before drawing any. A failure is remembered by the renderer
        (answered without compiling again) and reported once. The features are worked out again only when the
        scene's render settings, lights or objects changed (not while only the camera moves)."""
        shown = self._shown(state)
        parts = (shown.render, shown.objects, shown.lights)
        known = self._features_for
        if known is None or not all(a is b for a, b in zip(parts, known[0])):
            known = self._features_for = (parts, features_of(shown))
        for mode in modes.names() if state.compare else (state.mode,):
            try:
                self.renderer.program(mode, known[1])
            except ShaderError as exc:
                self.reporter.report(exc, "the last good program")
                return False
        return True

    def scene_area(self, size: tuple[int, int]) -> Viewport:
        """The GL viewport the scene is drawn in: right of the open panel (its last rectangle), else all."""
        left = 0
        if self.gui is not None and self.gui.panel:
            left = panel_left(self.gui.controls.rects.get("panel"), framebuffer_scale(self.window_size(), size))
        return free_area(size, left)

    def _drawn_figures(self) -> tuple[int, list[str]]:
        """What the HUD shows of the last drawn frame: its triangles and (in the error view) its figures."""
        return self.triangles, list(self.error_layer.last_text) if self.state.error is not None else []

    def _gui_frame(self, size: tuple[int, int], area: Viewport | None = None) -> None:
        """This frame's panel, HUD, labels and markers; a control's change is drawn at once (the scene comes next).
        Labels and markers belong to the quadrants of `area`, each clipped to its own."""
        area = area or self.scene_area(size)
        window_size = self.window_size()
        scale = framebuffer_scale(window_size, size)
        s = self.state
        layout = panels(size, s.compare, s.mode, area)
        labels = quadrant_labels(layout, size[1], scale) if s.compare else None
        markers: list[Marker] = []
        if self.gui.markers:
            # Every light, also those the shown picture leaves out (L), so each can be grabbed.
            scene = replace(self.session.shown(), lights=self.session.edited.lights)
            markers, self._marker_height = area_markers(scene, [v for _, v in layout], size[1], scale,
                                                        EDGE_INSET * self.gui.scale)
        self._markers = markers
        hud = status_parts(self.session, self.triangles, self._fps, long=True)
        if self.exercise is not None:
            hud.append(f"{self.exercise.showing}'s program")
        self._hud_inputs = self._drawn_figures()
        figures = [part for line in self._hud_inputs[1] for part in line.split("  ")]  # wrapped between numbers
        lift = self.error_layer.legend_height() / scale[1] if s.error is not None else 0.0
        if self.gui.frame(self.session, window_size, size, hud + figures, labels, markers, lift):
            self._dirty = True
        self.error_layer.ui_scale = self.gui.scale * scale[1]

    def _scene_key(self, state: ViewState, size: tuple[int, int], area: Viewport) -> tuple:
        """What the scene's picture depends on; the same key twice draws nothing new."""
        d = self.drawers
        return (self.session.file_scene, self.session.edited, state, size, area, d.renderer, d.overlay, d.gamma,
                d.errors.ui_scale)

    def _draw_scene(self, target: RenderTarget, size: tuple[int, int], area: Viewport,
                    keep_outside: bool = False) -> bool:
        """Draw the scene (or, if its programs do not build, the last good state) into `target` (only inside `area`
        with `keep_outside`, unless the state drawn is the error view's: `_outside_kept` says); False when a mesh no
        longer reads (the last picture then stays)."""
        self._fallback = not self._build(self.state)
        state = self.state if not self._fallback else self._good
        keep_outside = self._outside_kept = keep_outside and (state is None or state.error is None)
        self._foreground_kept = False
        if not keep_outside or state is None:
            self.damage.forget()
        try:
            if state is None:
                target.clear(self.session.file_scene.render.background, area if keep_outside else None)
            else:
                shown = self._shown(state)
                clear_box = None
                if keep_outside and self.gui is not None:
                    drawn_over, foreground_box = self.gui.foreground(size)
                    clear_box, draw_foreground = self.damage.plan(
                        area, shown.render.background, objects_box(self.drawers, shown, state, target, area),
                        drawn_over, foreground_box)
                    self._foreground_kept = not draw_foreground
                drawn = draw_view(self.drawers, shown, state, target, area, keep_outside, clear_box)
                self.triangles = drawn.triangles
                if not self._fallback:
                    self._good = state
        except BaseException as exc:
            self.damage.forget()  # what it planned was not drawn
            if not isinstance(exc, LabError):
                raise
            # A mesh file broken after the scene loaded (its cache was cleared to re-read it): the last
            # picture stays on screen, unswapped, until the file is fixed and the watcher reloads it.
            self.reporter.report(exc, "the last picture")
            return False
        return True

    def scene_picture(self) -> RenderTarget | None:
        """The scene's picture without ImGui (the whole framebuffer, background under the panel), kept for frames
        only ImGui changes; drawn now if the one kept is not the current scene's. None if it does not draw."""
        size = self.framebuffer_size()
        area = self.scene_area(size)
        key = self._scene_key(self.state, size, area)
        target = self._scene.get(size, "rgba8")
        if not (self._same(key, self._kept_key) and not self._stale):
            if not self._draw_scene(target, size, area):
                self._kept_key = None
                return None
            self._kept_key = key
        return target

    def _shown(self, state: ViewState) -> Scene:
        """`session.shown(state)`, the last one with the new camera when only the camera moved since (so the
        draw list is moved, not prepared again: `Drawers.draw_list`)."""
        edited, file_scene = self.session.edited, self.session.file_scene
        last = self._shown_for
        if last is not None and last[0] is file_scene and last[2] == state:
            if last[1] is edited:
                return last[3]
            if same_but_camera(last[1], edited):
                shown = with_camera(last[3], edited.camera)
                self._shown_for = (file_scene, edited, state, shown)
                return shown
        shown = self.session.shown(state)
        self._shown_for = (file_scene, edited, state, shown)
        return shown

    @staticmethod
    def _same(key: tuple, old: tuple | None) -> bool:
        return old is not None and all(a is b or (not isinstance(a, (Scene, Renderer)) and a == b)
                                       for a, b in zip(key, old))

    def draw(self) -> None:
        """Draw the current state (or, if its programs do not build, the last good one) right of the panel, then
        the ImGui layer, and show it. The scene is drawn only when what it shows changed."""
        size = self.framebuffer_size()
        if size[0] <= 0 or size[1] <= 0:
            return
        start = time.perf_counter()
        area = self.scene_area(size)
        if self.gui is not None:
            self._gui_frame(size, area)
            if self.scene_area(size) != area:
                self._dirty = True  # the panel's width changed this frame: the next frame lays out anew
        self._area = area
        key = self._scene_key(self.state, size, area)
        shown, self._panel_shown = self._panel_shown, (None, 0)
        if self._stale or not self._same(key, self._shown_key):
            # The scene changed: drawn straight to the screen, as a bare loop draws (the kept picture is made on
            # the first frame after it that only ImGui changes; in the error view too, a reference map's arrival
            # making the scene stale). Beside a panel the screen kept, only the scene's area is drawn.
            held = self._panel_held(size, area, shown)
            target = self.canvas.target()
            self._stale, self._kept_key = False, None
            if not self._draw_scene(target, size, area, keep_outside=held):
                self._shown_key = None
                self._shot_requested = False
                return
            held = self._outside_kept
            self._shown_key = key
        else:
            held = self._foreground_kept = False
            target = self.scene_picture()
            self.damage.forget()
            if target is None:
                self._shot_requested = False
                return
            self.ctx.copy_framebuffer(self.screen, target.fbo)
        screen = self.screen
        if self._shot_requested:
            self._shot_requested = False
            self.saver.save_screenshot(np.ascontiguousarray(target.read_rgb8(area=area)))
        if self.gui is not None:
            self.gui.render(screen, size, held=held, foreground=not self._foreground_kept)
            version = self.gui.renderer.layer_version
            same = shown[0] == (size, version)
            self._panel_shown = ((size, version), shown[1] + 1 if same else 1)
            # The HUD was built before this frame was drawn: if its triangles or figures changed, one more
            # frame shows them (a view that stops shows its own numbers).
            if self.gui.settling or self._drawn_figures() != self._hud_inputs:
                self._dirty = True
        self.canvas.present()
        self._frame_times.append(time.perf_counter() - start)

    def _panel_held(self, size: tuple[int, int], area: Viewport, shown: tuple) -> bool:
        """Whether this frame may leave the panel as the last frames left it on the screen and draw only the
        scene's area: the screen keeps its pixels (checked on the first such frame), the last `KEPT_FRAMES` frames
        ended with this panel at this size, it is unchanged, and the area lies beside it. The error view clears all
        of the screen, so it never holds the panel."""
        canvas = self.canvas
        if self.gui is None or not canvas.keeps_pixels or self.state.error is not None or shown[1] < KEPT_FRAMES \
                or shown[0] != (size, self.gui.renderer.layer_version):
            return False
        box = self.gui.panel_box(size)
        if box is None or box[0] + box[2] > area[0]:
            return False
        if not canvas.pixels_checked:
            canvas.pixels_checked = True
            canvas.keeps_pixels = self.gui.renderer.shows_layer(self.screen)
        return canvas.keeps_pixels

    def read_screen(self, size: tuple[int, int]) -> np.ndarray:
        """The back buffer as uint8 (H, W, 3), row 0 at the top: what the next swap shows."""
        return np.ascontiguousarray(read_back(self.screen, size, "rgba8"))

    # -- title and loop -------------------------------------------------------------------------

    def title(self) -> str:
        """Mode, specular variant, p, triangles and fps, plus whatever toggles are not at their default."""
        s = self.state
        parts = ["shading-lab", self.scene_path.name, *status_parts(self.session, self.triangles, self._fps)]
        parts += [name for name, on in (("wireframe", s.wireframe), ("normals", s.normals)) if on]
        if self.exercise is not None:
            parts.append(f"{self.exercise.showing}'s program (X flips)")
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
        if self.error_layer.poll():
            self._scene_changed()
        self._dirty |= self.gui is not None and self.session.notices.due()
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
        if self.gui is not None:
            self.gui.release()
        self._scene.release()
        self.drawers.release()
        if self.exercise is not None:
            self.exercise.close()
        glfw.destroy_window(self.window)
        glfw.terminate()


MISSING_GUI = "G, I and M need the control panel, which needs imgui-bundle (pip install 'shading-lab[panel]')."
