"""Where the shipped GLSL and scenes live, in a source checkout and after `pip install .`."""

from __future__ import annotations

import os
from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def _data_dir(name: str) -> Path:
    installed = _PACKAGE / "_data" / name
    if installed.is_dir():
        return installed
    return _PACKAGE.parent / name


SHADER_DIR: Path = _data_dir("shaders")
SCENE_DIR: Path = _data_dir("scenes")
DEFAULT_SCENE: Path = SCENE_DIR / "default.toml"

CACHE_ENV = "SHADING_LAB_CACHE"


def cache_root() -> Path:
    """Where the lab keeps what it can compute again (composed GLSL, the exercises' reference images):
    $SHADING_LAB_CACHE, else $XDG_CACHE_HOME/shading-lab, else ~/.cache/shading-lab."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "shading-lab"
