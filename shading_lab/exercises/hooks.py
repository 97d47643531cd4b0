"""Exercise hooks: the pieces of the shipped shaders an exercise's harness replaces (docs/exercises.md).

A shipped shader file marks a piece with comment lines, which the lab's renderer reads as comments:

    // exercise-hook: NAME              a point (code may be added there)
    // exercise-hook: NAME begin        a region (the lines up to the end marker may be replaced)
    // exercise-hook: NAME end

A harness fills the hook NAME with its file `NAME.hook.glsl`. In the composed copy the marker line (the begin
line of a region) becomes `#include "NAME.hook.glsl"` and the region's other lines become empty, so every line
of the shipped file keeps its number and a compiler message names the shipped file's line, or the hook file's,
or the student's. The model is written once, in shaders/; the harness holds only the glue.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass

HOOK_SUFFIX = ".hook.glsl"
_MARKER = re.compile(r"[ \t]*//[ \t]*exercise-hook\b(.*)$")
_CONDITIONAL = re.compile(r"[ \t]*#[ \t]*(if|ifdef|ifndef|endif)\b")
_FORM = re.compile(r":[ \t]*([a-z0-9]+(?:-[a-z0-9]+)*)(?:[ \t]+(begin|end))?[ \t]*$")
FORMS = "'// exercise-hook: NAME' (a point) or '// exercise-hook: NAME begin' ... '// exercise-hook: NAME end'"


class HookError(Exception):
    """A shader file whose hook markers cannot be read (`where` is file:line)."""


@dataclass(frozen=True)
class Hook:
    """A marked piece: `first` is the marker's (or begin marker's) 0-based line, `last` the end marker's."""

    name: str
    first: int
    last: int


def hook_name(file_name: str) -> str | None:
    """The hook a harness file fills (`specular.hook.glsl` fills `specular`), None for any other file."""
    return file_name[:-len(HOOK_SUFFIX)] if file_name.endswith(HOOK_SUFFIX) else None


def find_hooks(text: str, shown: str) -> dict[str, Hook]:
    """The hooks a shader file marks, by name; `HookError` for a malformed, unclosed or repeated marker."""
    found: dict[str, Hook] = {}
    opened: tuple[str, int] | None = None
    depth = 0
    for i, line in enumerate(text.split("\n")):
        conditional = _CONDITIONAL.match(line)
        if conditional and opened is not None:
            depth += -1 if conditional.group(1) == "endif" else 1
            if depth < 0:
                raise HookError(f"{shown}:{i + 1}: this #endif closes a group opened before the hook '{opened[0]}' "
                                f"begun on line {opened[1] + 1}; a region holds whole #if groups only.")
        m = _MARKER.match(line)
        if not m:
            continue
        form = _FORM.match(m.group(1))
        if not form:
            raise HookError(f"{shown}:{i + 1}: '{line.strip()}' is not a hook marker; {FORMS} was expected.")
        name, kind = form.groups()
        if opened is not None and (kind != "end" or name != opened[0]):
            raise HookError(f"{shown}:{i + 1}: the hook '{opened[0]}' begun on line {opened[1] + 1} is not ended "
                            f"before this marker; '// exercise-hook: {opened[0]} end' was expected first.")
        if kind == "end":
            if opened is None:
                raise HookError(f"{shown}:{i + 1}: '// exercise-hook: {name} end' without its begin marker.")
            if depth:
                raise HookError(f"{shown}:{i + 1}: the hook '{name}' ends inside an #if group opened within it; a "
                                "region holds whole #if groups only.")
            found[name] = Hook(name, opened[1], i)
            opened = None
            continue
        if name in found:
            raise HookError(f"{shown}:{i + 1}: the hook '{name}' is marked twice (first on line "
                            f"{found[name].first + 1}); a hook name stands once.")
        if kind == "begin":
            opened, depth = (name, i), 0
        else:
            found[name] = Hook(name, i, i)
    if opened is not None:
        raise HookError(f"{shown}:{opened[1] + 1}: the hook '{opened[0]}' is never ended; "
                        f"'// exercise-hook: {opened[0]} end' was expected.")
    return found


def fill(text: str, hooks: Mapping[str, Hook], names: set[str]) -> str:
    """`text` with each hook in `names` replaced by an `#include` of its hook file; line numbers are kept."""
    lines = text.split("\n")
    for name in names:
        hook = hooks[name]
        lines[hook.first] = f'#include "{name}{HOOK_SUFFIX}"'
        lines[hook.first + 1:hook.last + 1] = [""] * (hook.last - hook.first)
    return "\n".join(lines)
