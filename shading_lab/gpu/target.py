"""Render targets: the one place the lab allocates a framebuffer to draw into, an image a pass samples, and reads
pixels back.

A `RenderTarget` is one or more colour attachments (RGBA float32 radiance or rgba8; a further attachment may have
fewer components), a depth attachment (a renderbuffer, a texture a later pass samples, another target's, or none)
and a size. The colour is a texture when a later pass samples it (the gamma pass, the error view), else a
renderbuffer. `share` makes a framebuffer over attachments targets already hold (the error view writes its map
with one depth and its cover pass with another). `ImageTexture` is a small sampled picture uploaded from NumPy
(a legend, a colour scale). `read_back` is the one read with the flip, and `ImageTexture.write` the one upload with
it: GL's rows run bottom-up, the lab's images top-down.
"""

from __future__ import annotations

from typing import Sequence

import moderngl
import numpy as np

from ..errors import ContextError
from .context import check_target_size

DTYPES = {"float32": "f4", "rgba8": "f1"}
"""Colour formats a target can have, by the lab's name: moderngl's dtype of each."""
_NUMPY = {"f4": np.float32, "f1": np.uint8}
DEPTHS = ("renderbuffer", "texture", None)
"""A target's own depth: a renderbuffer, a texture a later pass samples (unfiltered, no comparison), or none."""


def read_back(fbo: moderngl.Framebuffer, size: tuple[int, int], dtype: str = "rgba8",
              viewport: tuple[int, int] = (0, 0), attachment: int = 0, rgb: bool = True,
              out: np.ndarray | None = None) -> np.ndarray:
    """The RGB (`rgb` False: RGBA) of `size` pixels of `fbo` from `viewport`'s corner, as float32 or uint8
    (H, W, 3 or 4), row 0 at the top.

    RGBA is read as stored (the cheapest read-back) into a fresh array, or into `out` ((H, W, 4), reused from
    frame to frame); the result is its flipped view."""
    gl = DTYPES[dtype]
    w, h = size
    data = np.empty((h, w, 4), _NUMPY[gl]) if out is None else out
    fbo.read_into(data, viewport=(*viewport, w, h), components=4, dtype=gl, attachment=attachment)
    return data[::-1, :, :3] if rgb else data[::-1]


def _sampled(texture: moderngl.Texture) -> moderngl.Texture:
    texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
    return texture


