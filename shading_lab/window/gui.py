"""The window's Dear ImGui layer (imgui-bundle, optional): the control panel, the HUD line, the comparison
view's labels, the light markers and the on-screen messages (`notices.py`), at the UI scale (`ui_scale.py`), inside
the lab's own glfw loop.

The lab keeps its glfw callbacks and forwards each event here (the bundled glfw backend would replace
them, and its renderer needs PyOpenGL); `wants_mouse` / `wants_keyboard` tell the window when ImGui owns
an event, so a drag on a slider does not orbit and typing into a field does not fire the key table.
ImGui takes queued input one event per frame, so the window keeps drawing while its queue holds events
and for `SETTLE_FRAMES` after, as after a change of what the panel shows. A frame in which neither happened
shows the last frame's lists again instead of building the same ones (`frame`).
"""

from __future__ import annotations

import glfw  # before imgui_bundle, which otherwise points pyGLFW at its own bundled library
import moderngl

from ..gpu.programs import ProgramCache
from .controls import Controls
from .hud import Marker
from .imgui_gl import ImguiRenderer
from .notices import Notice
from .session import Session
from .ui_scale import default_ui_scale, step_ui_scale

MISSING_HINT = ("shading-lab: view: the control panel needs imgui-bundle (pip install 'shading-lab[panel]'); "
                "the window works without it, with its keys and mouse.")
SETTLE_FRAMES = 2
HUD_MARGIN = 6.0
HUD_SEPARATOR = " | "
HUD_TEXT = (1.0, 1.0, 1.0, 1.0)
HUD_BACK = (0.0, 0.0, 0.0, 0.6)
DIVIDER = (1.0, 1.0, 1.0, 0.8)
MARKER = (1.0, 0.85, 0.2, 1.0)
MARKER_ACTIVE = (0.3, 1.0, 0.4, 1.0)
MARKER_RADIUS = 5.0
MARKER_LINE = 2.0
EDGE_ARROW = 12.0
"""An off-screen light's arrow is this long (window units at scale 1)."""
NOTICE_BACK = {"info": (0.1, 0.2, 0.35, 0.85), "saved": (0.1, 0.3, 0.15, 0.85), "refused": (0.45, 0.3, 0.05, 0.9),
               "error": (0.55, 0.08, 0.08, 0.9)}
NOTICE_MAX_WIDTH = 60
"""A notice wraps at this many font heights (or the view's width, if narrower)."""


def imgui_available() -> bool:
    try:
        import imgui_bundle  # noqa: F401
    except ImportError:
        return False
    return True


def _keys(imgui) -> dict[int, object]:
    """glfw key → ImGui key, for what text fields and navigation need (letters for Ctrl+A/C/V/X/Z)."""
    names = {"TAB": "tab", "LEFT": "left_arrow", "RIGHT": "right_arrow", "UP": "up_arrow", "DOWN": "down_arrow",
             "PAGE_UP": "page_up", "PAGE_DOWN": "page_down", "HOME": "home", "END": "end", "INSERT": "insert",
             "DELETE": "delete", "BACKSPACE": "backspace", "SPACE": "space", "ENTER": "enter", "ESCAPE": "escape",
             "KP_ENTER": "keypad_enter", "MINUS": "minus", "PERIOD": "period", "LEFT_CONTROL": "left_ctrl",
             "RIGHT_CONTROL": "right_ctrl", "LEFT_SHIFT": "left_shift", "RIGHT_SHIFT": "right_shift",
             "LEFT_ALT": "left_alt", "RIGHT_ALT": "right_alt"}
    names |= {c: c.lower() for c in "ABCDEFGHIJKLMNOPQRSTUVWXYZ"} | {d: f"_{d}" for d in "0123456789"}
    return {getattr(glfw, f"KEY_{g}"): getattr(imgui.Key, k) for g, k in names.items()}


def _rgba(imgui, color: tuple[float, float, float, float]) -> int:
    return imgui.get_color_u32(imgui.ImVec4(*color))


