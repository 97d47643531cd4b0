"""Drop the functions and constants a composed program never uses, so the printed program has no dead helpers.

A scene with ks = 0 compiles no specular code, and then `safe_pow` has no caller left; ambient mode calls
neither `shade` nor `safe_normalize`. Which helpers remain depends on the mode's stage files as much as on
the defines, so this runs on the composed text after the lab's `#if` groups are resolved.

It is conservative: a top-level function definition or `const` declaration is removed only when its name
appears nowhere else in the program (calls, other declarations, macro bodies, conditions the compiler
decides) and it fills whole lines with no directive among them; `main` always stays. See `drop_unused`
for when a definition's own uses still count. A function's comment
directly above it goes with it. Nothing is removed from a program whose braces do not balance or that
pastes tokens (`##`), where names could be built that this cannot see.
"""

from __future__ import annotations

import re
from collections import Counter
from itertools import chain
from dataclasses import dataclass

from .glsl_preprocess import Line

_TOKEN = re.compile(r"[A-Za-z_]\w*|\d[\w.]*|\S")
_IDENTIFIER = re.compile(r"[A-Za-z_]\w*")


@dataclass(frozen=True, eq=False)
class _Definition:
    """A top-level function (or, `function=False`, a `const`) named `name` on lines `first`..`last` of the program."""

    name: str
    first: int
    last: int
    function: bool


def _whole_lines(tokens: list[tuple[int, str]], start: int, end: int, lines: list[Line]) -> bool:
    """Tokens start..end occupy their lines alone, and no directive sits between them."""
    first, last = tokens[start][0], tokens[end][0]
    if start > 0 and tokens[start - 1][0] == first:
        return False
    if end + 1 < len(tokens) and tokens[end + 1][0] == last:
        return False
    return all(lines[i].directive() is None for i in range(first, last + 1))


def _definitions(lines: list[Line]) -> list[_Definition] | None:
    """Top-level function definitions and single `const` declarations; None if the braces do not balance."""
    tokens = [(i, t) for i, line in enumerate(lines) if line.directive() is None for t in _TOKEN.findall(line.code)]
    out: list[_Definition] = []
    braces = parens = 0
    start, open_at, comma = 0, -1, False
    function: str | None = None
    for k, (_, tok) in enumerate(tokens):
        if tok == "(":
            if braces == 0 and parens == 0:
                open_at = k
            parens += 1
        elif tok == ")":
            parens -= 1
        elif tok == "{":
            if braces == 0 and parens == 0 and tokens[k - 1][1] == ")" and start < open_at - 1:
                name = tokens[open_at - 1][1]
                function = name if _IDENTIFIER.fullmatch(name) else None
            braces += 1
        elif tok == "}":
            braces -= 1
            if braces == 0 and parens == 0:
                if function is not None and _whole_lines(tokens, start, k, lines):
                    out.append(_Definition(function, tokens[start][0], tokens[k][0], True))
                function, start, comma = None, k + 1, False
        elif tok == "," and braces == 0 and parens == 0:
            comma = True
        elif tok == ";" and braces == 0 and parens == 0:
            words = [t for _, t in tokens[start:k]]
            if words[:1] == ["const"] and "=" in words and not comma and _whole_lines(tokens, start, k, lines):
                name = words[words.index("=") - 1]
                if _IDENTIFIER.fullmatch(name):
                    out.append(_Definition(name, tokens[start][0], tokens[k][0], False))
            start, comma = k + 1, False
        if braces < 0 or parens < 0:
            return None
    return out if braces == 0 and parens == 0 else None


def _is_comment(line: Line) -> bool:
    return line.number is not None and not line.code.strip() and any(r.strip() for r in line.raw)


def _is_blank(line: Line) -> bool:
    return line.number is not None and not any(r.strip() for r in line.raw)


def drop_unused(lines: list[Line], left_out: list[Line] = ()) -> list[Line]:
    """The program without the definitions it does not need, with their comments, and with runs of blank
    lines shortened to one. `left_out` holds the lines of the branches the lab dropped for this scene.

    Two reasons to go: nothing at all names the definition, not even `left_out` (ambient mode never calls
    `shade`); or every use of it was left out for this scene's features, directly or inside definitions
    that went for this reason (`safe_pow` when ks = 0). What a definition of the first kind uses stays, so
    an edit there is still compiled and its errors shown.
    """
    if any("##" in line.code for line in lines if line.directive() is not None):
        return _squeezed(lines)
    definitions = _definitions(lines)
    if not definitions:
        return _squeezed(lines)
    names = [_IDENTIFIER.findall(line.code) for line in lines]
    uses: Counter[str] = Counter(chain.from_iterable(names))
    own: Counter[str] = Counter()
    for d in definitions:
        for i in range(d.first, d.last + 1):
            own[d.name] += names[i].count(d.name)
    left_out_uses = Counter(name for line in left_out for name in _IDENTIFIER.findall(line.code))
    unnamed = {d.name for d in definitions if d.name != "main" and uses[d.name] == own[d.name]
               and not left_out_uses[d.name]}
    dropped = [d for d in definitions if d.name in unnamed]
    remaining = [d for d in definitions if d.name not in unnamed]
    while True:
        unused = {d.name for d in remaining if d.name != "main" and uses[d.name] == own[d.name]}
        if not unused:
            break
        for d in remaining:
            if d.name in unused:
                dropped.append(d)
                for i in range(d.first, d.last + 1):
                    uses.subtract(names[i])
                    own[d.name] -= names[i].count(d.name)
        remaining = [d for d in remaining if d.name not in unused]
    removed: set[int] = set()
    for d in dropped:
        removed.update(range(d.first, d.last + 1))
        above = d.first - 1
        while d.function and above >= 0 and _is_comment(lines[above]) and lines[above].source == lines[d.first].source:
            removed.add(above)
            above -= 1
        if d.function and d.last + 1 < len(lines) and _is_blank(lines[d.last + 1]):
            removed.add(d.last + 1)
        elif d.function and above >= 0 and _is_blank(lines[above]):
            removed.add(above)
    return _squeezed([line for i, line in enumerate(lines) if i not in removed])


def _squeezed(lines: list[Line]) -> list[Line]:
    """Runs of blank lines (left where groups and definitions were taken out) shortened to one."""
    out: list[Line] = []
    for line in lines:
        if _is_blank(line) and (not out or _is_blank(out[-1]) or out[-1].number is None):
            continue
        out.append(line)
    return out
