"""The wireframe and normals overlays (W, N): GLSL programs drawn over the image a `Renderer` drew.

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
from ..gpu.blocks import pack_camera, pack_object
from ..gpu.mesh_buffers import GpuMesh
from ..gpu.resources import GpuResources
from ..modes import mode as mode_entry
from ..shader_source import stage_sources

PROGRAMS: dict[str, dict[str, str]] = {
    "wire": {"vertex": "overlay.vert", "geometry": "overlay_wire.geom", "fragment": "overlay.frag"},
    "face_normals": {"vertex": "overlay.vert", "geometry": "overlay_face_normals.geom", "fragment": "overlay.frag"},
    "vertex_normals": {"vertex": "overlay.vert", "geometry": "overlay_vertex_normals.geom", "fragment": "overlay.frag"},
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
    """Holds all overlay programs from the start (raising `ShaderError`), so a reload swaps in a whole set or
    none. The meshes, blocks and programs are the context's `GpuResources`, those the lit programs drew with: a
    reload that left the overlay files alone builds nothing."""

    def __init__(self, resources: GpuResources, shader_dir: Path):
        self.ctx = resources.ctx
        self.resources = resources
        self.programs: dict[str, moderngl.Program] = {}
        try:
            for name, files in PROGRAMS.items():
                self.programs[name] = resources.programs.hold(stage_sources(files, shader_dir))
        except BaseException:
            self._release_programs()
            raise

    def _vao(self, bufs: GpuMesh, name: str) -> moderngl.VertexArray:
        prog = self.programs[name]
        vao = bufs.vaos.get(prog.glo)
        if vao is None:
            layout = "3f 3f" if "in_normal" in prog else "3f 12x"
            attrs = ["in_position", "in_normal"] if "in_normal" in prog else ["in_position"]
            indexed = name != "vertex_normals"
            vao = self.ctx.vertex_array(prog, [(bufs.vbo, layout, *attrs)],
                                        index_buffer=bufs.ibo if indexed else None, index_element_size=4)
            bufs.vaos[prog.glo] = vao
        return vao

    def draw(self, draw_list: DrawList, target: moderngl.Framebuffer, viewport: tuple[int, int, int, int],
             wireframe: bool, normals: bool) -> None:
        """Draw the chosen overlays of `draw_list` over its image, already drawn into `target` at `viewport`."""
        passes = (["wire"] if wireframe else []) + (
            [f"{mode_entry(draw_list.mode).overlay_normals}_normals"] if normals else [])
        if not passes:
            return
        target.use()
        target.viewport = viewport
        self.ctx.enable(moderngl.DEPTH_TEST)
        self.ctx.disable(moderngl.CULL_FACE)
        self.ctx.depth_func = "<="
        res = self.resources
        res.camera.write_for(draw_list.projection, pack_camera)
        for item in draw_list.items:
            res.object.write(pack_object(item))
            bufs = res.meshes.get(item.mesh)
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

    def _release_programs(self) -> None:
        for prog in self.programs.values():
            prog.release()
        self.programs.clear()

    def release(self) -> None:
        self._release_programs()
