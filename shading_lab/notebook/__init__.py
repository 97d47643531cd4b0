"""The lab in Jupyter: `Viewer`, the interactive widget (imported on first use, with the notebook extra).

Renders, scenes, grids and mode sheets need nothing from here: they show themselves (`shading_lab.display`).
"""

from __future__ import annotations

import importlib
from types import ModuleType
from typing import Any

from ..errors import LabError

EXTRA = "pip install 'shading-lab[notebook]'"
"""The install line for the optional notebook dependencies (pyproject.toml's `notebook` extra)."""

_LAZY = {"Viewer": ".viewer"}
"""Each public name and the module that holds it, imported when the name is first used."""

__all__ = ["EXTRA", "missing_extra", "require", *_LAZY]


def missing_extra(module: str, what: str) -> LabError:
    """The error for an optional module that is not installed: what needs it, and the extra that brings it."""
    return LabError(f"{what} needs the Python package {module!r}, which is not installed here; it comes with the "
                    f"lab's notebook extra: {EXTRA}")


def require(module: str, what: str = "the notebook viewer") -> ModuleType:
    """Import an optional dependency of the notebook extra, or raise a LabError that names the extra."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise missing_extra(module, what) from None


def __getattr__(name: str) -> Any:
    """Import the viewer only when it is asked for, so `import shading_lab.notebook` stays cheap."""
    if name in _LAZY:
        try:
            module = importlib.import_module(_LAZY[name], __name__)
        except ModuleNotFoundError as exc:
            if not exc.name or exc.name.split(".")[0] == "shading_lab":
                raise
            raise missing_extra(exc.name, f"shading_lab.notebook.{name}") from None
        return getattr(module, name)
    raise AttributeError(f"module 'shading_lab.notebook' has no attribute {name!r}")
