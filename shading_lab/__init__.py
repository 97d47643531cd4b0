"""shading-lab: the classic illumination model and flat, Gouraud and Phong shading, on the GPU and in NumPy.

    import shading_lab as sl
    image = sl.render("scenes/default.toml", mode="gouraud")       # float32 (H, W, 3) radiance
    scene = sl.load_scene("scenes/default.toml").with_values({"objects[0].material.shininess": 10})
    images = sl.render(scene, mode="all")                          # {mode: image}, the four modes
    sheet = sl.labelled_row([sl.to_8bit(im) for im in images.values()], list(images))   # uint8, as a PNG
    sweep = sl.grid(scene, {"objects[0].material.shininess": [1, 10, 100]})       # the `grid` command's sheet

In a notebook each of these shows itself as the PNG the command line writes (docs/notebook.md).
"""

from __future__ import annotations

import importlib
import sys

TYPE_CHECKING = False
"""typing's own flag, without importing typing: `import shading_lab` stays cheap, and `shading-lab`'s Ctrl-C handler
(cli.py) is installed sooner."""

__version__ = "0.1.0"

_PUBLIC: dict[str, str] = {
    "load_scene": "scene", "Scene": "scene", "MODES": "scene",
    "render": "render_api", "grid": "figures.grid",
    "Renderer": "gpu.renderer", "check": "exercises",
    "to_8bit": "image", "labelled_row": "image",
    "LabError": "errors", "SceneError": "errors", "SceneWarning": "errors",
}
"""Each public name and the module it lives in, imported on first use."""

__all__ = list(_PUBLIC)

if TYPE_CHECKING:
    from typing import Any

    from .errors import LabError, SceneError, SceneWarning
    from .exercises import check
    from .figures.grid import grid
    from .gpu.renderer import Renderer
    from .image import labelled_row, to_8bit
    from .render_api import render
    from .scene import MODES, Scene, load_scene


def __getattr__(name: str) -> Any:
    """Import lazily, so `import shading_lab` costs nothing until a part is used."""
    if name in _PUBLIC:
        return getattr(importlib.import_module(f".{_PUBLIC[name]}", __name__), name)
    raise AttributeError(f"module 'shading_lab' has no attribute {name!r}")


def _show_scenes_in_ipython() -> None:
    """In IPython or Jupyter (already running: nothing is imported to find out), scenes show a small render of
    themselves (`display.register_notebook_display`)."""
    ipython = sys.modules.get("IPython")
    shell = ipython.get_ipython() if ipython is not None and hasattr(ipython, "get_ipython") else None
    if shell is not None and hasattr(shell, "display_formatter"):
        from .display import register_notebook_display

        register_notebook_display(shell)


_show_scenes_in_ipython()


def __dir__() -> list[str]:
    """The public names (importing none of them) and the module's dunder attributes, not its helpers."""
    return sorted(set(_PUBLIC) | {n for n in globals() if n.startswith("__")})
