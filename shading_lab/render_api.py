"""The one-call Python API: `render(scene, mode=...)` on a short-lived headless renderer."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from . import budget
from . import modes as registry
from .errors import ArgumentError
from .draw_list import check_overrides, prepare
from .paths import SHADER_DIR
from .scene import Scene, load_scene, parse_modes

if TYPE_CHECKING:
    from .display import ModeImages, Radiance


def render_modes(scene: Scene, modes: list[str], specular: str | None = None,
                 size: tuple[int, int] | None = None, backend: str = "auto",
                 shader_dir: Path = SHADER_DIR) -> list[np.ndarray]:
    """Render a scene in several modes on one context; float32 (H, W, 3) radiance each."""
    from .gpu.renderer import Renderer

    with Renderer(backend=backend, shader_dir=shader_dir) as renderer:
        return [renderer.render(scene, mode=m, specular=specular, size=size) for m in modes]


def render_modes_8bit(scene: Scene, modes: list[str], specular: str | None = None,
                      size: tuple[int, int] | None = None, backend: str = "auto",
                      shader_dir: Path = SHADER_DIR) -> list[np.ndarray]:
    """uint8 (H, W, 3) images as a PNG shows them: drawn into an 8-bit target unless a gamma needs float32.

    Both paths give the same bytes (GL's clamp-and-round on write equals `image.to_8bit`; tested). NaN or Inf
    from an edited shader is drawn magenta, with a warning (`nonfinite`).
    """
    from .gpu.renderer import Renderer, eight_bit_target
    from .nonfinite import warn_drawn

    gamma = scene.render.gamma
    with Renderer(backend=backend, target=eight_bit_target(gamma, shader_dir), shader_dir=shader_dir) as renderer:
        out = []
        for m in modes:
            renderer.draw(prepare(scene, mode=m, specular=specular, size=size))
            out.append(renderer.read_rgb8(gamma))
        warn_drawn(renderer.nonfinite_pixels, f"the {'image' if len(modes) == 1 else f'{len(modes)} images'}")
        return out


def render(scene: Scene | str | Path, mode: str | list[str] | None = None, specular: str | None = None,
           size: tuple[int, int] | None = None, backend: str = "auto",
           shader_dir: Path = SHADER_DIR) -> Radiance | ModeImages:
    """Render a scene (a `Scene`, or the path of a scene file) headless; float32 (H, W, 3) radiance, row 0 on top.

    The image is a NumPy array (a `display.Radiance`) that a notebook shows as the PNG `render -o x.png`
    writes (clamped, with the scene's gamma); several modes come as a dict a notebook shows as their sheet.

    `mode` is one of 'ambient', 'flat', 'gouraud', 'phong' (default: the scene's) and gives one image.
    Several modes, `mode="all"`, `"gouraud,phong"` or a list, give a dict mode -> image in that order,
    all drawn on one context; the labelled picture `render --mode all` writes is then

        sheet = render("scene.toml", mode="all").sheet()      # uint8 (H, W, 3), a `display.Picture`

    `shader_dir` is a folder of edited GLSL (a copy of shaders/) to render with instead of the shipped one.
    To change a value first, use `load_scene(path).with_values({"objects[0].material.shininess": 10})`.
    """
    if not isinstance(scene, Scene):
        if not isinstance(scene, (str, Path)):
            raise ArgumentError(f"render() takes a Scene or the path of a scene file, not {type(scene).__name__}.")
        scene = load_scene(scene)
    if mode is None or (isinstance(mode, str) and "," not in mode and mode != "all"):
        modes = [scene.render.mode if mode is None else mode]
        single = True
    else:
        modes, single = mode, False
    if not isinstance(modes, (str, list, tuple)) or not all(isinstance(m, str) for m in modes):
        raise ArgumentError(f"render(mode={mode!r}): a mode name, a comma-separated string of them, a list of them "
                            "or 'all' was expected.")
    try:
        modes = parse_modes(modes, every=registry.names(), known=registry.names())
    except ValueError as exc:
        raise ArgumentError(f"render(mode={mode!r}): {exc}.") from None
    from .display import ModeImages, Radiance  # here, not at the top: `render -o` shows no image

    check_overrides(specular=specular, size=size)
    budget.check(budget.Need("render()", size or scene.render.size, budget.NPY, len(modes)))
    images = [Radiance(image, scene.render.gamma) for image in
              render_modes(scene, modes, specular=specular, size=size, backend=backend, shader_dir=shader_dir)]
    return images[0] if single else ModeImages(zip(modes, images))
