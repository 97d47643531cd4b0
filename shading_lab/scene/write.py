"""A scene as TOML text: `scene_toml(scene)` writes what `scene.edit.to_data` gives, so loading the text gives the
scene back (the window's Ctrl+S, the scene in a screenshot's PNG metadata).

A small writer for the shapes a scene has (tables, arrays of tables, arrays and scalars) rather than a
dependency: the standard library reads TOML but does not write it.
"""

from __future__ import annotations

import json
import math
import os
import re
from pathlib import Path
from typing import Any

from .edit import to_data
from .model import Scene

_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


def _key(name: str) -> str:
    return name if _BARE_KEY.fullmatch(name) else json.dumps(name, ensure_ascii=False)


def _value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"a scene holds only finite numbers, not {value!r}")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(v)}" for k, v in value.items()) + " }"
    raise TypeError(f"no TOML form for a {type(value).__name__}")


def _is_table_array(value: Any) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, dict) for v in value)


def _emit(lines: list[str], path: list[str], table: dict[str, Any], array: bool = False) -> None:
    """One table: its header, its plain keys, then its sub-tables and arrays of tables (TOML's required order)."""
    if path:
        header = ".".join(_key(p) for p in path)
        lines += ["", f"[[{header}]]" if array else f"[{header}]"]
    for name, value in table.items():
        if not isinstance(value, dict) and not _is_table_array(value):
            lines.append(f"{_key(name)} = {_value(value)}")
    for name, value in table.items():
        if isinstance(value, dict):
            _emit(lines, [*path, name], value)
        elif _is_table_array(value):
            for item in value:
                _emit(lines, [*path, name], item, array=True)


def to_toml(data: dict[str, Any], comment: str = "") -> str:
    """TOML text for nested dicts and lists of plain values (what `to_data` returns)."""
    lines = [f"# {line}".rstrip() for line in comment.splitlines()]
    _emit(lines, [], data)
    return "\n".join(lines).lstrip("\n") + "\n"


def scene_toml(scene: Scene, folder: Path | None = None, comment: str = "") -> str:
    """The scene as the text of a file in `folder` that loads to it: mesh paths relative to that folder."""
    data = to_data(scene)
    if folder is not None:
        for obj in data["objects"]:
            if "mesh" in obj:
                obj["mesh"] = Path(os.path.relpath(obj["mesh"], folder)).as_posix()
    return to_toml(data, comment)
