"""The window's own GLSL programs: wireframe and normals overlays, and the gamma pass.

They are built from `shaders/overlay*` with the same include machinery as the lit programs, and read
the same Camera and Object blocks (`blocks.glsl`, packed by `gpu.blocks`), so an overlay sits exactly
on the surface the lit program drew. Normals are the ones in use, as the mode's registry entry names
them: face normals computed as flat.geom computes them, or the mesh's vertex normals through the
normal matrix.
"""

from __future__ import annotations

from pathlib import Path

import moderngl
import numpy as np

from ..draw_list import DrawItem, DrawList
from ..gpu.blocks import pack_camera, pack_object, write_fresh
from ..gpu.mesh_buffers import GpuMesh, MeshBuffers
from ..gpu.renderer import compile_program
from ..modes import mode as mode_entry
from ..shader_abi import CAMERA_BINDING, OBJECT_BINDING
from ..shader_source import stage_sources

PROGRAMS: dict[str, dict[str, str]] = {
    "wire": {"vertex": "overlay.vert", "geometry": "overlay_wire.geom", "fragment": "overlay.frag"},
    "face_normals": {"vertex": "overlay.vert", "geometry": "overlay_face_normals.geom", "fragment": "overlay.frag"},
    "vertex_normals": {"vertex": "overlay.vert", "geometry": "overlay_vertex_normals.geom", "fragment": "overlay.frag"},
    "gamma": {"vertex": "overlay_gamma.vert", "fragment": "overlay_gamma.frag"},
}
WIRE_COLOR = (0.95, 0.95, 0.95)
NORMAL_COLOR = (1.0, 0.75, 0.1)
NORMAL_LENGTH = 0.06
"""Normals are drawn this fraction of the object's bounding-box diagonal long (in eye space)."""
DEPTH_BIAS = 2e-4


def normal_length(item: DrawItem) -> float:
    """Eye-space length of the drawn normals: a fixed fraction of the object's size on screen."""
    v = item.mesh.vertices
    diagonal = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
    scale = abs(float(np.linalg.det(item.modelview[:3, :3]))) ** (1.0 / 3.0)
    return NORMAL_LENGTH * diagonal * scale


class Overlay:
    """Compiles all overlay programs up front (raising `ShaderError`), so a reload swaps in a whole set or none."""

    def __init__(self, ctx: moderngl.Context, shader_dir: Path):
        self.ctx = ctx
        self.programs: dict[str, moderngl.Program] = {}
        try:
            for name, files in PROGRAMS.items():
                prog = compile_program(ctx, stage_sources(files, shader_dir))
                for block, binding in (("Camera", CAMERA_BINDING), ("Object", OBJECT_BINDING)):
                    if block in prog:
                        prog[block].binding = binding
                self.programs[name] = prog
        except BaseException:
            self._release_programs()
            raise
        self._camera = ctx.buffer(reserve=64)
        self._object = ctx.buffer(reserve=256)
        self._meshes = MeshBuffers(ctx)
        self._empty = ctx.vertex_array(self.programs["gamma"], [])
        self._texture: moderngl.Texture | None = None
        self._depth: moderngl.Renderbuffer | None = None
        self._fbo: moderngl.Framebuffer | None = None

    # -- wireframe and normals ------------------------------------------------------------------

    def _vao(self, bufs: GpuMesh, name: str) -> moderngl.VertexArray:
        vao = bufs.vaos.get(name)
        if vao is None:
            prog = self.programs[name]
            layout = "3f 3f" if "in_normal" in prog else "3f 12x"
            attrs = ["in_position", "in_normal"] if "in_normal" in prog else ["in_position"]
            indexed = name != "vertex_normals"
            vao = self.ctx.vertex_array(prog, [(bufs.vbo, layout, *attrs)],
                                        index_buffer=bufs.ibo if indexed else None, index_element_size=4)
            bufs.vaos[name] = vao
        return vao

    def draw(self, frame: DrawList, target: moderngl.Framebuffer, viewport: tuple[int, int, int, int],
             wireframe: bool, normals: bool) -> None:
        """Draw the chosen overlays over a frame already drawn into `target` at `viewport`."""
        passes = (["wire"] if wireframe else []) + (
            [f"{mode_entry(frame.mode).overlay_normals}_normals"] if normals else [])
        if not passes:
            return
        target.use()
        target.viewport = viewport
        self.ctx.enable(moderngl.DEPTH_TEST)
        self.ctx.disable(moderngl.CULL_FACE)
        self.ctx.depth_func = "<="
        write_fresh(self._camera, pack_camera(frame.projection))
        self._camera.bind_to_uniform_block(CAMERA_BINDING)
        self._object.bind_to_uniform_block(OBJECT_BINDING)
        for item in frame.items:
            write_fresh(self._object, pack_object(item))
            bufs = self._meshes.get(item.mesh)
            for name in passes:
                prog = self.programs[name]
                prog["overlay_color"].value = WIRE_COLOR if name == "wire" else NORMAL_COLOR
                prog["depth_bias"].value = DEPTH_BIAS
                prog["cull_back"].value = item.cull_back
                if name != "wire":
                    prog["normal_length"].value = normal_length(item)
                vao = self._vao(bufs, name)
                vao.render(moderngl.POINTS if name == "vertex_normals" else moderngl.TRIANGLES)
        self.ctx.depth_func = "<"

    # -- gamma ----------------------------------------------------------------------------------

    def radiance_target(self, size: tuple[int, int]) -> moderngl.Framebuffer:
        """A float32 colour texture with depth, for scenes whose image needs the gamma pass."""
        if self._fbo is None or self._texture is None or self._texture.size != size:
            self._release_target()
            self._texture = self.ctx.texture(size, 4, dtype="f4")
            self._texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
            self._depth = self.ctx.depth_renderbuffer(size)
            self._fbo = self.ctx.framebuffer(color_attachments=[self._texture], depth_attachment=self._depth)
        return self._fbo

    def present_gamma(self, screen: moderngl.Framebuffer, gamma: float) -> None:
        """Write clamp(R, 0, 1)^(1/gamma) of the radiance target to the screen."""
        assert self._texture is not None
        screen.use()
        screen.viewport = (0, 0, *self._texture.size)
        self.ctx.disable(moderngl.DEPTH_TEST)
        self.ctx.disable(moderngl.CULL_FACE)
        prog = self.programs["gamma"]
        prog["inverse_gamma"].value = 1.0 / gamma
        self._texture.use(location=0)
        prog["radiance"].value = 0
        self._empty.render(moderngl.TRIANGLES, vertices=3)

    # -- lifetime -------------------------------------------------------------------------------

    def _release_target(self) -> None:
        for obj in (self._fbo, self._texture, self._depth):
            if obj is not None:
                obj.release()
        self._fbo = self._texture = self._depth = None

    def _release_programs(self) -> None:
        for prog in self.programs.values():
            prog.release()
        self.programs.clear()

    def release(self) -> None:
        self._meshes.release()
        self._release_target()
        self._empty.release()
        for buf in (self._camera, self._object):
            buf.release()
        self._release_programs()
