"""The one-call Python API: `render(scene, mode=...)` on a short-lived headless renderer."""

from __future__ import annotations

import numpy as np

from pathlib import Path

from .frame import prepare
from .paths import SHADER_DIR
from .scene import Scene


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

    Both paths give the same bytes (GL's clamp-and-round on write equals `image.to_8bit`; tested).
    """
    from .gpu.renderer import Renderer

    gamma = scene.render.gamma
    with Renderer(backend=backend, target="rgba8" if gamma is None else "float32", shader_dir=shader_dir) as renderer:
        out = []
        for m in modes:
            renderer.draw(prepare(scene, mode=m, specular=specular, size=size))
            out.append(renderer.read_rgb8(gamma))
        return out


def render(scene: Scene, mode: str | None = None, specular: str | None = None,
           size: tuple[int, int] | None = None, backend: str = "auto", shader_dir: Path = SHADER_DIR) -> np.ndarray:
    """Render a scene headless and return float32 (H, W, 3) radiance, row 0 at the top; `shader_dir` is a
    folder of edited GLSL (a copy of shaders/) to render with instead of the shipped one."""
    return render_modes(scene, [mode or scene.render.mode], specular=specular, size=size, backend=backend,
                        shader_dir=shader_dir)[0]
