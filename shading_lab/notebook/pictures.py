"""The viewer's pictures: one headless context whose `Drawers` draw a session's state with the window's
`draw_view` into an `OffscreenCanvas` of the widget's size, read back as the uint8 image `render`'s PNG holds.

So C, W, N and E show what the window shows, laid out by the same code.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import moderngl
import numpy as np

from ..errors import ShaderError
from ..features import Features
from ..gpu.renderer import Renderer, eight_bit_target
from ..paths import SHADER_DIR
from ..scene import Scene
from ..window.canvas import OffscreenCanvas
from ..window.draw import Drawers, draw_view
from ..window.state import ViewState


class PictureMaker:
    """Draws `(scene, state)` at a size; owns its context, its drawers and its canvas."""

    def __init__(self, backend: str = "auto", shader_dir: Path = SHADER_DIR, wake: Callable[[], None] = lambda: None):
        """`wake` is called (from a worker thread) when an error view's reference map is ready to be drawn."""
        self.renderer = Renderer(backend=backend, shader_dir=shader_dir)
        self.shader_dir = shader_dir
        self.drawers = Drawers(self.renderer, shader_dir, wake)
        self.canvas = OffscreenCanvas(self.ctx)
        self.overlay_error: str | None = None
        self._overlays_tried = False

    @property
    def ctx(self) -> moderngl.Context:
        return self.renderer.ctx

    def _overlays(self) -> None:
        """The wireframe/normals programs, built on first use; `overlay_error` says why W and N draw nothing."""
        if not self._overlays_tried:
            self._overlays_tried = True
            error = self.drawers.build_overlays()
            self.overlay_error = None if error is None else str(error)

    def draw(self, scene: Scene, state: ViewState, size: tuple[int, int]) -> np.ndarray:
        """The picture as uint8 (H, W, 3), row 0 at the top: `scene` (already `session.shown()`) in the state's
        layout and overlays (the error view's colours are 8-bit already: no gamma)."""
        self.renderer.make_current()
        if state.wireframe or state.normals:
            self._overlays()
        self.canvas.resize(size)
        if state.error is not None:  # the error view's colours are 8-bit already
            self.canvas.gamma, self.canvas.dtype = None, "rgba8"
        else:  # edited shaders: float32, so a NaN shows magenta
            self.canvas.gamma = scene.render.gamma
            self.canvas.dtype = eight_bit_target(scene.render.gamma, self.shader_dir)
        draw_view(self.drawers, scene, state, self.canvas.target())
        self.canvas.present()
        return self.canvas.image

    def switch_shaders(self, folder: Path, needed: list[tuple[str, Features]]) -> ShaderError | None:
        """Draw with the programs of `folder` from now on (`needed`: what the state draws), or, when one does not
        build, keep the last good ones and return why."""
        self.renderer.make_current()
        fresh = Renderer(ctx=self.ctx, shader_dir=folder, resources=self.drawers.resources)
        try:
            for mode, features in needed:
                fresh.program(mode, features)
        except ShaderError as exc:
            fresh.release()
            self.drawers.renderer.forget_failures()
            return exc
        if self.drawers.renderer is self.renderer:  # it made the context: keep it, drop only its programs
            self.renderer.clear_programs()
            self.drawers.renderer = fresh
        else:
            self.drawers.replace_renderer(fresh)
        self.drawers.shader_dir = self.shader_dir = folder
        self.drawers.edited = True
        self._overlays_tried = False
        return None

    def error_map_arrived(self) -> bool:
        """Whether a reference map computed off the thread arrived since the last call (draw again)."""
        return self.drawers.errors.poll()

    def release(self) -> None:
        self.renderer.make_current()
        self.canvas.release()
        drew_with = self.drawers.renderer
        self.drawers.release()
        if drew_with is not self.renderer:
            self.renderer.release()
