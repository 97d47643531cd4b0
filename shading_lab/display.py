"""Images that show themselves in a notebook: what `render` returns is still a NumPy array, and also a PNG.

`Radiance` is the float32 (H, W, 3) radiance `render` returns, with the gamma of the scene it came from;
`Picture` is a uint8 (H, W, 3) image (the labelled sheets, `labelled({label: image})`); `ModeImages` is
`render`'s {mode: image} for several modes. Each has `_repr_png_`, which IPython and Jupyter call to show an
object, and it gives exactly the bytes `shading-lab render -o x.png` (or the matching sheet) writes: the one
conversion `image.to_8bit` and the one encoder `image.png_bytes`.

The two array types are `np.ndarray` subclasses, so every existing use of an image works unchanged. Views
(slices, crops, `copy`) keep the type and the gamma; arithmetic and reductions give plain arrays and NumPy
scalars, since a difference or a sum of radiance is no longer an image to show with that gamma.

A `Scene` shows a small render of itself (`scene_png`). The data class has no display method: in IPython,
`import shading_lab` calls `register_notebook_display`, which tells IPython's PNG formatter about scenes.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Mapping

import numpy as np

from . import modes as registry
from .image import labelled_row, png_bytes, to_8bit

if TYPE_CHECKING:
    from .scene import Scene

PREVIEW_WIDTH = 320
"""A scene shown in a notebook is drawn at most this wide, at its own aspect ratio (a thumbnail, quick to draw)."""


class _Shown(np.ndarray):
    """An (H, W, 3) array that shows itself as a PNG; ufuncs on it give plain arrays."""

    def __array_ufunc__(self, ufunc: np.ufunc, method: str, *inputs: Any, out: Any = None, **kwargs: Any) -> Any:
        inputs = tuple(x.view(np.ndarray) if isinstance(x, _Shown) else x for x in inputs)
        if out is not None:
            kwargs["out"] = tuple(x.view(np.ndarray) if isinstance(x, _Shown) else x for x in out)
        result = getattr(ufunc, method)(*inputs, **kwargs)
        if out is not None:
            return out[0] if len(out) == 1 else out
        return result

    def to_rgb8(self) -> np.ndarray:
        """The uint8 (H, W, 3) pixels the PNG holds."""
        raise NotImplementedError

    def _repr_png_(self) -> bytes | None:
        """The PNG Jupyter shows; None (plain text instead) for a view that is no longer an RGB image."""
        if self.ndim != 3 or self.shape[2] != 3 or 0 in self.shape:
            return None
        return png_bytes(self.to_rgb8())


class Radiance(_Shown):
    """float32 (H, W, 3) radiance, row 0 at the top, shown as `render -o x.png` writes it (clamp, then gamma)."""

    gamma: float | None

    def __new__(cls, radiance: np.ndarray, gamma: float | None = None) -> "Radiance":
        obj = np.asarray(radiance).view(cls)
        obj.gamma = gamma
        return obj

    def __array_finalize__(self, obj: Any) -> None:
        self.gamma = getattr(obj, "gamma", None)

    def __reduce__(self) -> tuple:
        rebuild, args, state = super().__reduce__()
        return rebuild, args, (state, self.gamma)

    def __setstate__(self, state: tuple) -> None:
        array_state, self.gamma = state
        super().__setstate__(array_state)

    def to_rgb8(self) -> np.ndarray:
        return to_8bit(self.view(np.ndarray), self.gamma)


class Picture(_Shown):
    """A uint8 (H, W, 3) image (a labelled sheet), shown as the PNG the command line writes for it."""

    def __new__(cls, rgb8: np.ndarray) -> "Picture":
        rgb8 = np.asarray(rgb8)
        if rgb8.dtype != np.uint8:
            raise TypeError(f"a Picture holds uint8 pixels, not {rgb8.dtype}")
        return rgb8.view(cls)

    def to_rgb8(self) -> np.ndarray:
        return self.view(np.ndarray)


def _rgb8(image: np.ndarray) -> np.ndarray:
    pixels = np.asarray(image)
    return pixels if pixels.dtype == np.uint8 else to_8bit(pixels, getattr(image, "gamma", None))


def labelled(images: Mapping[str, np.ndarray]) -> Picture:
    """{label: image} side by side, each label on a strip underneath (`image.labelled_row`), as a Picture.

    Radiance is converted with its own gamma, as `render -o x.png` would; uint8 images are taken as they are.
    """
    panels = [_rgb8(image) for image in images.values()]
    return Picture(labelled_row(panels, [str(label) for label in images]))


class ModeImages(dict):
    """`render`'s {mode: Radiance} for several modes, shown as the labelled sheet `render --mode ...` writes."""

    def sheet(self) -> Picture:
        """The modes side by side, each labelled ('Flat', 'Phong') on a strip underneath."""
        return labelled({registry.mode(m).label: image for m, image in self.items()})

    def _repr_png_(self) -> bytes | None:
        return self.sheet()._repr_png_() if self else None


def scene_png(scene: "Scene") -> bytes:
    """A small render of the scene in its own mode and gamma, as a PNG: the bytes `render --size WxH -o x.png` writes
    at the preview's size (at most `PREVIEW_WIDTH` wide, the scene's aspect ratio)."""
    from . import budget
    from .gpu.renderer import Renderer

    w, h = scene.render.size
    width = min(w, PREVIEW_WIDTH)
    size = (width, max(1, round(h * width / w)))
    budget.check(budget.Need("a scene's preview", size, budget.NPY))
    with Renderer() as renderer:
        radiance = renderer.render(scene, size=size)
    return Radiance(radiance, scene.render.gamma)._repr_png_()


def register_notebook_display(shell: Any) -> None:
    """Show every `Scene` as `scene_png` in an IPython `shell` (registered by the class's module and name, so
    nothing is imported for it)."""
    formatter = shell.display_formatter.formatters["image/png"]
    formatter.for_type_by_name("shading_lab.scene.model", "Scene", scene_png)
