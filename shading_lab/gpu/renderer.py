"""The GPU renderer: programs composed from the scene's features and built once (`GpuResources`, shared with the
other drawers of its context, as the meshes are); float32 images in a `RenderTarget`.

One `Renderer` holds one context and renders any number of images, scenes and modes. Caches are
bounded (least recently used are released), so long sessions keep their memory flat.
"""

from __future__ import annotations

import os
from collections import OrderedDict
from pathlib import Path

import moderngl
import numpy as np

from ..draw_list import DrawItem, DrawList, prepare
from ..errors import ArgumentError, ContextError, ShaderError
from ..features import Features
from ..modes import POSITION, mode as mode_entry
from ..paths import SHADER_DIR
from ..scene import Scene
from ..shader_source import ProgramKey, StageSource, program_key, program_sources
from .blocks import pack_camera, pack_lights, pack_object
from .context import check_same_process, create_context
from .mesh_buffers import GpuMesh
from .resources import GpuResources
from .target import DTYPES as TARGETS, RenderTarget, TargetSlot

MAX_NAMES = 64
"""(mode, features) whose composed text a renderer keeps (the programs themselves are `GpuResources.programs`)."""


def eight_bit_target(gamma: float | None, shader_dir: Path = SHADER_DIR) -> str:
    """The headless target for 8-bit output: "rgba8" (GL's own clamp and round) only without a gamma and with the
    shipped shaders. An edited shader may write NaN, which an 8-bit target hides; float32 keeps it, so that
    `read_rgb8` counts it and `to_8bit` draws it magenta (the rule of `nonfinite`)."""
    shipped = Path(shader_dir).resolve() == SHADER_DIR.resolve()
    return "rgba8" if gamma is None and shipped else "float32"


