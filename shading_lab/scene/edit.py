"""`Scene.with_values`: change values by key path with the loader's own rules.

The scene is written back as the TOML-shaped data a file would give (`to_data`), each path's value is
put in place, and the whole is validated again by `parse_scene`: every range, message and did-you-mean
of the loader holds, and the messages name where each new value came from (`--set ...`). `parse_set` reads the
PATH=VALUE text form of one value (`--set`, and each value of `grid --vary`).
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path
from typing import Any, Mapping

from ..errors import ArgumentError, SceneError
from .limits import MAX_KEY_PARTS
from .model import LIGHT_TYPES, Light, Scene, register_editor
from .prescan import scan
from .schema import LIGHTS, OBJECTS, PARAM_KEYS, light_keys
from .validate import parse_scene

_PART = re.compile(r"([A-Za-z0-9_-]+)((?:\[\d+\])*)")


def parse_path(path: str, where: str) -> list[str | int]:
    """'objects[0].material.shininess' -> ['objects', 0, 'material', 'shininess'], or a SceneError.

    A path of more than MAX_KEY_PARTS parts is refused, as in a file, before it is split (a count, linear)."""
    if not isinstance(path, str):
        raise ArgumentError(f"{where}: a key path is a string like 'objects[0].material.shininess', not "
                            f"{type(path).__name__} {path!r}.")
    count = path.count(".") + path.count("[") + 1
    if count > MAX_KEY_PARTS:
        raise SceneError(f"{where}: the key path {brief(path)!r} has {count:,} parts; a scene's keys have at most 4 "
                         f"(objects[0].material.kd), and at most {MAX_KEY_PARTS} were expected (MAX_KEY_PARTS).")
    parts: list[str | int] = []
    for text in path.strip().split("."):
        m = _PART.fullmatch(text.strip())
        if m is None:
            raise SceneError(f"{where}: {brief(path)!r} is not a key path; one like objects[0].material.shininess "
                             "(keys joined by '.', an entry of an array by [index]) was expected.")
        parts.append(m.group(1))
        parts += [int(i) for i in re.findall(r"\d+", m.group(2))]
    return parts


def brief(text: str, limit: int = 80) -> str:
    """`text` for a message: as it is, or its first `limit` characters and how many more there are."""
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text) - limit:,} more characters)"


def show_path(parts: list[str | int]) -> str:
    """The canonical spelling of a key path, as the loader's messages write it."""
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else p)
    return out


def _plain(value: Any) -> Any:
    """Tuples and Paths as TOML gives them: lists and strings."""
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, Path):
        return str(value)
    return value


def light_data(light: Light) -> dict[str, Any]:
    """One light as the TOML-shaped data of its [[lights]] table (the keys its type has)."""
    return _plain({k: getattr(light, k) for k in light_keys(light.type)})


def to_data(scene: Scene) -> dict[str, Any]:
    """The scene as the TOML-shaped data of a file that loads to it (mesh paths absolute)."""
    render = {k: getattr(scene.render, k) for k in ("size", "background", "mode", "specular", "terms", "two_sided",
                                                   "cull")}
    if scene.render.gamma is not None:
        render["gamma"] = scene.render.gamma
    camera = {k: getattr(scene.camera, k) for k in ("position", "target", "up", "fov_y", "near", "far")}
    lights = [light_data(light) for light in scene.lights]
    objects = []
    for obj in scene.objects:
        shape = {"mesh": obj.mesh} if obj.mesh is not None else {"primitive": obj.primitive, **dict(obj.params)}
        placed = {k: getattr(obj, k) for k in OBJECTS.names if k not in ("mesh", "primitive", "material")}
        material = {k: getattr(obj.material, k) for k in ("ka", "kd", "ks", "shininess")}
        objects.append({**shape, **placed, "material": material})
    return _plain({"render": render, "camera": camera, "ambient": {"color": scene.ambient}, LIGHTS.name: lights,
                   OBJECTS.name: objects})


def _out_of_range(where: str, parts: list[str | int], index: int, length: int) -> SceneError:
    array = show_path(parts)
    holder = f"the scene has {length or 'no'} [[{array}]] table{'' if length == 1 else 's'}" if len(parts) == 1 \
        else f"'{array}' has {length or 'no'} entr{'y' if length == 1 else 'ies'}"
    span = f", {array}[0] to {array}[{length - 1}]" if length else ""
    return SceneError(f"{where}: index {index} of '{array}' is out of range; {holder}{span}.")


