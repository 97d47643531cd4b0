"""Dear ImGui's draw lists drawn with moderngl (the window's panel, HUD and markers).

imgui-bundle's own OpenGL backend needs PyOpenGL; this is the same few steps on the lab's moderngl
context: the font atlas and any other ImGui texture (ImGui ≥ 1.92 asks the renderer to create, update and
destroy them), one vertex and index buffer, scissored indexed draws with alpha blending. It draws into any
framebuffer, so tests can draw the panel offscreen. The shaders are the shipped `shaders/panel.*`, not the
`--shaders` folder: the panel is the lab's own interface, and a broken edit must not take the controls away.
"""

from __future__ import annotations

import ctypes

import moderngl
import numpy as np

from ..paths import SHADER_DIR
from ..shader_source import StageSource, compose
from ..gpu.renderer import compile_program

PANEL_BINDING = 5
"""Uniform block binding of the Panel block (0-2 the lab's programs, 3-4 the error view)."""
ATLAS_UNIT = 0
_FORMAT = "2f 2f 4f1"
"""ImDrawVert: position, uv, colour as four normalized bytes (imgui.VERTEX_SIZE = 20)."""


def pixels_to_clip(width: float, height: float) -> np.ndarray:
    """Column-major orthographic projection from window pixels (0, 0 top left) to clip space."""
    return np.array([[2.0 / width, 0, 0, 0], [0, -2.0 / height, 0, 0], [0, 0, -1.0, 0], [-1.0, 1.0, 0, 1.0]], "f4")


def scissor_box(clip: tuple[float, float, float, float], scale: tuple[float, float],
                fb_height: int) -> tuple[int, int, int, int]:
    """An ImGui clip rectangle (x0, y0, x1, y1 in window units, y down) as a GL scissor box in framebuffer pixels."""
    x0, y0, x1, y1 = clip[0] * scale[0], clip[1] * scale[1], clip[2] * scale[0], clip[3] * scale[1]
    return int(x0), int(fb_height - y1), int(x1 - x0), int(y1 - y0)


class ImguiRenderer:
    """Draws `imgui.get_draw_data()` into a framebuffer; create it after `imgui.create_context()`."""

    def __init__(self, ctx: moderngl.Context):
        from imgui_bundle import imgui

        self.imgui = imgui
        self.ctx = ctx
        sources = {}
        for stage, name in (("vertex", "panel.vert"), ("fragment", "panel.frag")):
            text, used = compose(SHADER_DIR / name, {}, (SHADER_DIR,))
            sources[stage] = StageSource(stage, text, used)
        self.program = compile_program(ctx, sources)
        self.program["Panel"].binding = PANEL_BINDING
        self.program["atlas"].value = ATLAS_UNIT
        self._block = ctx.buffer(reserve=64)
        self._vbo = ctx.buffer(reserve=imgui.VERTEX_SIZE * 1024, dynamic=True)
        self._ibo = ctx.buffer(reserve=imgui.INDEX_SIZE * 1024, dynamic=True)
        self._vao = ctx.vertex_array(self.program, [(self._vbo, _FORMAT, "in_position", "in_uv", "in_color")],
                                     index_buffer=self._ibo, index_element_size=imgui.INDEX_SIZE)
        self._textures: dict[int, moderngl.Texture] = {}
        io = imgui.get_io()
        io.backend_flags |= imgui.BackendFlags_.renderer_has_textures
        limit = ctx.info["GL_MAX_TEXTURE_SIZE"]
        imgui.get_platform_io().renderer_texture_max_width = limit
        imgui.get_platform_io().renderer_texture_max_height = limit

    # -- textures (ImGui >= 1.92: the renderer owns them) ------------------------------------------

    def _update_textures(self) -> None:
        status = self.imgui.ImTextureStatus
        for tex in self.imgui.get_platform_io().textures:
            if tex.status == status.want_create or tex.status == status.want_updates:
                pixels = np.ascontiguousarray(tex.get_pixels_array())
                texture = self._textures.get(tex.tex_id) if tex.status == status.want_updates else None
                if texture is None:
                    texture = self.ctx.texture((tex.width, tex.height), 4, pixels.tobytes())
                    texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
                    texture.repeat_x = texture.repeat_y = False
                    self._textures[texture.glo] = texture
                    tex.set_tex_id(texture.glo)
                else:
                    texture.write(pixels.tobytes())
                tex.status = status.ok
            elif tex.status == status.want_destroy:
                texture = self._textures.pop(tex.tex_id, None)
                if texture is not None:
                    texture.release()
                tex.set_tex_id(0)
                tex.status = status.destroyed

    # -- drawing ----------------------------------------------------------------------------------

    def _upload(self, buffer: moderngl.Buffer, address: int, size: int) -> None:
        if buffer.size < size:
            buffer.orphan(max(size, 2 * buffer.size))
        buffer.write(ctypes.string_at(address, size))

    def render(self, draw_data, target: moderngl.Framebuffer, fb_size: tuple[int, int]) -> None:
        """Draw the lists over what `target` holds; `fb_size` in pixels, the display size in window units."""
        imgui = self.imgui
        self._update_textures()
        width, height = draw_data.display_size.x, draw_data.display_size.y
        if width <= 0 or height <= 0 or fb_size[0] <= 0 or fb_size[1] <= 0:
            return
        scale = (fb_size[0] / width, fb_size[1] / height)
        ctx = self.ctx
        target.use()
        target.viewport = (0, 0, *fb_size)
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = (moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA, moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA)
        self._block.write(pixels_to_clip(width, height).tobytes())
        self._block.bind_to_uniform_block(PANEL_BINDING)
        try:
            for commands in draw_data.cmd_lists:
                self._upload(self._vbo, commands.vtx_buffer.data_address(),
                             commands.vtx_buffer.size() * imgui.VERTEX_SIZE)
                self._upload(self._ibo, commands.idx_buffer.data_address(),
                             commands.idx_buffer.size() * imgui.INDEX_SIZE)
                for command in commands.cmd_buffer:
                    texture = self._textures.get(command.tex_ref.get_tex_id())
                    if texture is None or command.elem_count == 0:
                        continue
                    box = scissor_box(tuple(command.clip_rect), scale, fb_size[1])
                    if box[2] <= 0 or box[3] <= 0:
                        continue
                    texture.use(location=ATLAS_UNIT)
                    ctx.scissor = box
                    self._vao.render(moderngl.TRIANGLES, vertices=command.elem_count, first=command.idx_offset)
        finally:
            ctx.scissor = None
            ctx.disable(moderngl.BLEND)

    def release(self) -> None:
        for texture in self._textures.values():
            texture.release()
        self._textures.clear()
        for obj in (self._vao, self._vbo, self._ibo, self._block, self.program):
            obj.release()
