"""The panel's controls, drawn with Dear ImGui each frame; every change goes through the `Session`.

Each control sets one `--set` key path with `Session.set_value` (the loader's validation, so a value the
file could not hold is refused and nothing changes) or a toggle with `Session.set_view`. A refused value
leaves its message in `message`, shown in the panel until the next accepted change, and is told through
`Session.notify` (on screen, and printed). Sliders and drags are clamped to the key's range; a value typed into a
field (or Ctrl+click on a drag) is checked by the loader.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Callable

from .. import modes
from ..errors import SceneError
from ..scene import LIGHT_TYPES, SPECULAR_MODELS, TERMS
from ..scene.model import NORMAL_METHODS, Light
from ..scene.edit import light_data
from ..scene.schema import LIGHTS, light_keys
from .session import Session

P_RANGE = (1.0, 1000.0)
"""The logarithmic p slider's range: the lecture's 1 to 1000."""
P_WIDE_RANGE = (0.1, 1.0e6)
"""Its range with "wide p" ticked, or while p lies outside P_RANGE (0 by its own button; any value 0 or more can be
typed)."""
FOV_RANGE = (1.0, 179.0)
GAMMA_RANGE = (0.5, 4.0)
DEFAULT_GAMMA = 2.2
INTENSITY_MAX = 10.0
CUTOFF_RANGE = (0.0, 90.0)
EXPONENT_DRAG_MAX = 256.0
"""Dragging stops here; a larger spot exponent can be typed (Ctrl+click)."""
DRAG_SPEED = 0.01
PANEL_WIDTH = 330
ERROR_RGBA = (1.0, 0.45, 0.4, 1.0)
NEW_LIGHT = {"type": "point", "position": [2.0, 2.0, 2.0], "color": [0.8, 0.8, 0.8]}


def hue_and_intensity(color: list[float]) -> tuple[list[float], float]:
    """A light's colour I as (colour with its largest channel 1, that largest channel), for a colour editor and
    an intensity drag."""
    peak = max(color)
    return ([c / peak for c in color] if peak > 0 else [1.0, 1.0, 1.0]), peak


def retyped_light(light: dict[str, Any], kind: str) -> dict[str, Any]:
    """The light as a `kind` light: the keys both types have are kept, the others take their defaults."""
    out: dict[str, Any] = {"type": kind}
    for key in light_keys(kind)[1:]:
        default = LIGHTS.default(key)
        if key in light:
            out[key] = light[key]
        elif default is not dataclasses.MISSING:
            out[key] = list(default) if isinstance(default, tuple) else default
    return out


class Controls:
    """The panel's widgets; `draw(session)` returns True when the session changed (a redraw is due)."""

    def __init__(self) -> None:
        from imgui_bundle import imgui

        self.imgui = imgui
        self.message = ""
        self.rects: dict[str, tuple[float, float, float, float]] = {}
        self.wide_p = False
        """The p sliders span P_WIDE_RANGE (the panel's "wide p" box)."""
        self._changed = False
        self._heights: dict[tuple, float] = {}
        """Each object's and light's block height when last drawn, by (section, index, kind, UI scale)."""

    # -- helpers ----------------------------------------------------------------------------------

    def _apply(self, session: Session, change: Callable[[], None]) -> None:
        try:
            change()
        except SceneError as exc:
            self.message = str(exc)
            session.notify(f"refused: {exc}", "refused")
            return
        self.message = ""
        self._changed = True

    def set(self, session: Session, key: str, value: Any) -> None:
        """One validated edit; a refusal keeps the loader's message for the panel and tells it (`Session.notify`)."""
        self._apply(session, lambda: session.set_value(key, value))

    def p_range(self, p: float) -> tuple[float, float]:
        """The p slider's range for a drawn p: the lecture's, or the wide one (ticked, or p outside the lecture's)."""
        lo, hi = P_RANGE
        return P_WIDE_RANGE if self.wide_p or not lo <= p <= hi else P_RANGE

    # -- sections ---------------------------------------------------------------------------------

    def draw(self, session: Session, height: float, scale: float = 1.0) -> bool:
        """The panel at the window's left edge, `height` tall and PANEL_WIDTH × `scale` wide (the UI scale)."""
        imgui = self.imgui
        self._changed = False
        imgui.set_next_window_pos(imgui.ImVec2(0, 0), imgui.Cond_.always)
        imgui.set_next_window_size(imgui.ImVec2(round(PANEL_WIDTH * scale), height), imgui.Cond_.always)
        flags = imgui.WindowFlags_.no_move | imgui.WindowFlags_.no_resize | imgui.WindowFlags_.no_collapse
        imgui.begin("shading-lab", None, flags)
        pos, size = imgui.get_window_pos(), imgui.get_window_size()
        self.rects["panel"] = (pos.x, pos.y, pos.x + size.x, pos.y + size.y)
        if self.message:
            imgui.push_text_wrap_pos(0.0)
            imgui.text_colored(imgui.ImVec4(*ERROR_RGBA), self.message)
            imgui.pop_text_wrap_pos()
        self._view(session)
        if imgui.collapsing_header("Materials", imgui.TreeNodeFlags_.default_open):
            for i, _ in enumerate(session.edited.objects):
                self._block(("object", i, scale), lambda i=i: self._object(session, i))
        if imgui.collapsing_header("Lights", imgui.TreeNodeFlags_.default_open):
            self._lights(session, scale)
        if imgui.collapsing_header("Camera and image"):
            self._camera(session)
        imgui.end()
        return self._changed

    def reads(self, session: Session) -> tuple:
        """Everything `draw` shows of the session and of these controls: the panel is built again when this
        changes (`Gui.frame`). The scene's parts by identity where an edit replaces them, so a camera that moves
        leaves it equal; the camera's own fields that the panel shows by value."""
        edited, cam = session.edited, session.camera
        return (self.message, self.wide_p, session.state, edited.objects, edited.lights, edited.ambient,
                edited.render, cam.fov_y, cam.near, cam.far, modes.names())

    def _block(self, key: tuple, draw: Callable[[], None]) -> None:
        """One object's or light's widgets, or, while that block lies outside the panel's visible part, only the
        room it took when last drawn: the panel's Python then costs what it shows, not what the scene holds (a
        scene may have thousands of objects), and its scroll range stays."""
        imgui = self.imgui
        height = self._heights.get(key)
        if height is not None and not imgui.is_rect_visible(imgui.ImVec2(1.0, height)):
            imgui.dummy(imgui.ImVec2(1.0, max(0.0, height - imgui.get_style().item_spacing.y)))
            return
        top = imgui.get_cursor_pos_y()
        draw()
        self._heights[key] = imgui.get_cursor_pos_y() - top

    def _view(self, session: Session) -> None:
        imgui, s = self.imgui, session.state
        names = list(modes.names())
        changed, index = imgui.combo("mode", names.index(s.mode) if s.mode in names else 0, names)
        if changed:
            self._apply(session, lambda: session.set_view(mode=names[index]))
        variants = list(SPECULAR_MODELS)
        changed, index = imgui.combo("specular", variants.index(s.specular), variants)
        if changed:
            self._apply(session, lambda: session.set_view(specular=variants[index]))
        terms = set(s.terms)
        imgui.push_id("terms")  # the "specular" checkbox beside the "specular" combo: one id each
        for term in TERMS:
            changed, on = imgui.checkbox(term, term in terms)
            if changed:
                new = (terms | {term}) if on else (terms - {term})
                self._apply(session, lambda new=new: session.set_view(terms=tuple(new)))
            if term != TERMS[-1]:
                imgui.same_line()
        imgui.pop_id()

    def _object(self, session: Session, i: int) -> None:
        imgui = self.imgui
        obj = session.edited.objects[i]
        key = f"objects[{i}]"
        imgui.push_id(key)
        imgui.separator_text(obj.name or f"object {i + 1}")
        for name in ("ka", "kd", "ks"):
            changed, rgb = imgui.color_edit3(name, list(getattr(obj.material, name)), imgui.ColorEditFlags_.float)
            if changed:
                self.set(session, f"{key}.material.{name}", [float(c) for c in rgb])
        scale = session.state.p_scale
        p = obj.material.shininess * scale
        lo, hi = self.p_range(p)
        changed, value = imgui.slider_float("p", min(max(p, lo), hi), lo, hi, "%.4g",
                                            imgui.SliderFlags_.logarithmic | imgui.SliderFlags_.always_clamp)
        if changed:
            self.set(session, f"{key}.material.shininess", float(value) / scale)
        changed, typed = imgui.input_float("p typed", p, 0.0, 0.0, "%.6g", imgui.InputTextFlags_.enter_returns_true)
        if changed:
            self.set(session, f"{key}.material.shininess", float(typed) / scale)
        if imgui.button("p = 0"):
            self.set(session, f"{key}.material.shininess", 0.0)
        imgui.same_line()
        _, self.wide_p = imgui.checkbox("wide p (0.1 to 10^6)", self.wide_p)
        methods = list(NORMAL_METHODS)
        changed, index = imgui.combo("normals", methods.index(obj.normals), methods)
        if changed:
            self.set(session, f"{key}.normals", methods[index])
        imgui.pop_id()

    def _lights(self, session: Session, scale: float) -> None:
        imgui = self.imgui
        for i, light in enumerate(session.edited.lights):
            self._block(("light", i, light.type, scale), lambda i=i, light=light: self._light_block(session, i, light))
        if imgui.button("add a light"):
            self._apply(session, lambda: session.add_light(dict(NEW_LIGHT)))

    def _light_block(self, session: Session, i: int, light: Light) -> None:
        imgui = self.imgui
        imgui.push_id(f"lights[{i}]")
        imgui.separator_text(f"light {i + 1} ({light.type})")
        self._light(session, i, light_data(light))
        if imgui.button("duplicate"):
            self._apply(session, lambda: session.duplicate_light(i))
        imgui.same_line()
        if imgui.button("remove"):
            self._apply(session, lambda: session.remove_light(i))
        imgui.pop_id()

    def _light(self, session: Session, i: int, light: dict[str, Any]) -> None:
        imgui = self.imgui
        key = f"lights[{i}]"
        types = list(LIGHT_TYPES)
        changed, index = imgui.combo("type", types.index(light["type"]), types)
        if changed:
            self.set(session, key, retyped_light(light, types[index]))
            return
        hue, intensity = hue_and_intensity(light["color"])
        changed, rgb = imgui.color_edit3("colour", hue, imgui.ColorEditFlags_.float)
        if changed:
            self.set(session, f"{key}.color", [float(c) * intensity for c in rgb])
        changed, value = imgui.drag_float("intensity", intensity, DRAG_SPEED, 0.0, INTENSITY_MAX, "%.3f",
                                          imgui.SliderFlags_.always_clamp)
        if changed:
            self.set(session, f"{key}.color", [c * float(value) for c in hue])
        for name in ("position", "direction", "attenuation"):
            if name in light:
                changed, v = imgui.drag_float3(name, list(light[name]), DRAG_SPEED)
                if changed:
                    self.set(session, f"{key}.{name}", [float(c) for c in v])
        if "cutoff" in light:
            changed, v = imgui.drag_float("cutoff", light["cutoff"], 0.1, *CUTOFF_RANGE, "%.2f",
                                          imgui.SliderFlags_.always_clamp)
            if changed:
                self.set(session, f"{key}.cutoff", float(v))
            changed, v = imgui.drag_float("exponent", light["exponent"], 0.1, 0.0, EXPONENT_DRAG_MAX, "%.2f")
            if changed:
                self.set(session, f"{key}.exponent", float(v))

    def _camera(self, session: Session) -> None:
        imgui = self.imgui
        changed, rgb = imgui.color_edit3("ambient Ia", list(session.edited.ambient), imgui.ColorEditFlags_.float)
        if changed:
            self.set(session, "ambient.color", [float(c) for c in rgb])
        cam = session.camera
        changed, v = imgui.slider_float("fov y", cam.fov_y, *FOV_RANGE, "%.1f", imgui.SliderFlags_.always_clamp)
        if changed:
            self.set(session, "camera.fov_y", float(v))
        for name in ("near", "far"):
            changed, v = imgui.input_float(name, getattr(cam, name), 0.0, 0.0, "%.4g",
                                           imgui.InputTextFlags_.enter_returns_true)
            if changed:
                self.set(session, f"camera.{name}", float(v))
        if imgui.button("reset camera"):
            self._apply(session, session.reset_camera)
        gamma = session.edited.render.gamma
        changed, on = imgui.checkbox("gamma", gamma is not None)
        if changed:
            render = dict(session.value("render"))
            render.pop("gamma", None)
            self.set(session, "render", {**render, "gamma": DEFAULT_GAMMA} if on else render)
        if gamma is not None:
            imgui.same_line()
            changed, v = imgui.slider_float("##gamma", gamma, *GAMMA_RANGE, "%.2f", imgui.SliderFlags_.always_clamp)
            if changed:
                self.set(session, "render.gamma", float(v))
