"""Render targets: the one place the lab allocates a framebuffer to draw into and reads pixels back.

A `RenderTarget` is a colour attachment (RGBA, float32 radiance or rgba8), a depth attachment and a size. The
colour is a texture when a later pass samples it (the gamma pass, the error view), else a renderbuffer.
`read_back` is the one read with the flip: GL's rows run bottom-up, the lab's images top-down.
"""

from __future__ import annotations

import moderngl
import numpy as np

from ..errors import ContextError
from .context import check_target_size

DTYPES = {"float32": "f4", "rgba8": "f1"}
"""Colour formats a target can have, by the lab's name: moderngl's dtype of each."""
_NUMPY = {"f4": np.float32, "f1": np.uint8}


def read_back(fbo: moderngl.Framebuffer, size: tuple[int, int], dtype: str = "rgba8",
              viewport: tuple[int, int] = (0, 0), attachment: int = 0) -> np.ndarray:
    """The RGB of `size` pixels of `fbo` from `viewport`'s corner, as float32 or uint8 (H, W, 3), row 0 at the top.

    RGBA is read as stored (the cheapest read-back) into a fresh array; the result is its flipped RGB view."""
    gl = DTYPES[dtype]
    w, h = size
    data = np.empty((h, w, 4), _NUMPY[gl])
    fbo.read_into(data, viewport=(*viewport, w, h), components=4, dtype=gl, attachment=attachment)
    return data[::-1, :, :3]


class RenderTarget:
    """A framebuffer of `size` with `dtype` colour ("float32" or "rgba8") and a depth buffer, or (`wrap`) one the
    lab did not allocate, such as a window's screen."""

    def __init__(self, ctx: moderngl.Context, size: tuple[int, int], dtype: str = "float32", texture: bool = False,
                 wrap: moderngl.Framebuffer | None = None):
        """A new framebuffer (`texture`: its colour a texture a later pass can sample), or with `wrap` the given
        one, which `release()` leaves alone."""
        if dtype not in DTYPES:
            raise ValueError(f"a render target's dtype is one of {tuple(DTYPES)}, not {dtype!r}")
        self.ctx, self.size, self.dtype = ctx, (int(size[0]), int(size[1])), dtype
        self._owned: list = []
        self.colour: moderngl.Texture | moderngl.Renderbuffer | None = None
        self.depth: moderngl.Renderbuffer | None = None
        if wrap is not None:
            self.fbo = wrap
            return
        check_target_size(ctx, size)
        try:
            if texture:
                self.colour = ctx.texture(self.size, 4, dtype=DTYPES[dtype])
                self.colour.filter = (moderngl.NEAREST, moderngl.NEAREST)
            else:
                self.colour = ctx.renderbuffer(self.size, components=4, dtype=DTYPES[dtype])
            self._owned.append(self.colour)
            self.depth = ctx.depth_renderbuffer(self.size)
            self._owned.append(self.depth)
            self.fbo = ctx.framebuffer(color_attachments=[self.colour], depth_attachment=self.depth)
        except moderngl.Error as exc:
            self.release()
            raise ContextError(f"a {size[0]}x{size[1]} {dtype} framebuffer could not be created ({exc}); "
                               "a smaller image size was expected.") from None
        self._owned.append(self.fbo)

    @classmethod
    def wrap(cls, fbo: moderngl.Framebuffer, size: tuple[int, int], dtype: str = "rgba8") -> "RenderTarget":
        """A target over a framebuffer someone else owns (a window's screen): `release()` leaves it alone."""
        return cls(fbo.ctx, size, dtype, wrap=fbo)

    def use(self, viewport: tuple[int, int, int, int] | None = None) -> moderngl.Framebuffer:
        self.fbo.use()
        self.fbo.viewport = viewport or (0, 0, *self.size)
        return self.fbo

    def clear(self, rgb: tuple[float, float, float], area: tuple[int, int, int, int] | None = None) -> None:
        """Colour `rgb` and depth 1 in `area` (a GL viewport; default: all of it)."""
        self.use()
        if area is not None:
            self.fbo.scissor = area
        self.fbo.clear(*rgb, 1.0, depth=1.0)
        self.fbo.scissor = None

    def read_radiance(self, area: tuple[int, int, int, int] | None = None) -> np.ndarray:
        """float32 (H, W, 3) radiance, row 0 at the top (quantized for an rgba8 target)."""
        if self.dtype == "rgba8":
            return self.read_rgb8(area=area).astype(np.float32) / np.float32(255)
        return self._read("float32", area)

    def read_rgb8(self, gamma: float | None = None, area: tuple[int, int, int, int] | None = None) -> np.ndarray:
        """uint8 (H, W, 3), row 0 at the top: round(clamp(R)^(1/gamma) · 255), as the PNG writer computes it."""
        if self.dtype == "rgba8":
            if gamma is not None:
                raise ValueError("gamma needs a float32 target: an 8-bit target has already rounded the radiance")
            return self._read("rgba8", area)
        from ..image import to_8bit

        return to_8bit(self._read("float32", area), gamma)

    def _read(self, dtype: str, area: tuple[int, int, int, int] | None) -> np.ndarray:
        x, y, w, h = area or (0, 0, *self.size)
        return read_back(self.fbo, (w, h), dtype, (x, y))

    def release(self) -> None:
        for part in reversed(self._owned):
            part.release()
        self._owned = []


class TargetSlot:
    """One reusable target: `get(size, dtype)` hands back the same one until the size or dtype changes."""

    def __init__(self, ctx: moderngl.Context, texture: bool = False):
        self.ctx, self.texture = ctx, texture
        self.target: RenderTarget | None = None

    def get(self, size: tuple[int, int], dtype: str = "float32") -> RenderTarget:
        t = self.target
        if t is None or t.size != tuple(size) or t.dtype != dtype:
            self.release()
            self.target = RenderTarget(self.ctx, size, dtype, texture=self.texture)
        return self.target

    def release(self) -> None:
        if self.target is not None:
            self.target.release()
            self.target = None

    def count(self) -> int:
        """GL objects held (the colour, the depth and the framebuffer), for a renderer's accounting."""
        return 0 if self.target is None else 3
