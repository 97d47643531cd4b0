"""The error view at the window's frame rate: both images, their difference and the heatmap stay on the GPU.

Per frame: the mode and the target (the exact surfaces of shaders/exact.frag, or per-pixel Phong) are drawn into
float32 textures on the sentinel clear value, and shaders/error_map.frag turns each pixel into its heatmap colour
and its share of the figures. Only the heatmap (RGBA8, or nothing when the caller draws the texture itself) and
one float32 image of per-pixel sums come back, so NumPy adds up RMSE, max and the silhouette mismatch without a
gather or a sort. The per-pixel definition is `metrics.signed_difference_8bit`'s, evaluated in float32
(tests hold the two to each other); the headless command and the study use `errormap`, float64 throughout.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import moderngl
import numpy as np

from ..compare import SENTINEL
from ..frame import Frame
from ..gpu.blocks import pack_block
from ..gpu.renderer import Renderer, compile_program
from ..paths import SHADER_DIR
from ..shader_source import StageSource, compose
from . import DEFAULT_SCALE
from .exact import ExactSurfaces
from .heatmap import COLOR_BACKGROUND, COLOR_MODE_ONLY, COLOR_TARGET_ONLY, colour_scale

ERROR_VIEW = (("settings", "vec4"), ("background_color", "vec4"), ("mode_only_color", "vec4"),
              ("target_only_color", "vec4"))
"""The std140 members of error_map.frag's ErrorView block."""
ERROR_VIEW_BINDING = 4
LIVE_TARGETS = ("truth", "phong")
"""What the live view can measure against at the frame rate (the float64 reference cannot be)."""


@dataclass(frozen=True)
class LiveFigures:
    """What the live view shows beside the map: RMSE and max of |Δ| in 8-bit levels, silhouette mismatch."""

    rmse_8bit: float
    max_8bit: float
    compared_pixels: int
    silhouette_mismatch: int


def _rgba(colour: tuple[int, int, int]) -> np.ndarray:
    return np.array([*colour, 255]) / 255.0


class LiveErrorView:
    """Error maps of frames drawn with `renderer` (headless or on a window's context), on the GPU."""

    def __init__(self, renderer: Renderer, shader_dir: Path = SHADER_DIR):
        self.renderer = renderer
        renderer.make_current()
        self.ctx: moderngl.Context = renderer.ctx
        self.exact = ExactSurfaces(renderer, shader_dir)
        sources = {}
        for stage, name in (("vertex", "fullscreen.vert"), ("fragment", "error_map.frag")):
            text, files = compose(shader_dir / name, {}, (shader_dir,))
            sources[stage] = StageSource(stage, text, files)
        self.program = compile_program(self.ctx, sources)
        self.program["ErrorView"].binding = ERROR_VIEW_BINDING
        for unit, name in enumerate(("mode_image", "target_image", "colour_scale")):
            self.program[name].value = unit
        self._vao = self.ctx.vertex_array(self.program, [])
        lut = colour_scale()
        self._scale = self.ctx.texture((len(lut), 1), 4, np.concatenate([lut, np.full((len(lut), 1), 255, np.uint8)],
                                                                        axis=1).tobytes())
        self._block = self.ctx.buffer(reserve=len(pack_block(ERROR_VIEW, self._settings(DEFAULT_SCALE, None))))
        self._size: tuple[int, int] | None = None
        self._parts: list = []

    @staticmethod
    def _settings(scale: float, gamma: float | None) -> dict:
        return {"settings": np.array([scale, 1.0 / gamma if gamma else 1.0, SENTINEL, 0.0]),
                "background_color": _rgba(COLOR_BACKGROUND), "mode_only_color": _rgba(COLOR_MODE_ONLY),
                "target_only_color": _rgba(COLOR_TARGET_ONLY)}

    def _targets(self, size: tuple[int, int]) -> None:
        if self._size == size:
            return
        self._release_targets()
        ctx = self.ctx
        self.mode_texture = ctx.texture(size, 4, dtype="f4")
        self.target_texture = ctx.texture(size, 4, dtype="f4")
        self.heatmap_texture = ctx.texture(size, 4)
        self.figures_texture = ctx.texture(size, 4, dtype="f4")
        depths = [ctx.depth_renderbuffer(size), ctx.depth_renderbuffer(size)]
        self.mode_fbo = ctx.framebuffer([self.mode_texture], depths[0])
        self.target_fbo = ctx.framebuffer([self.target_texture], depths[1])
        self.map_fbo = ctx.framebuffer([self.heatmap_texture, self.figures_texture])
        for texture in (self.mode_texture, self.target_texture):
            texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self._parts = [self.mode_fbo, self.target_fbo, self.map_fbo, self.mode_texture, self.target_texture,
                       self.heatmap_texture, self.figures_texture, *depths]
        self._size = size

    def draw(self, frame: Frame, target: str = "truth", scale: float = DEFAULT_SCALE) -> None:
        """Draw the mode, its target and the map into this view's textures (`heatmap_texture` holds the picture)."""
        if target not in LIVE_TARGETS:
            raise ValueError(f"the live error view measures against {LIVE_TARGETS}, not {target!r}")
        self.renderer.make_current()
        self._targets(frame.size)
        probe = dataclasses.replace(frame, scene=frame.scene.with_render(background=(SENTINEL,) * 3))
        self.renderer.draw(probe, fbo=self.mode_fbo)
        if target == "truth":
            self.exact.draw(probe, self.target_fbo)
        else:
            self.renderer.draw(dataclasses.replace(probe, mode="phong"), fbo=self.target_fbo)
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        self.map_fbo.use()
        self.map_fbo.viewport = (0, 0, *frame.size)
        self._block.write(pack_block(ERROR_VIEW, self._settings(scale, frame.scene.render.gamma)))
        self._block.bind_to_uniform_block(ERROR_VIEW_BINDING)
        for unit, texture in enumerate((self.mode_texture, self.target_texture, self._scale)):
            texture.use(unit)
        self._vao.render(moderngl.TRIANGLES, vertices=3)

    def figures(self) -> LiveFigures:
        """RMSE, max and silhouette mismatch of the last map, summed from its per-pixel figures."""
        self.renderer.make_current()
        w, h = self._size
        data = np.empty((h, w, 4), np.float32)
        self.map_fbo.read_into(data, components=4, attachment=1, dtype="f4")
        compared = int(np.count_nonzero(data[..., 2]))
        squares = float(np.sum(data[..., 0], dtype=np.float64))
        rmse = math.sqrt(squares / (3 * compared)) if compared else math.nan
        largest = float(data[..., 1].max()) if compared else math.nan
        return LiveFigures(rmse, largest, compared, int(np.count_nonzero(data[..., 3])))

    def read_heatmap(self) -> np.ndarray:
        """The last heatmap as uint8 (H, W, 3), row 0 at the top."""
        self.renderer.make_current()
        w, h = self._size
        data = np.empty((h, w, 4), np.uint8)
        self.map_fbo.read_into(data, components=4, attachment=0)
        return data[::-1, :, :3]

    def _release_targets(self) -> None:
        for part in self._parts:
            part.release()
        self._parts, self._size = [], None

    def release(self) -> None:
        self.renderer.make_current()
        self._release_targets()
        self.exact.release()
        for thing in (self._vao, self.program, self._scale, self._block):
            thing.release()