class RenderTarget:
    """A framebuffer of `size` with `dtype` colour ("float32" or "rgba8") and a depth buffer, or (`wrap`) one the
    lab did not allocate, such as a window's screen."""

    def __init__(self, ctx: moderngl.Context, size: tuple[int, int], dtype: str = "float32", texture: bool = False,
                 wrap: moderngl.Framebuffer | None = None, *, extra: Sequence[tuple[str, int]] = (),
                 depth: str | None = "renderbuffer"):
        """A new framebuffer (`texture`: its colours textures a later pass can sample), or with `wrap` the given
        one, which `release()` leaves alone. `extra`: further colour attachments, (dtype, components) each,
        always textures; `depth`: one of `DEPTHS`."""
        if dtype not in DTYPES or any(d not in DTYPES or not 1 <= c <= 4 for d, c in extra):
            raise ValueError(f"a render target's dtype is one of {tuple(DTYPES)} (1 to 4 components), not "
                             f"{dtype!r} {list(extra)}")
        if depth not in DEPTHS:
            raise ValueError(f"a render target's depth is one of {DEPTHS}, not {depth!r}")
        self.ctx, self.size, self.dtype = ctx, (int(size[0]), int(size[1])), dtype
        self._owned: list = []
        self.colours: list[moderngl.Texture | moderngl.Renderbuffer] = []
        self.depth: moderngl.Renderbuffer | moderngl.Texture | None = None
        if wrap is not None:
            self.fbo = wrap
            return
        check_target_size(ctx, size)
        try:
            if texture or extra:
                self._own(_sampled(ctx.texture(self.size, 4, dtype=DTYPES[dtype])), self.colours)
            else:
                self._own(ctx.renderbuffer(self.size, components=4, dtype=DTYPES[dtype]), self.colours)
            for d, components in extra:
                self._own(_sampled(ctx.texture(self.size, components, dtype=DTYPES[d])), self.colours)
            if depth == "texture":
                self.depth = self._own(_sampled(ctx.depth_texture(self.size)))
                self.depth.compare_func = ""
            elif depth == "renderbuffer":
                self.depth = self._own(ctx.depth_renderbuffer(self.size))
            self.fbo = self._own(ctx.framebuffer(color_attachments=self.colours, depth_attachment=self.depth))
        except moderngl.Error as exc:
            self.release()
            raise ContextError(f"a {size[0]}x{size[1]} {dtype} framebuffer could not be created ({exc}); "
                               "a smaller image size was expected.") from None

    def _own(self, part, into: list | None = None):
        self._owned.append(part)
        if into is not None:
            into.append(part)
        return part

    @property
    def colour(self) -> moderngl.Texture | moderngl.Renderbuffer | None:
        """The first colour attachment (None for a wrapped framebuffer)."""
        return self.colours[0] if self.colours else None

    @classmethod
    def wrap(cls, fbo: moderngl.Framebuffer, size: tuple[int, int], dtype: str = "rgba8") -> "RenderTarget":
        """A target over a framebuffer someone else owns (a window's screen): `release()` leaves it alone."""
        return cls(fbo.ctx, size, dtype, wrap=fbo)

    def share(self, colours: Sequence[int] | None = None, depth: "RenderTarget | bool" = True) -> "RenderTarget":
        """A target over this one's colour attachments `colours` (indices; default all) and, by `depth`, this
        one's depth (True), another target's (a `RenderTarget` of the same size) or none (False). It owns only its
        framebuffer: release it before the targets it shares."""
        parts = [self.colours[i] for i in (range(len(self.colours)) if colours is None else colours)]
        if isinstance(depth, RenderTarget):
            if depth.size != self.size:
                raise ValueError(f"a shared depth of {depth.size} on a target of {self.size}")
            depth_part = depth.depth
        else:
            depth_part = self.depth if depth else None
        fbo = self.ctx.framebuffer(color_attachments=parts, depth_attachment=depth_part)
        view = RenderTarget(self.ctx, self.size, self.dtype, wrap=fbo)
        view._own(fbo)
        view.colours, view.depth = parts, depth_part
        return view

    def use(self, viewport: tuple[int, int, int, int] | None = None) -> moderngl.Framebuffer:
        self.fbo.use()
        self.fbo.viewport = viewport or (0, 0, *self.size)
        return self.fbo

    def clear(self, rgb: tuple[float, float, float] | None, area: tuple[int, int, int, int] | None = None,
              alpha: float = 1.0, depth: bool = True) -> None:
        """Colour `rgb` (None: the colour is kept) and depth 1 (`depth` False: kept) in `area` (a GL viewport;
        default: all of it). A depth-only clear is how a float32 image is reset cheaply: llvmpipe writes 4 bytes a
        pixel, not 16."""
        self.use()
        if area is not None:
            self.fbo.scissor = area
        if rgb is None:
            saved, count = self.fbo.color_mask, len(self.fbo.color_attachments or (None,))
            self.fbo.color_mask = (False,) * 4 if count <= 1 else ((False,) * 4,) * count
            self.fbo.clear(depth=1.0)
            self.fbo.color_mask = saved
        elif depth:
            self.fbo.clear(*rgb, alpha, depth=1.0)
        else:
            saved, self.fbo.depth_mask = self.fbo.depth_mask, False
            self.fbo.clear(*rgb, alpha)
            self.fbo.depth_mask = saved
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

    def read_floats(self, out: np.ndarray | None = None, attachment: int = 0) -> np.ndarray:
        """float32 (H, W, 4) of a float32 attachment as stored (missing components 0, alpha 1), row 0 at the top,
        into `out` ((H, W, 4), reused from frame to frame) when given."""
        return read_back(self.fbo, self.size, "float32", attachment=attachment, rgb=False, out=out)

    def _read(self, dtype: str, area: tuple[int, int, int, int] | None) -> np.ndarray:
        x, y, w, h = area or (0, 0, *self.size)
        return read_back(self.fbo, (w, h), dtype, (x, y))

    def count(self) -> int:
        """GL objects this target holds (its attachments and framebuffer), for a renderer's accounting."""
        return len(self._owned)

    def release(self) -> None:
        for part in reversed(self._owned):
            part.release()
        self._owned = []


class ImageTexture:
    """A small picture or data array a pass samples (a legend, a message, a colour scale, a probe's vectors):
    uint8 or float32 (`dtype`, as `DTYPES` names them), RGB or RGBA, uploaded from NumPy rows top-down,
    unfiltered."""

    def __init__(self, ctx: moderngl.Context, size: tuple[int, int], components: int = 3,
                 image: np.ndarray | None = None, dtype: str = "rgba8"):
        self.size, self.components, self.dtype = (int(size[0]), int(size[1])), components, dtype
        self.texture = _sampled(ctx.texture(self.size, components, dtype=DTYPES[dtype]))
        if image is not None:
            self.write(image)

    def write(self, image: np.ndarray) -> None:
        """`image`: (H, W, components) of this texture's size and dtype (uint8 or float32), row 0 at the top."""
        w, h = self.size
        if image.shape != (h, w, self.components):
            raise ValueError(f"an image of {image.shape} for a texture of {(h, w, self.components)}")
        self.texture.write(np.ascontiguousarray(image[::-1], _NUMPY[DTYPES[self.dtype]]).tobytes())

    def use(self, unit: int) -> None:
        self.texture.use(unit)

    def release(self) -> None:
        self.texture.release()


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
        return 0 if self.target is None else self.target.count()
