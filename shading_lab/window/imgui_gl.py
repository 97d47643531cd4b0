"""Dear ImGui's draw lists drawn with moderngl (the window's panel, HUD and markers).

imgui-bundle's own OpenGL backend needs PyOpenGL; this is the same few steps on the lab's moderngl
context: the font atlas and any other ImGui texture (ImGui ≥ 1.92 asks the renderer to create, update and
destroy them), one vertex and index buffer, scissored indexed draws with alpha blending. It draws into any
framebuffer, so tests can draw the panel offscreen. The shaders are the shipped `shaders/panel.*`, not the
`--shaders` folder: the panel is the lab's own interface, and a broken edit must not take the controls away.

On llvmpipe the panel's cost is its area (some 400 000 blended, textured pixels at 1280 × 720), not its few
draws, so `render(..., cached=True)` (the window's way) keeps the windows' lists drawn in a layer and draws them
again only when their bytes change: a frame in which the panel did not change costs one texel copy of its
rectangle. The lists are drawn into a renderbuffer and copied into the texture the frames sample: on llvmpipe,
sampling a texture that is attached to a framebuffer waits until every queued draw is done (the scene under the
panel included), which cost a 640 × 480 window 3 to 6 ms a frame. The layer holds premultiplied colour (the lists
blended onto transparent black with the usual ImGui blend), which composited with (ONE, ONE_MINUS_SRC_ALPHA)
gives what drawing them over the scene gives, to the rounding of 8 bits. The foreground list (HUD, labels,
markers: small, and changing as the view moves) is drawn straight over the scene every frame.

Where the window's screen keeps its pixels between frames (`glfw_window.keeps_back_buffer`), a frame that drew
nothing over the layer's box and whose lists did not change leaves the panel as the last frame left it:
`render(..., held=True)` copies nothing (`layer_current` says beforehand whether a frame may).
"""

from __future__ import annotations

import ctypes

import moderngl
import numpy as np

from ..gpu.blocks import write_fresh
from ..gpu.programs import ProgramCache
from ..paths import SHADER_DIR
from ..shader_abi import PANEL_BINDING
from ..shader_source import stage_sources

ATLAS_UNIT = 0
FOREGROUND = "##Foreground"
"""ImGui's name for the foreground draw list (drawn over every window)."""
Box = tuple[int, int, int, int]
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


def box_triangles(box: Box, fb_size: tuple[int, int]) -> np.ndarray:
    """float32 (6, 2): a framebuffer box (x, y, w, h; y up) as two triangles in normalized device coordinates."""
    x, y, w, h = box
    x0, x1 = 2.0 * x / fb_size[0] - 1.0, 2.0 * (x + w) / fb_size[0] - 1.0
    y0, y1 = 2.0 * y / fb_size[1] - 1.0, 2.0 * (y + h) / fb_size[1] - 1.0
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y0], [x1, y1], [x0, y1]], np.float32)


def _shipped_program(programs: ProgramCache, vertex: str, fragment: str) -> moderngl.Program:
    return programs.hold(stage_sources({"vertex": vertex, "fragment": fragment}, SHADER_DIR))


