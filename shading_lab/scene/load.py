"""`load_scene(path)`: read a scene file, parse it with `tomllib`, and validate it."""

from __future__ import annotations

import tomllib
from pathlib import Path

from ..errors import SceneError
from .limits import MAX_NESTING
from .model import Scene
from .toml_lines import _too_deep, _toml_syntax_error
from .validate import parse_scene


def load_scene(path: str | Path) -> Scene:
    """Read and validate a scene file (TOML); every problem is a `SceneError` naming file, key and line."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise SceneError(f"{path}: no such scene file; a TOML scene file was expected (see docs/scenes.md).") from None
    except IsADirectoryError:
        raise SceneError(f"{path}: is a folder; a TOML scene file was expected.") from None
    except OSError as exc:
        raise SceneError(f"{path}: cannot be read ({exc.strerror}); a readable TOML scene file was expected.") from None
    except ValueError as exc:
        raise SceneError(f"{path!s:.200}: is not a usable file name ({exc}).") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise SceneError(f"{path}, line {line}: is not UTF-8 text (byte {exc.start}); a TOML scene file was "
                         "expected.") from None
    deep = _too_deep(text)
    if deep is not None:
        raise SceneError(f"{path}, line {deep}: arrays or inline tables are nested more than {MAX_NESTING} deep; "
                         "a scene needs at most two levels.")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(_toml_syntax_error(path, text, str(exc))) from None
    except (ValueError, RecursionError) as exc:
        raise SceneError(f"{path}: is not usable TOML ({str(exc)[:120]}); see docs/scenes.md for the format.") from None
    return parse_scene(data, path, text)
