"""Canvases: where `draw_view` draws and how the picture is then shown, in the manner of rendercanvas's and
moderngl-window's backends. A canvas says its size in pixels, hands out the `RenderTarget` of this frame and
presents it: the glfw window's screen swaps its buffers, an offscreen canvas (the notebook's jupyter-rfb
widget, headless screenshots) reads the picture back as the uint8 image the widget or the PNG gets.
"""

from __future__ import annotations

from typing import Callable, Protocol

import moderngl
import numpy as np

from ..gpu.target import RenderTarget, TargetSlot


class Canvas(Protocol):
    """What `draw_view`'s callers draw into."""

    def size(self) -> tuple[int, int]:
        """The picture's size in pixels (framebuffer pixels: more than window units on a HiDPI screen)."""

    def target(self) -> RenderTarget:
        """This frame's target, `size()` big."""

    def present(self) -> None:
        """Show what was drawn into the target."""


class ScreenCanvas:
    """A window's default framebuffer: `size` and `swap` are the window's (glfw stays in `glfw_window`)."""

    def __init__(self, ctx: moderngl.Context, size: Callable[[], tuple[int, int]], swap: Callable[[], None]):
        self.ctx, self._size, self._swap = ctx, size, swap
        self.screen: moderngl.Framebuffer = ctx.screen
        """The framebuffer drawn into (a test may put a larger offscreen one here, with `size` to match, to be a
        HiDPI window)."""
        self.keeps_pixels = False
        """Whether a frame finds the screen as the last frame left it (`glfw_window.keeps_back_buffer`), so it may
        draw only what changed."""
        self.pixels_checked = False
        """Whether the screen has been seen to keep them (once, on the first frame that relies on it)."""

    def size(self) -> tuple[int, int]:
        return tuple(self._size())

    def target(self) -> RenderTarget:
        return RenderTarget.wrap(self.screen, self.size(), "rgba8")

    def present(self) -> None:
        self._swap()


class OffscreenCanvas:
    """A framebuffer of a given size, read back on `present()` as uint8 (H, W, 3), row 0 at the top: `image`.

    `dtype` "rgba8" (GL clamps and rounds on write, the same bytes as `image.to_8bit`, as
    `render_api.render_modes_8bit` relies on) or "float32", where `to_8bit` applies `gamma` on the CPU, exactly
    as the PNG writer does (and draws a NaN magenta: `gpu.renderer.eight_bit_target` says which)."""

    def __init__(self, ctx: moderngl.Context, size: tuple[int, int] = (1, 1)):
        self.ctx = ctx
        self.resize(size)
        self.gamma: float | None = None
        self.dtype = "rgba8"
        self._slot = TargetSlot(ctx)
        self.image: np.ndarray | None = None

    def resize(self, size: tuple[int, int]) -> None:
        self._wanted = (int(size[0]), int(size[1]))

    def size(self) -> tuple[int, int]:
        return self._wanted

    def target(self) -> RenderTarget:
        return self._slot.get(self._wanted, self.dtype)

    def present(self) -> None:
        target = self._slot.target
        self.image = np.ascontiguousarray(target.read_rgb8(self.gamma if target.dtype == "float32" else None))

    def release(self) -> None:
        self._slot.release()
