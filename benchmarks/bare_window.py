"""The floor for the window: a bare glfw + moderngl loop drawing what the lab's window draws, with nothing of the
lab in its loop.

The same mesh buffers' data (the teapot's vertices, normals and triangles), the same lights evaluated per pixel,
the same back-face culling, into the same window's screen at the same size, and the camera orbiting as the
lab's does when dragged: per frame a look-at matrix, the model-view, normal and MVP matrices and the lights in
eye space in plain NumPy, a handful of `uniform` writes, one clear, one draw, one swap. The GLSL is the bench's
hand-written baseline (`shading_lab.study.bare`, deliberately independent of shaders/); the scene's data is read
once through the lab before the loop starts.

With `panel` (an image), each frame also copies that picture to the window's left edge after the scene, with a
hand-written texel-for-texel copy (no blending): the least any panel that did not change costs a frame on a GPU
whose back buffer is not kept from frame to frame, so the floor of the lab's window with its panel open.
"""

from __future__ import annotations

import math
import time

import glfw
import moderngl
import numpy as np

from shading_lab.draw_list import DrawList
from shading_lab.study.bare import BareRenderer


def look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray) -> np.ndarray:
    f = target - eye
    f = f / np.linalg.norm(f)
    s = np.cross(f, up)
    s = s / np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def _model(draw_list: DrawList, item) -> np.ndarray:
    return np.linalg.inv(draw_list.view) @ item.modelview


COPY_VERTEX = """#version 330 core
in vec2 in_ndc;
void main() { gl_Position = vec4(in_ndc, 0.0, 1.0); }
"""
COPY_FRAGMENT = """#version 330 core
uniform sampler2D picture;
out vec4 colour;
void main() { colour = texelFetch(picture, ivec2(gl_FragCoord.xy), 0); }
"""


class BareLoop:
    """`draw_list`'s objects and lights drawn into `ctx.screen` of `window`, the camera turned `step` radians about the
    target's up axis each frame; with `panel` (uint8 (h, w, 4), rows top-down) that picture copied to the left
    edge, its top at the window's top, over the scene."""

    def __init__(self, window, ctx: moderngl.Context, draw_list: DrawList, step: float,
                 panel: np.ndarray | None = None):
        self.window, self.ctx, self.draw_list, self.step = window, ctx, draw_list, step
        self.panel_picture = panel
        self.panel = None if panel is None else self._panel_copy(panel)
        self.bare = BareRenderer(ctx, draw_list)
        for part in (self.bare.fbo, self.bare.color, self.bare.depth):
            part.release()
        self.bare.fbo = ctx.screen
        self.models = [_model(draw_list, item) for item in draw_list.items]
        cam = draw_list.scene.camera
        self.eye0 = np.array(cam.position, float)
        self.target = np.array(cam.target, float)
        self.up = np.array(cam.up, float)
        self.world = [(l, np.array(l.position, float), np.array(l.direction, float)) for l in draw_list.scene.lights]
        self.angle = 0.0

    def _uniforms(self) -> None:
        a = self.angle
        c, s = math.cos(a), math.sin(a)
        offset = self.eye0 - self.target
        rotated = np.array([c * offset[0] + s * offset[2], offset[1], -s * offset[0] + c * offset[2]])
        view = look_at(self.target + rotated, self.target, self.up)
        prog, proj = self.bare.prog, self.draw_list.projection
        for item, model in zip(self.bare.items, self.models):
            mv = view @ model
            item.uniforms["modelview"] = mv.T
            item.uniforms["mvp"] = (proj @ mv).T
            item.uniforms["nmat"] = np.linalg.inv(mv[:3, :3])  # inverse transpose, uploaded transposed
        rot = view[:3, :3]
        point = [(view @ np.append(p, 1.0))[:3] for l, p, _ in self.world if l.type == "point"]
        spot = [(view @ np.append(p, 1.0))[:3] for l, p, _ in self.world if l.type == "spot"]
        dirs = [-(rot @ d) / np.linalg.norm(d) for l, _, d in self.world if l.type == "directional"]
        axes = [(rot @ d) / np.linalg.norm(d) for l, _, d in self.world if l.type == "spot"]
        for name, values in (("dir_to", dirs), ("point_pos", point), ("spot_pos", spot), ("spot_axis", axes)):
            if values and name in prog:
                prog[name].write(np.asarray(values, "f4").tobytes())

    def _panel_copy(self, picture: np.ndarray) -> tuple:
        """(texture, program, vertex buffer, vertex array) that copy `picture` to the screen's left edge."""
        ctx = self.ctx
        h, w = picture.shape[:2]
        fb_w, fb_h = self.draw_list.size
        texture = ctx.texture((fb_w, fb_h), 4)  # the screen's size, so gl_FragCoord addresses it directly
        texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
        texture.write(np.ascontiguousarray(picture[::-1]).tobytes(), viewport=(0, fb_h - h, w, h))
        x1, y0 = 2.0 * w / fb_w - 1.0, 1.0 - 2.0 * h / fb_h
        corners = np.array([[-1, y0], [x1, y0], [x1, 1], [-1, y0], [x1, 1], [-1, 1]], "f4")
        program = ctx.program(vertex_shader=COPY_VERTEX, fragment_shader=COPY_FRAGMENT)
        buffer = ctx.buffer(corners.tobytes())
        return texture, program, buffer, ctx.vertex_array(program, [(buffer, "2f", "in_ndc")])

    def draw(self) -> None:
        self.angle += self.step
        self._uniforms()
        screen = self.ctx.screen
        screen.viewport = (0, 0, *self.draw_list.size)
        self.bare.draw()
        if self.panel is not None:
            self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)
            self.panel[0].use(0)
            self.panel[3].render(moderngl.TRIANGLES)
        glfw.swap_buffers(self.window)

    def rates(self, frames: int) -> tuple[float, float]:
        """(frames per second, main-thread CPU milliseconds a frame) of `frames` frames ended by glFinish."""
        self.ctx.finish()
        start, cpu = time.perf_counter(), time.thread_time()
        for _ in range(frames):
            self.draw()
        self.ctx.finish()
        return frames / (time.perf_counter() - start), 1000 * (time.thread_time() - cpu) / frames

    def release(self) -> None:
        for part in reversed(self.panel or ()):
            part.release()
        self.bare.prog.release()
        for buf in self.bare.buffers:
            buf.release()
        for item in self.bare.items:
            item.vao.release()
