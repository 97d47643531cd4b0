"""The viewer's pictures: one headless context and `Renderer` drawing a session's state into an offscreen
framebuffer of the widget's size, read back as the uint8 image `render`'s PNG holds.

The layout (one panel, or the comparison grid) and the overlays are the window's own (`window.panels`,
`window.overlay`), so C, W and N show what the window shows. Without a gamma the target is 8-bit and GL
rounds on write (the same bytes as `image.to_8bit`, as `render_api.render_modes_8bit` relies on); with a
gamma it is float32 and `to_8bit` applies it on the CPU, exactly as the PNG writer does.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import moderngl
import numpy as np

from ..errors import ContextError, ShaderError
from ..draw_list import prepare
from ..gpu.context import check_target_size
from ..gpu.renderer import TARGETS, Renderer, eight_bit_target
from ..image import to_8bit
from ..paths import SHADER_DIR
from ..scene import Scene
from ..window.error_layer import ErrorLayer
from ..window.overlay import Overlay
from ..window.panels import panels
from ..window.state import ViewState


class PictureMaker:
    """Draws `(scene, state)` at a size; owns its context, renderer, overlay programs and framebuffer."""

    def __init__(self, backend: str = "auto", shader_dir: Path = SHADER_DIR, wake: Callable[[], None] = lambda: None):
        """`wake` is called (from a worker thread) when an error view's reference map is ready to be drawn."""
        self.renderer = Renderer(backend=backend, shader_dir=shader_dir)
        self._wake = wake
        self._errors: ErrorLayer | None = None
        self.shader_dir = shader_dir
        self._overlay: Overlay | None = None
        self.overlay_error: str | None = None
        self._fbo: moderngl.Framebuffer | None = None
        self._parts: tuple = ()
        self._key: tuple | None = None

    @property
    def ctx(self) -> moderngl.Context:
        return self.renderer.ctx

    def overlay(self) -> Overlay | None:
        """The wireframe/normals programs, built on first use; None (and `overlay_error`) if they do not build."""
        if self._overlay is None and self.overlay_error is None:
            self.renderer.make_current()
            try:
                self._overlay = Overlay(self.ctx, self.shader_dir)
            except ShaderError as exc:
                self.overlay_error = str(exc)
        return self._overlay

    def _target(self, size: tuple[int, int], target: str) -> moderngl.Framebuffer:
        if self._fbo is None or self._key != (size, target):
            self._release_target()
            check_target_size(self.ctx, size)
            try:
                colour = self.ctx.renderbuffer(size, components=4, dtype=TARGETS[target])
                self._parts = (colour, self.ctx.depth_renderbuffer(size))
                self._fbo = self.ctx.framebuffer(color_attachments=[colour], depth_attachment=self._parts[1])
            except moderngl.Error as exc:
                self._release_target()
                raise ContextError(f"a {size[0]}x{size[1]} framebuffer could not be created ({exc}); "
                                   "a smaller viewer size was expected.") from None
            self._key = (size, target)
        return self._fbo

    def draw(self, scene: Scene, state: ViewState, size: tuple[int, int]) -> np.ndarray:
        """The frame as uint8 (H, W, 3), row 0 at the top: `scene` (already `session.shown()`) in the state's
        layout and overlays."""
        gamma = scene.render.gamma
        self.renderer.make_current()
        if state.error is not None:
            return self._error_view(scene, state, size)
        target = eight_bit_target(gamma, self.shader_dir)  # edited shaders: float32, so a NaN shows magenta
        fbo = self._target(size, target)
        if state.compare:
            fbo.use()
            fbo.viewport = (0, 0, *size)
            fbo.clear(*scene.render.background, 1.0, depth=1.0)
        overlay = self.overlay() if state.wireframe or state.normals else None
        for mode, viewport in panels(size, state.compare, state.mode):
            frame = prepare(scene, mode=mode, size=viewport[2:])
            self.renderer.draw(frame, fbo=fbo, viewport=viewport)
            if overlay is not None:
                overlay.draw(frame, fbo, viewport, state.wireframe, state.normals)
        if target == "rgba8":
            return self._read_rgb8(fbo, size)
        w, h = size
        data = np.empty((h, w, 4), np.float32)
        fbo.read_into(data, components=4, dtype="f4")
        return to_8bit(data[::-1, :, :3], gamma)

    @staticmethod
    def _read_rgb8(fbo: moderngl.Framebuffer, size: tuple[int, int]) -> np.ndarray:
        data = np.empty((size[1], size[0], 4), np.uint8)
        fbo.read_into(data, components=4, dtype="f1")
        return np.ascontiguousarray(data[::-1, :, :3])

    def _error_view(self, scene: Scene, state: ViewState, size: tuple[int, int]) -> np.ndarray:
        """E: the window's error view (maps, colour bars, figures), already 8-bit colours: no gamma."""
        if self._errors is None:
            self._errors = ErrorLayer(self.ctx, self._wake)
        fbo = self._target(size, "rgba8")
        self._errors.draw(self.renderer, scene, state.error, panels(size, state.compare, state.mode), fbo, size)
        return self._read_rgb8(fbo, size)

    def error_map_arrived(self) -> bool:
        """Whether a reference map computed off the thread arrived since the last call (draw again)."""
        return self._errors is not None and self._errors.poll()

    def _release_target(self) -> None:
        for part in (self._fbo, *self._parts):
            if part is not None:
                part.release()
        self._fbo, self._parts, self._key = None, (), None

    def release(self) -> None:
        self.renderer.make_current()
        self._release_target()
        if self._overlay is not None:
            self._overlay.release()
        if self._errors is not None:
            self._errors.release()
        self.renderer.release()