class Gui:
    """ImGui context, renderer and controls for one window; draw with `frame(...)` then `render(...)`."""

    def __init__(self, ctx: moderngl.Context, ui_scale: float | None = None, content_scale: float = 1.0,
                 programs: ProgramCache | None = None):
        """`programs`: the context's `GpuResources.programs`, which the panel's programs join."""
        from imgui_bundle import imgui

        self.imgui = imgui
        self.context = imgui.create_context()
        io = imgui.get_io()
        io.set_ini_filename(None)
        self.renderer = ImguiRenderer(ctx, programs)
        io.fonts.add_font_default_vector()
        self.ui_scale_override = ui_scale
        """`--ui-scale` or the `=`/`-` keys' scale; None follows `default_ui_scale` of the window."""
        self.content_scale = content_scale
        self.scale = 1.0
        self._applied_scale: float | None = None
        self.controls = Controls()
        self._keymap = _keys(imgui)
        self._mods = {glfw.KEY_LEFT_CONTROL: imgui.Key.mod_ctrl, glfw.KEY_RIGHT_CONTROL: imgui.Key.mod_ctrl,
                      glfw.KEY_LEFT_SHIFT: imgui.Key.mod_shift, glfw.KEY_RIGHT_SHIFT: imgui.Key.mod_shift,
                      glfw.KEY_LEFT_ALT: imgui.Key.mod_alt, glfw.KEY_RIGHT_ALT: imgui.Key.mod_alt}
        self.panel = True
        self.hud = True
        self.markers = False
        self._due = SETTLE_FRAMES
        self._mouse: list[tuple[str, float, float]] = []
        self._pending: tuple[float, float] | None = None
        """The last move off ImGui's windows, not yet given to ImGui (`cursor`)."""
        self._time = glfw.get_time()
        self._built_for: tuple | None = None
        """What the last frame was built from; while it holds and ImGui is idle, that frame's lists are shown
        again and not built (the panel's Python is most of an unchanged panel's cost)."""
        self.hud_rect: tuple[float, float, float, float] | None = None
        self.notice_rects: list[tuple[float, float, float, float]] = []
        """The rectangles of the notices drawn in the last frame (window units)."""
        self.notices: list[tuple[str, str]] = []
        """(kind, text) of the notices drawn in the last frame (shown with the HUD)."""

    # -- input ------------------------------------------------------------------------------------

    def _event(self) -> None:
        self._due = SETTLE_FRAMES

    def key(self, key: int, action: int) -> None:
        imgui_key = self._keymap.get(key)
        if imgui_key is None:
            return
        down = action != glfw.RELEASE
        io = self.imgui.get_io()
        io.add_key_event(imgui_key, down)
        if key in self._mods:
            io.add_key_event(self._mods[key], down)
        self._event()

    def char(self, codepoint: int) -> None:
        if 0 < codepoint < 0x10000:
            self.imgui.get_io().add_input_character(codepoint)
            self._event()

    def cursor(self, x: float, y: float) -> None:
        """A move. One off ImGui's windows while ImGui neither hovers nor holds anything (a drag of the camera or a
        light beside the panel) changes nothing ImGui draws: it waits, without a frame of its own, for the next
        event or built frame. The move that leaves the panel is given at once (ImGui still hovers it)."""
        io = self.imgui.get_io()
        if not self.on_panel(x, y) and not io.want_capture_mouse and not self.imgui.is_any_item_active():
            self._pending = (x, y)
            return
        self._pending = None
        self._mouse.append(("pos", x, y))
        self._event()

    def _take_pending(self) -> None:
        if self._pending is not None:
            self._mouse.append(("pos", *self._pending))
            self._pending = None

    def button(self, button: int, action: int) -> None:
        if button < 5:
            self._take_pending()
            self._mouse.append(("button", button, action == glfw.PRESS))
            self._event()

    def _feed_mouse(self) -> None:
        """Give ImGui the mouse events, once it has taken the last ones, up to a release that follows a move:
        ImGui would take both in one frame, and a slider let go in the frame it moved keeps its old value
        (a fast drag, xdotool)."""
        io, moved = self.imgui.get_io(), False
        if self.context.input_events_queue.size() > 0:
            return
        while self._mouse:
            kind, a, b = self._mouse[0]
            if kind == "button" and not b and moved:
                return
            self._mouse.pop(0)
            if kind == "pos":
                io.add_mouse_pos_event(a, b)
                moved = True
            else:
                io.add_mouse_button_event(a, b)

    def scroll(self, dx: float, dy: float) -> None:
        self.imgui.get_io().add_mouse_wheel_event(dx, dy)
        self._event()

    def on_panel(self, x: float, y: float) -> bool:
        rect = self.controls.rects.get("panel")
        return self.panel and rect is not None and rect[0] <= x < rect[2] and rect[1] <= y < rect[3]

    def wants_mouse(self, x: float, y: float) -> bool:
        """Whether a press at (x, y) (window units) is ImGui's: over the panel, or ImGui holds the mouse."""
        return self.on_panel(x, y) or (self.panel and self.imgui.get_io().want_capture_mouse)

    def wants_keyboard(self) -> bool:
        """Whether a text field has the keyboard (the key table then stays quiet)."""
        return self.panel and self.imgui.get_io().want_text_input

    @property
    def settling(self) -> bool:
        """ImGui still has queued input to take, or took some a frame ago (another frame is due)."""
        return self._due > 0 or bool(self._mouse) or self.context.input_events_queue.size() > 0

    # -- the UI scale -----------------------------------------------------------------------------

    def step_scale(self, steps: int) -> None:
        """`=` (1) or `-` (-1): a larger or smaller panel, HUD and labels, from here on instead of the default."""
        self.ui_scale_override = step_ui_scale(self.ui_scale_override or self.scale, steps)

    def _apply_scale(self, window_size: tuple[int, int], fb_size: tuple[int, int]) -> None:
        fb_scale = fb_size[1] / max(1, window_size[1])
        scale = self.ui_scale_override or default_ui_scale(window_size[1], self.content_scale, fb_scale)
        self.scale = scale
        if scale == self._applied_scale:
            return
        imgui = self.imgui
        self.context.style = imgui.Style()
        style = imgui.get_style()
        style.scale_all_sizes(scale)
        style.font_scale_main = scale
        self._applied_scale = scale

    # -- one frame --------------------------------------------------------------------------------

    def frame(self, session: Session, window_size: tuple[int, int], fb_size: tuple[int, int], hud_parts: list[str],
              labels: list | None, markers: list[Marker], lift: float = 0.0) -> bool:
        """Build this frame's panel, HUD, labels and markers; True when a control changed the session. The HUD
        sits `lift` window units above the bottom (the error view's legend strip is there). When all of that is
        what the last frame was built from and ImGui is idle, the last frame's lists stand (the camera orbiting
        beside an unchanged panel builds nothing)."""
        imgui = self.imgui
        io = imgui.get_io()
        notices = session.notices.shown()
        inputs = (window_size, fb_size, tuple(hud_parts), tuple(labels or ()), tuple(markers), session.state.light,
                  lift, notices, self.panel, self.hud, self.markers, self.ui_scale_override, self.content_scale,
                  self.controls.reads(session) if self.panel else None)
        if inputs == self._built_for and self._idle():
            return False
        if inputs != self._built_for:
            self._event()  # ImGui lays a changed window out over the next frames (its content size, a scroll bar)
        io.display_size = imgui.ImVec2(*window_size)
        io.display_framebuffer_scale = imgui.ImVec2(fb_size[0] / max(1, window_size[0]),
                                                    fb_size[1] / max(1, window_size[1]))
        now = glfw.get_time()
        io.delta_time = max(1e-4, now - self._time)
        self._time = now
        self._due = max(0, self._due - 1)
        self._take_pending()
        self._feed_mouse()
        self._apply_scale(window_size, fb_size)
        imgui.new_frame()
        changed = self.controls.draw(session, window_size[1], self.scale) if self.panel else False
        if not self.panel:
            self.controls.rects.pop("panel", None)
        draw = imgui.get_foreground_draw_list()
        if self.markers:
            draw.push_clip_rect(imgui.ImVec2(self._panel_right(), 0.0), imgui.ImVec2(*window_size), False)
            self._draw_markers(draw, markers, session.state.light)
            draw.pop_clip_rect()
        if labels and self.hud:
            self._draw_labels(draw, labels, self._panel_right(), window_size)
        self.hud_rect = self._draw_hud(draw, hud_parts, window_size, lift) if self.hud else None
        self.notices = [(n.kind, n.text) for n in notices] if self.hud else []
        self.notice_rects = self._draw_notices(draw, notices, window_size) if self.hud else []
        imgui.render()
        self._built_for = None if changed else inputs
        return changed

    def _idle(self) -> bool:
        """Whether ImGui would build the last frame again: no input waits or was just taken, and nothing of its own
        runs on the clock (a text cursor blinks, a held item or key repeats)."""
        io = self.imgui.get_io()
        return not (self.settling or io.want_text_input or io.want_capture_keyboard or self.imgui.is_any_item_active())

    def _draw_hud(self, draw, parts: list[str], window_size: tuple[int, int],
                  lift: float = 0.0) -> tuple[float, float, float, float]:
        """The HUD at the bottom left of the scene (right of the panel, `lift` above the bottom), wrapped between
        its parts."""
        imgui = self.imgui
        margin = HUD_MARGIN * self.scale
        x0 = self._panel_right() + margin
        room = window_size[0] - x0 - margin
        lines = [""]
        for part in parts:
            joined = f"{lines[-1]}{HUD_SEPARATOR}{part}" if lines[-1] else part
            if lines[-1] and imgui.calc_text_size(joined).x > room:
                lines.append(part)
            else:
                lines[-1] = joined
        text = "\n".join(lines)
        size = imgui.calc_text_size(text)
        y1 = window_size[1] - margin - lift
        pad = 2 * self.scale
        rect = (x0 - pad, y1 - size.y - pad, x0 + size.x + pad, y1 + pad)
        draw.add_rect_filled(imgui.ImVec2(*rect[:2]), imgui.ImVec2(*rect[2:]), _rgba(imgui, HUD_BACK))
        draw.add_text(imgui.ImVec2(x0, y1 - size.y), _rgba(imgui, HUD_TEXT), text)
        return rect

    def _draw_notices(self, draw, notices: tuple[Notice, ...],
                      window_size: tuple[int, int]) -> list[tuple[float, float, float, float]]:
        """The notices at the top of the view right of the panel, newest at the bottom, each on its kind's colour,
        wrapped to the view's width; their rectangles (window units)."""
        imgui = self.imgui
        pad, margin = 4 * self.scale, HUD_MARGIN * self.scale
        x0 = self._panel_right() + margin
        wrap = max(1.0, min(window_size[0] - x0 - margin - 2 * pad, NOTICE_MAX_WIDTH * imgui.get_font_size()))
        y, rects = margin, []
        for notice in notices:
            size = imgui.calc_text_size(notice.text, False, wrap)
            rect = (x0, y, x0 + size.x + 2 * pad, y + size.y + 2 * pad)
            back = _rgba(imgui, NOTICE_BACK[notice.kind])
            draw.add_rect_filled(imgui.ImVec2(*rect[:2]), imgui.ImVec2(*rect[2:]), back, 3 * self.scale)
            draw.add_text(imgui.get_font(), imgui.get_font_size(), imgui.ImVec2(x0 + pad, y + pad),
                          _rgba(imgui, HUD_TEXT), notice.text, wrap)
            rects.append(rect)
            y = rect[3] + pad
        return rects

    def _panel_right(self) -> float:
        """The panel's right edge (window units), 0 when it is hidden: the HUD and the labels start there."""
        rect = self.controls.rects.get("panel")
        return rect[2] if self.panel and rect is not None else 0.0

    def _draw_labels(self, draw, labels: list, left: float, window_size: tuple[int, int]) -> None:
        """Each quadrant's divider and name, clipped to the scene right of the panel; a quadrant the panel
        covers the left of has its name at the panel's edge, not under the panel."""
        imgui = self.imgui
        draw.push_clip_rect(imgui.ImVec2(left, 0.0), imgui.ImVec2(*window_size), False)
        for text, (x0, y0, x1, y1) in labels:
            draw.add_rect(imgui.ImVec2(x0, y0), imgui.ImVec2(x1, y1), _rgba(imgui, DIVIDER), 0.0, 1.0)
            size, k = imgui.calc_text_size(text), self.scale
            x = max(x0, left)
            if x + size.x + 7 * k > x1:
                continue
            draw.add_rect_filled(imgui.ImVec2(x + k, y0 + k), imgui.ImVec2(x + size.x + 7 * k, y0 + size.y + 5 * k),
                                 _rgba(imgui, HUD_BACK))
            draw.add_text(imgui.ImVec2(x + 4 * k, y0 + 3 * k), _rgba(imgui, HUD_TEXT), text)
        draw.pop_clip_rect()

    def _draw_markers(self, draw, markers: list[Marker], active: int | None) -> None:
        """Rings at positions, lines along directions, a ring on a directional arrow's tail (its drag handle), and
        for a light outside the view a filled arrow at the view's edge pointing towards it, with its number."""
        imgui, k = self.imgui, self.scale
        radius, line = MARKER_RADIUS * k, MARKER_LINE * k
        for m in markers:
            color = _rgba(imgui, MARKER_ACTIVE if m.index == active else MARKER)
            if m.arrow is not None:
                a, b = imgui.ImVec2(*m.arrow[0]), imgui.ImVec2(*m.arrow[1])
                draw.add_line(a, b, color, line)
                draw.add_circle_filled(b, line * 1.5, color)
            if m.handle is not None:  # a ring where a drag grabs: in view, not off in a neighbour's quadrant
                at = m.handle
                draw.add_circle(imgui.ImVec2(*at), radius, color, 0, line)
                draw.add_text(imgui.ImVec2(at[0] + radius + 2 * k, at[1] - radius), color, str(m.index + 1))
            if m.edge is not None:
                self._draw_edge_arrow(draw, m, color)

    def _draw_edge_arrow(self, draw, m: Marker, color: int) -> None:
        imgui, k = self.imgui, self.scale
        (x, y), (ux, uy) = m.edge
        length, half = EDGE_ARROW * k, EDGE_ARROW * k * 0.55
        tip = imgui.ImVec2(x + ux * length / 2, y + uy * length / 2)
        bx, by = x - ux * length / 2, y - uy * length / 2
        draw.add_triangle_filled(tip, imgui.ImVec2(bx - uy * half, by + ux * half),
                                 imgui.ImVec2(bx + uy * half, by - ux * half), color)
        label = str(m.index + 1)
        size = imgui.calc_text_size(label)
        cx, cy = bx - ux * (size.x / 2 + 2 * k), by - uy * (size.y / 2 + 2 * k)
        draw.add_text(imgui.ImVec2(cx - size.x / 2, cy - size.y / 2), color, label)

    def panel_box(self, fb_size: tuple[int, int]) -> tuple[int, int, int, int] | None:
        """The panel's box (framebuffer pixels, GL's y up) when this frame's panel is the one last drawn, so a
        screen that kept it may keep it (`ImguiRenderer.layer_current`); None otherwise."""
        return self.renderer.layer_current(self.imgui.get_draw_data(), fb_size)

    def foreground(self, fb_size: tuple[int, int]) -> tuple[list, tuple[int, int, int, int] | None]:
        """This frame's HUD, labels, markers and notices: what they draw, and their framebuffer box."""
        return self.renderer.foreground(self.imgui.get_draw_data(), fb_size)

    def render(self, target: moderngl.Framebuffer, fb_size: tuple[int, int], held: bool = False,
               foreground: bool = True) -> None:
        """Draw this frame's ImGui layer over `target` (the panel from its cached layer; `held`: the target still
        shows it, and it is copied only if it changed; `foreground` False: the target still shows this frame's
        HUD, labels, markers and notices)."""
        self.renderer.render(self.imgui.get_draw_data(), target, fb_size, cached=True, held=held,
                             foreground=foreground)

    def release(self) -> None:
        self.renderer.release()
        self.imgui.destroy_context(self.context)
