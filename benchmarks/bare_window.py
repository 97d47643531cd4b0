"""The floor for the window: a bare glfw + moderngl loop drawing what the lab's window draws, with nothing of the
lab in its loop.

The same mesh buffers' data (the teapot's vertices, normals and triangles), the same lights evaluated per pixel,
the same back-face culling, into the same window's screen at the same size, and the camera orbiting as the
lab's does when dragged: per frame a look-at matrix, the model-view, normal and MVP matrices and the lights in
eye space in plain NumPy, a handful of `uniform` writes, one clear, one draw, one swap. The GLSL is the bench's
hand-written baseline (`shading_lab.study.bare`, deliberately independent of shaders/); the scene's data is read
once through the lab before the loop starts.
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


class BareLoop:
    """`draw_list`'s objects and lights drawn into `ctx.screen` of `window`, the camera turned `step` radians about the
    target's up axis each frame."""

    def __init__(self, window, ctx: moderngl.Context, draw_list: DrawList, step: float):
        self.window, self.ctx, self.draw_list, self.step = window, ctx, draw_list, step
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

    def draw(self) -> None:
        self.angle += self.step
        self._uniforms()
        screen = self.ctx.screen
        screen.viewport = (0, 0, *self.draw_list.size)
        self.bare.draw()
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
        self.bare.prog.release()
        for buf in self.bare.buffers:
            buf.release()
        for item in self.bare.items:
            item.vao.release()