def _put(data: dict, parts: list[str | int], value: Any, where: str) -> bool:
    """Put `value` at the path; False when the path names an array the scene does not have (checked later)."""
    node: Any = data
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        above = show_path(parts[:i])
        if isinstance(part, int):
            if not isinstance(node, list):
                raise SceneError(f"{where}: '{above}' is {'a table' if isinstance(node, dict) else 'a value'}, "
                                 f"not an array, so '{above}[{part}]' names nothing.")
            if part >= len(node):
                raise _out_of_range(where, parts[:i], part, len(node))
        elif not isinstance(node, dict):
            raise SceneError(f"{where}: '{above}' is {'an array' if isinstance(node, list) else 'a value'}, not a "
                             f"table, so '{above}.{part}' names nothing.")
        elif part not in node and not last:
            if isinstance(parts[i + 1], int):
                node[part] = []
                return False
            node[part] = {}
        if last:
            node[part] = value
        else:
            node = node[part]
    return True


def _switch_type(data: dict, parts: list[str | int], value: Any) -> None:
    """A path that changes an object's shape (`primitive`, `mesh`) or a light's `type` keeps only the keys the new
    kind has: the defaults `to_data` wrote for the old one (an icosphere's radius) would be refused as keys the
    new one lacks, in a message about a key the user never wrote."""
    if len(parts) != 3 or not isinstance(parts[1], int) or parts[0] not in (OBJECTS.name, LIGHTS.name):
        return
    tables = data.get(parts[0])
    if not isinstance(tables, list) or parts[1] >= len(tables) or not isinstance(tables[parts[1]], dict):
        return
    table = tables[parts[1]]
    if parts[0] == OBJECTS.name and parts[2] in ("primitive", "mesh"):
        for key in ("primitive", "mesh", *PARAM_KEYS):
            table.pop(key, None)
    elif parts[0] == LIGHTS.name and parts[2] == "type" and value in LIGHT_TYPES and value != table.get("type"):
        keep = set(light_keys(value))
        for key in [k for k in table if k not in keep]:
            del table[key]


_BARE_STRING = re.compile(r"[A-Za-z][^\n\r\"'=\[\]{}]*")
"""A value that is no TOML but reads as a word (gouraud, meshes/bunny.obj): taken as a string."""


def parse_set(argument: str) -> tuple[str, object]:
    """'objects[0].material.shininess=10' -> ('objects[0].material.shininess', 10); the value read as TOML."""
    path, eq, text = argument.partition("=")
    if not eq or not path.strip():
        raise SceneError(f"--set {argument!r}: PATH=VALUE was expected (e.g. --set objects[0].material.shininess=10), "
                         f"but {'there is no' if not eq else 'nothing stands before the'} '='.")
    text = text.strip()
    overrun = scan(f"v = {text}").overrun
    if overrun is not None and _BARE_STRING.fullmatch(text):
        overrun = scan(f"v = '{text}'").overrun  # a bare word is a string: the string cap, not the number cap
        if overrun is None:
            return path.strip(), text
    if overrun is not None:
        raise SceneError(f"--set {brief(path.strip())}=...: the value holds {overrun[1]}.")
    try:
        parsed = tomllib.loads(f"v = {text}")
    except tomllib.TOMLDecodeError as exc:
        if _BARE_STRING.fullmatch(text):
            return path.strip(), text
        reason = re.sub(r"\s*\(at.*\)$", "", str(exc))
        raise SceneError(f"--set {brief(argument)!r}: the value {brief(text)!r} is not a TOML value ({reason}); a "
                         "number, true or false, a quoted string, a word, or an array like [1, 0.2, 0.2] was "
                         "expected.") from None
    if list(parsed) != ["v"]:
        raise SceneError(f"--set {argument!r}: the value {text!r} holds more than one value; one TOML value was "
                         "expected.")
    return path.strip(), parsed["v"]


def with_values(scene: Scene, values: Mapping[str, Any], origin: Mapping[str, str] | str = "with_values") -> Scene:
    """See `Scene.with_values`."""
    if not isinstance(values, Mapping):
        raise ArgumentError(f"with_values({values!r}): a dict of key path -> value was expected, e.g. "
                            "{'objects[0].material.shininess': 10}.")
    path = scene.path or Path("<scene>")
    data = to_data(scene)
    origins: dict[str, str] = {}
    missing: list[tuple[str, list[str | int]]] = []
    parsed = []
    for key, value in values.items():
        given = origin if isinstance(origin, str) else origin.get(key, "with_values")
        where = f"{path}, {given}"
        parts = parse_path(key, where)
        origins[show_path(parts)] = given
        parsed.append((where, parts, _plain(value)))
    for _, parts, value in parsed:
        _switch_type(data, parts, value)
    for where, parts, value in parsed:
        if not _put(data, parts, value, where):
            missing.append((where, parts))
    edited = parse_scene(data, path, scene.text, origins)
    for where, parts in missing:
        first = next(i for i, p in enumerate(parts) if isinstance(p, int))
        raise _out_of_range(where, parts[:first], parts[first], 0)
    return edited


register_editor(with_values)