class Renderer:
    """Renders scenes headless (or into a given framebuffer) with the lab's GLSL programs."""

    def __init__(self, backend: str = "auto", ctx: moderngl.Context | None = None, shader_dir: Path = SHADER_DIR,
                 target: str = "float32", resources: GpuResources | None = None):
        """`target` is the headless imagebuffer: "float32" keeps unclamped radiance (NPY, comparisons, studies);
        "rgba8" is what a PNG needs, clamped and rounded by GL on write, and costs a quarter of the bandwidth.
        `resources`: the meshes and blocks of `ctx` that other drawers share (default: the renderer's own)."""
        if not isinstance(target, str) or target not in TARGETS:
            raise ArgumentError(f"Renderer(target={target!r}): one of {', '.join(map(repr, TARGETS))} was expected.")
        if not isinstance(shader_dir, (str, os.PathLike)):
            raise ArgumentError(f"Renderer(shader_dir={shader_dir!r}): the path of a folder of GLSL (a copy of "
                                "shaders/) was expected.")
        self._released = False
        self.target = target
        self._pid = os.getpid()
        if ctx is None:
            self.ctx, self.backend = create_context(backend)
            self._owns_ctx = True
        else:
            self.ctx, self.backend, self._owns_ctx = ctx, "window", False
        self.shader_dir = Path(shader_dir)
        self.nonfinite_pixels = 0
        """NaN or Inf pixels that `read_rgb8` has drawn magenta so far (`nonfinite`)."""
        self._sources: OrderedDict[ProgramKey, dict[str, StageSource] | str] = OrderedDict()
        """Each program's composed stages, or the message of its failure."""
        self._owns_resources = resources is None
        self.resources = resources if resources is not None else GpuResources(self.ctx)
        self._meshes = self.resources.meshes
        self._slot = TargetSlot(self.ctx)

    def _check_alive(self) -> None:
        if self._released:
            raise ContextError("this Renderer has been released (release(), or the end of its 'with' block): its "
                               "OpenGL context and objects are gone, so it cannot draw, read or compile any more; "
                               "a new Renderer() was expected.")

    @property
    def renderer_string(self) -> str:
        self._check_alive()
        return f"{self.ctx.info['GL_RENDERER']} / {self.ctx.info['GL_VERSION']} ({self.backend})"

    # -- programs -----------------------------------------------------------------------------

    def program(self, mode: str, features: Features) -> moderngl.Program:
        """The program for a mode and feature set: composed from the renderer's folder on first use, built (or
        found built by another drawer) in the context's `ProgramCache`. Ask for each draw; do not keep it.

        The composed text is kept, so a frame reads no file. A program that failed to compose or build raises
        the same `ShaderError` again, without reading or compiling anything, until `clear_programs()` or
        `forget_failures()` (the shader files changed): moderngl 5.13 leaks the program and the stages compiled
        before a stage that fails, and a window asks for the same broken program on every frame."""
        self._check_alive()
        key = program_key(mode, features)
        sources = self._sources.get(key)
        if sources is None:
            try:
                sources = program_sources(mode, features, self.shader_dir)
            except ShaderError as exc:
                sources = str(exc)
            self._sources[key] = sources
            while len(self._sources) > MAX_NAMES:
                self._sources.popitem(last=False)
        else:
            self._sources.move_to_end(key)
        if isinstance(sources, str):
            raise ShaderError(sources)
        try:
            return self.resources.programs.get(sources)
        except ShaderError as exc:
            self._sources[key] = str(exc)
            raise

    def forget_failures(self) -> None:
        """Let programs that failed be composed from the files and tried again (the shader files changed)."""
        for key in [k for k, v in self._sources.items() if isinstance(v, str)]:
            del self._sources[key]

    def clear_programs(self) -> None:
        """Forget the composed text of every program and every failure (the shader files changed): each is read
        again on its next use. The built programs stay in the context's cache, for the text they are."""
        self._sources.clear()

    # -- meshes ---------------------------------------------------------------------------------

    def _vao(self, gm: GpuMesh, prog: moderngl.Program, mode: str) -> moderngl.VertexArray:
        vao = gm.vaos.get(prog.glo)
        if vao is None:
            if mode_entry(mode).layout == POSITION or "in_normal" not in prog:
                layout = [(gm.vbo, "3f 12x", "in_position")]
            else:
                layout = [(gm.vbo, "3f 3f", "in_position", "in_normal")]
            vao = self.ctx.vertex_array(prog, layout, index_buffer=gm.ibo, index_element_size=4)
            gm.vaos[prog.glo] = vao
        return vao

    # -- drawing --------------------------------------------------------------------------------

    def hand_over_resources(self) -> GpuResources:
        """The renderer's `GpuResources`, from now on the caller's to release (they outlive this renderer, for
        the renderers of reloaded shaders that share them)."""
        self._owns_resources = False
        return self.resources

    def _target(self, size: tuple[int, int]) -> moderngl.Framebuffer:
        return self._slot.get(size, self.target).fbo

    @property
    def size(self) -> tuple[int, int] | None:
        """The size of the last headless image (None before the first)."""
        return None if self._slot.target is None else self._slot.target.size

    @property
    def headless_target(self) -> RenderTarget | None:
        """The renderer's own target, holding the last headless image."""
        return self._slot.target

    def make_current(self) -> None:
        """Make this renderer's own headless context current: several may live in one process (EGL and OSMesa
        renderers side by side, a short-lived one beside a long-lived one), and GL calls go to the current one."""
        self._check_alive()
        check_same_process(self._pid, self.backend)
        if self._owns_ctx:
            self.ctx.__enter__()

    def draw(self, draw_list: DrawList, fbo: moderngl.Framebuffer | None = None,
             viewport: tuple[int, int, int, int] | None = None, clear: bool = True) -> None:
        """Draw `draw_list` into `fbo` (default: the renderer's own float32 target)."""
        if not isinstance(draw_list, DrawList):
            raise ArgumentError(f"draw() takes a DrawList (prepare(scene, mode=...)), not {type(draw_list).__name__}; "
                                "render(scene) draws a Scene.")
        self.make_current()
        ctx = self.ctx
        target = fbo if fbo is not None else self._target(draw_list.size)
        target.use()
        target.viewport = viewport or (0, 0, *draw_list.size)
        if clear:
            if viewport is not None:
                target.scissor = viewport
            target.clear(*draw_list.scene.render.background, 1.0, depth=1.0)
            target.scissor = None
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.depth_func = "<"
        ctx.front_face = "ccw"
        ctx.cull_face = "back"
        prog = self.program(draw_list.mode, draw_list.features)
        res = self.resources
        res.camera.write_for(draw_list.projection, pack_camera)
        res.lights.write(pack_lights(draw_list))
        for item in draw_list.items:
            self._draw_item(item, prog, draw_list.mode)

    def _draw_item(self, item: DrawItem, prog: moderngl.Program, mode: str) -> None:
        if item.cull_back:
            self.ctx.enable(moderngl.CULL_FACE)
        else:
            self.ctx.disable(moderngl.CULL_FACE)
        self.resources.object.write(pack_object(item))
        self._vao(self._meshes.get(item.mesh), prog, mode).render(moderngl.TRIANGLES)

    def read(self) -> np.ndarray:
        """The last headless image as float32 (H, W, 3) radiance, row 0 at the top (quantized for "rgba8").

        The array is a strided view of a fresh RGBA buffer (nothing else holds it), not a contiguous copy."""
        return self._headless().read_radiance()

    def read_rgb8(self, gamma: float | None = None) -> np.ndarray:
        """The last headless image as uint8 (H, W, 3), row 0 at the top: round(clamp(R)^(1/gamma) · 255)."""
        target = self._headless()
        if target.dtype == "rgba8":
            return target.read_rgb8(gamma)
        from ..image import to_8bit
        from ..nonfinite import count

        image = target.read_radiance()
        self.nonfinite_pixels += count(image)
        return to_8bit(image, gamma)

    def _headless(self) -> RenderTarget:
        self.make_current()
        if self._slot.target is None:
            raise ContextError("this Renderer has drawn no headless image yet, so there is nothing to read; "
                               "draw(draw_list) (without an fbo) or render(scene) was expected first.")
        return self._slot.target

    def render(self, scene: Scene, mode: str | None = None, specular: str | None = None,
               size: tuple[int, int] | None = None) -> np.ndarray:
        """Render a scene and return float32 (H, W, 3) radiance, row 0 at the top."""
        self.resources.begin_frame()
        self.draw(prepare(scene, mode=mode, specular=specular, size=size))
        return self.read()

    def gl_object_count(self) -> int:
        """How many GL objects this renderer holds (its framebuffer parts; and programs, buffers and VAOs, when
        its `GpuResources` are its own)."""
        shared = self.resources.gl_object_count() if self._owns_resources else 0
        return self._slot.count() + shared

    def release(self) -> None:
        """Release every GL object, and the context if this renderer made it. Releasing again does nothing; any
        other use afterwards raises `ContextError` saying the renderer was released."""
        if self._released:
            return
        self.make_current()
        self.clear_programs()
        self._slot.release()
        if self._owns_resources:
            self.resources.release()
        if self._owns_ctx:
            self.ctx.release()
        self._released = True

    def __enter__(self) -> "Renderer":
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()
