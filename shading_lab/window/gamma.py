"""The gamma pass: a scene with a display gamma (or drawn by edited shaders) is drawn as float32 radiance into a
texture, then written to an 8-bit target as clamp(R, 0, 1)^(1/gamma) by shaders/overlay_gamma.* (the PNG writer's
rule, on the GPU, NaN and Inf drawn in `nonfinite.MARK` as `image.to_8bit` draws them)."""

from __future__ import annotations

from pathlib import Path

import moderngl

from ..gpu.resources import GpuResources
from ..gpu.target import RenderTarget, TargetSlot
from ..nonfinite import MARK
from ..shader_source import stage_sources

FILES = {"vertex": "overlay_gamma.vert", "fragment": "overlay_gamma.frag"}


class GammaPass:
    """The radiance texture a gamma scene is drawn into, and the pass that writes it to the screen."""

    def __init__(self, resources: GpuResources, shader_dir: Path):
        self.ctx = ctx = resources.ctx
        self.program = resources.programs.hold(stage_sources(FILES, shader_dir))
        self._empty = ctx.vertex_array(self.program, [])
        self._slot = TargetSlot(ctx, texture=True)

    def radiance_target(self, size: tuple[int, int]) -> RenderTarget:
        """A float32 colour texture with depth, of `size`, kept while the size stays."""
        return self._slot.get(size, "float32")

    def present(self, target: RenderTarget, gamma: float, area: tuple[int, int, int, int] | None = None) -> None:
        """Write clamp(R, 0, 1)^(1/gamma) of the radiance target over all of `target` (or its `area` only)."""
        source = self._slot.target
        assert source is not None
        target.use((0, 0, *source.size))
        target.fbo.scissor = area
        self.ctx.disable(moderngl.DEPTH_TEST)
        self.ctx.disable(moderngl.CULL_FACE)
        self.program["inverse_gamma"].value = 1.0 / gamma
        self.program["nonfinite_mark"].value = tuple(c / 255 for c in MARK)
        source.colour.use(location=0)
        self.program["radiance"].value = 0
        self._empty.render(moderngl.TRIANGLES, vertices=3)
        target.fbo.scissor = None

    def release(self) -> None:
        self._slot.release()
        self._empty.release()
        self.program.release()
