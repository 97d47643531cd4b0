"""`load_scene(path)`: read a scene file (a regular file, size-capped), bound it, parse it with `tomllib`, validate it."""

from __future__ import annotations

import tomllib
from pathlib import Path

from ..errors import SceneError
from ..safe_files import UnusableFile, read_regular
from .limits import MAX_SCENE_BYTES
from .model import Scene
from .prescan import scan
from .toml_lines import toml_syntax_error
from .validate import parse_scene

BOM = "\ufeff"
"""A UTF-8 byte order mark (Windows editors write one) is accepted at the start of a scene and ignored."""


def _read(path: Path) -> bytes:
    try:
        return read_regular(path, MAX_SCENE_BYTES, "a scene file")
    except UnusableFile as exc:
        if exc.kind == "missing":
            raise SceneError(f"{path}: no such scene file; a TOML scene file was expected (see docs/scenes.md).") \
                from None
        raise SceneError(f"{path}: {exc.reason}; a TOML scene file (a regular file of at most "
                         f"{MAX_SCENE_BYTES >> 20} MiB, MAX_SCENE_BYTES) was expected.") from None


def load_scene(path: str | Path) -> Scene:
    """Read and validate a scene file (TOML); every problem is a `SceneError` naming file, key and line."""
    path = Path(path)
    raw = _read(path)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise SceneError(f"{path}, line {line}: is not UTF-8 text (byte {exc.start}); a TOML scene file was "
                         "expected.") from None
    text = text.removeprefix(BOM)
    found = scan(text)
    if found.overrun is not None:
        line, what = found.overrun
        raise SceneError(f"{path}, line {line}: {what}.")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(toml_syntax_error(path, text, str(exc))) from None
    except (ValueError, RecursionError) as exc:
        raise SceneError(f"{path}: is not usable TOML ({str(exc)[:120]}); see docs/scenes.md for the format.") from None
    return parse_scene(data, path, text)