class ImguiRenderer:
    """Draws `imgui.get_draw_data()` into a framebuffer; create it after `imgui.create_context()`.

    `programs`: the context's `GpuResources.programs` (default: a cache of the renderer's own)."""

    def __init__(self, ctx: moderngl.Context, programs: ProgramCache | None = None):
        from imgui_bundle import imgui

        self.imgui = imgui
        self.ctx = ctx
        self._own_programs = programs is None
        self.programs = ProgramCache(ctx) if programs is None else programs
        self.program = _shipped_program(self.programs, "panel.vert", "panel.frag")
        self.program["atlas"].value = ATLAS_UNIT
        self._block = ctx.buffer(reserve=64)
        self._vbo = ctx.buffer(reserve=imgui.VERTEX_SIZE * 1024, dynamic=True)
        self._ibo = ctx.buffer(reserve=imgui.INDEX_SIZE * 1024, dynamic=True)
        self._vao = ctx.vertex_array(self.program, [(self._vbo, _FORMAT, "in_position", "in_uv", "in_color")],
                                     index_buffer=self._ibo, index_element_size=imgui.INDEX_SIZE)
        self._textures: dict[int, moderngl.Texture] = {}
        self._texture_version = 0
        self._copy_program = _shipped_program(self.programs, "panel_layer.vert", "panel_layer.frag")
        self._copy_program["layer"].value = ATLAS_UNIT
        self._box_corners = ctx.buffer(reserve=6 * 2 * 4)
        self._copy_vao = ctx.vertex_array(self._copy_program, [(self._box_corners, "2f", "in_ndc")])
        self._layer: moderngl.Texture | None = None
        self._layer_fbo: moderngl.Framebuffer | None = None
        self._layer_key: list | None = None
        self._layer_box: Box | None = None
        self._frame_snapshot: tuple[tuple, list] | None = None
        self._frame_foreground: tuple[tuple, tuple] | None = None
        """This frame's snapshot of the windows' lists, keyed by ImGui's frame count, the size, the scale and the
        textures' version: `layer_current` makes it before `render`, which uses it again."""
        self.layer_version = 0
        """Counts the layer's redraws: a frame that shows the same number shows the same layer."""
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
                self._texture_version += 1
            elif tex.status == status.want_destroy:
                texture = self._textures.pop(tex.tex_id, None)
                if texture is not None:
                    texture.release()
                tex.set_tex_id(0)
                tex.status = status.destroyed

    # -- drawing ----------------------------------------------------------------------------------

    def _upload(self, buffer: moderngl.Buffer, address: int, size: int) -> None:
        write_fresh(buffer, ctypes.string_at(address, size))

    @staticmethod
    def _split(draw_data, fb_size: tuple[int, int]) -> tuple[tuple[float, float], list, list] | None:
        """(pixels per window unit, the windows' lists, the foreground list) of this frame; None for an empty
        display."""
        width, height = draw_data.display_size.x, draw_data.display_size.y
        if width <= 0 or height <= 0 or fb_size[0] <= 0 or fb_size[1] <= 0:
            return None
        lists = list(draw_data.cmd_lists)
        return ((fb_size[0] / width, fb_size[1] / height), [c for c in lists if c._owner_name != FOREGROUND],
                [c for c in lists if c._owner_name == FOREGROUND])

    def foreground(self, draw_data, fb_size: tuple[int, int]) -> tuple[list, Box | None]:
        """What the foreground list draws (to compare with another frame's) and its framebuffer box (GL's y up),
        worked out once for each frame ImGui built."""
        split = self._split(draw_data, fb_size)
        if split is None:
            return [], None
        scale, _, lists = split
        frame = (self.imgui.get_frame_count(), tuple(fb_size), scale)
        if self._frame_foreground is None or self._frame_foreground[0] != frame:
            drawn = self._snapshot(lists, fb_size, scale), self._bounds(lists, scale, fb_size)
            self._frame_foreground = (frame, drawn)
        return self._frame_foreground[1]

    def render(self, draw_data, target: moderngl.Framebuffer, fb_size: tuple[int, int], cached: bool = False,
               held: bool = False, foreground: bool = True) -> None:
        """Draw the lists over what `target` holds; `fb_size` in pixels, the display size in window units.
        `cached`: the windows' lists come from the layer texture, drawn again only when they changed. `held`: the
        target still shows that layer in its box (a screen that keeps its pixels, with nothing drawn over the box
        since): an unchanged layer is then not copied again. `foreground` False: the target still shows this
        frame's foreground list (`damage.KeptDamage`), which is not drawn again."""
        self._update_textures()
        split = self._split(draw_data, fb_size)
        if split is None:
            return
        scale, windows, foreground_lists = split
        lists = foreground_lists if cached else list(draw_data.cmd_lists)
        write_fresh(self._block, pixels_to_clip(draw_data.display_size.x, draw_data.display_size.y).tobytes())
        try:
            if cached:
                self._composite(windows, target, fb_size, scale, held)
            if foreground or not cached:
                self._begin(target, fb_size)
                self._draw(lists, scale, fb_size)
        finally:
            self.ctx.scissor = None
            self.ctx.disable(moderngl.BLEND)

    def _begin(self, target: moderngl.Framebuffer, fb_size: tuple[int, int]) -> None:
        ctx = self.ctx
        target.use()
        target.viewport = (0, 0, *fb_size)
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = (moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA, moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA)
        self._block.bind_to_uniform_block(PANEL_BINDING)

    def _draw(self, lists: list, scale: tuple[float, float], fb_size: tuple[int, int]) -> None:
        imgui = self.imgui
        for commands in lists:
            self._upload(self._vbo, commands.vtx_buffer.data_address(), commands.vtx_buffer.size() * imgui.VERTEX_SIZE)
            self._upload(self._ibo, commands.idx_buffer.data_address(), commands.idx_buffer.size() * imgui.INDEX_SIZE)
            for command in commands.cmd_buffer:
                texture = self._textures.get(command.tex_ref.get_tex_id())
                if texture is None or command.elem_count == 0:
                    continue
                box = scissor_box(tuple(command.clip_rect), scale, fb_size[1])
                if box[2] <= 0 or box[3] <= 0:
                    continue
                texture.use(location=ATLAS_UNIT)
                self.ctx.scissor = box
                self._vao.render(moderngl.TRIANGLES, vertices=command.elem_count, first=command.idx_offset)

    # -- the layer of the windows' lists ----------------------------------------------------------

    def _snapshot(self, lists: list, fb_size: tuple[int, int], scale: tuple[float, float]) -> list:
        """Everything the lists draw, to compare with the layer's: vertices, indices, commands (clip, texture,
        range). Bytes compared as they are: copying and comparing the panel's ~30 KB costs a seventh of hashing
        them."""
        imgui = self.imgui
        out: list = [fb_size, scale, self._texture_version]
        for commands in lists:
            out.append(ctypes.string_at(commands.vtx_buffer.data_address(),
                                        commands.vtx_buffer.size() * imgui.VERTEX_SIZE))
            out.append(ctypes.string_at(commands.idx_buffer.data_address(),
                                        commands.idx_buffer.size() * imgui.INDEX_SIZE))
            out.append([(tuple(c.clip_rect), c.tex_ref.get_tex_id(), c.elem_count, c.idx_offset)
                        for c in commands.cmd_buffer])
        return out

    def _bounds(self, lists: list, scale: tuple[float, float], fb_size: tuple[int, int]) -> Box | None:
        """The framebuffer box (x, y, w, h; GL's y up) around every vertex of the lists, or None for none."""
        lo, hi = np.array([np.inf, np.inf]), np.array([-np.inf, -np.inf])
        for commands in lists:
            n = commands.vtx_buffer.size()
            if n == 0:
                continue
            raw = np.frombuffer(ctypes.string_at(commands.vtx_buffer.data_address(), n * self.imgui.VERTEX_SIZE),
                                np.float32).reshape(n, -1)[:, :2]
            lo, hi = np.minimum(lo, raw.min(axis=0)), np.maximum(hi, raw.max(axis=0))
        if not np.all(np.isfinite(lo)):
            return None
        x0, y0 = max(0, int(np.floor(lo[0] * scale[0]))), max(0, int(np.floor(lo[1] * scale[1])))
        x1, y1 = min(fb_size[0], int(np.ceil(hi[0] * scale[0]))), min(fb_size[1], int(np.ceil(hi[1] * scale[1])))
        if x1 <= x0 or y1 <= y0:
            return None
        return x0, fb_size[1] - y1, x1 - x0, y1 - y0

    def _windows_snapshot(self, lists: list, fb_size: tuple[int, int], scale: tuple[float, float]) -> list:
        """`_snapshot` of this frame's windows' lists, made once a frame."""
        frame = (self.imgui.get_frame_count(), tuple(fb_size), scale, self._texture_version)
        if self._frame_snapshot is None or self._frame_snapshot[0] != frame:
            self._frame_snapshot = (frame, self._snapshot(lists, fb_size, scale))
        return self._frame_snapshot[1]

    def layer_current(self, draw_data, fb_size: tuple[int, int]) -> Box | None:
        """The layer's box when this frame's windows' lists are the ones it holds and copying it needs no blending
        (the panel alone: `_opaque`), else None; asked after `imgui.render()` and before `render`, so that a frame
        can leave the panel a screen kept (`render(..., held=True)`) and draw only beside its box."""
        self._update_textures()
        split = self._split(draw_data, fb_size)
        if self._layer is None or self._layer.size != tuple(fb_size) or split is None:
            return None
        scale, windows, _ = split
        snapshot = self._windows_snapshot(windows, fb_size, scale)
        return self._layer_box if snapshot == self._layer_key and self._opaque(windows) else None

    def shows_layer(self, target: moderngl.Framebuffer) -> bool:
        """Whether `target` holds the layer's pixels in the layer's box (the check, made once, that a screen keeps
        its pixels between frames as `glfw_window.keeps_back_buffer` says)."""
        if self._layer_box is None or self._layer_fbo is None:
            return False
        return target.read(viewport=self._layer_box, components=3) == \
            self._layer_fbo.read(viewport=self._layer_box, components=3)

    def _composite(self, lists: list, target: moderngl.Framebuffer, fb_size: tuple[int, int],
                   scale: tuple[float, float], held: bool = False) -> None:
        """Draw the lists into the layer if they changed since it was drawn, then the layer's box over `target`
        (not when `held` and the target shows this layer already)."""
        ctx = self.ctx
        if self._layer is None or self._layer.size != tuple(fb_size):
            self._release_layer()
            self._layer_fbo = ctx.framebuffer([ctx.renderbuffer(fb_size, 4)])
            self._layer_fbo.clear(0.0, 0.0, 0.0, 0.0)
            self._layer = ctx.texture(fb_size, 4)
        snapshot = self._windows_snapshot(lists, fb_size, scale)
        changed = snapshot != self._layer_key
        if changed:
            box = self._bounds(lists, scale, fb_size)
            for old in (self._layer_box, box):
                if old is not None:
                    self._layer_fbo.scissor = old
                    self._layer_fbo.clear(0.0, 0.0, 0.0, 0.0)
            self._layer_fbo.scissor = None
            self._begin(self._layer_fbo, fb_size)
            self._draw(lists, scale, fb_size)
            ctx.scissor = None
            ctx.copy_framebuffer(self._layer, self._layer_fbo)
            if box is not None and box != self._layer_box:
                write_fresh(self._box_corners, box_triangles(box, fb_size).tobytes())
            self._layer_key, self._layer_box = snapshot, box
            self.layer_version += 1
        if self._layer_box is None or (held and not changed):
            return
        target.use()
        target.viewport = (0, 0, *fb_size)
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        if self._opaque(lists):
            ctx.disable(moderngl.BLEND)
        else:
            ctx.enable(moderngl.BLEND)
            ctx.blend_func = (moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA)
        self._layer.use(location=ATLAS_UNIT)
        self._copy_vao.render(moderngl.TRIANGLES, vertices=6)

    def _opaque(self, lists: list) -> bool:
        """Whether the layer covers its box: one window (the panel; no popup beside it) with an opaque background,
        whose box is its rectangle. Copying it then needs no blending, which costs llvmpipe half the copy."""
        imgui = self.imgui
        return len(lists) == 1 and imgui.get_style().color_(imgui.Col_.window_bg).w >= 1.0

    def _release_layer(self) -> None:
        attachments = self._layer_fbo.color_attachments if self._layer_fbo is not None else ()
        for obj in (self._layer_fbo, *attachments, self._layer):
            if obj is not None:
                obj.release()
        self._layer = self._layer_fbo = None
        self._layer_key = self._layer_box = None

    def release(self) -> None:
        self._release_layer()
        for texture in self._textures.values():
            texture.release()
        self._textures.clear()
        for obj in (self._vao, self._vbo, self._ibo, self._block, self.program, self._copy_vao, self._copy_program,
                    self._box_corners):
            obj.release()
        if self._own_programs:
            self.programs.release()
