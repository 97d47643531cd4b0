"""The part of the GLSL preprocessor the lab runs itself: directives, comments, and its own feature conditions.

The lab resolves a conditional group only when every condition in it (`#if`, `#ifdef`, `#ifndef`, each
`#elif`) names nothing but the lab's feature defines (`features.DEFINE_NAMES`), integers, `defined`,
`!`, `&&`, `||`, comparisons and parentheses. Such a group is replaced by its taken branch, so a scene
compiles (and `shading-lab shader` prints) only the code it uses. Every other group goes to the GLSL
compiler whole, directives included, and the compiler decides; lab groups nested in it are still resolved.

Rules that keep this sound, each answered with a `ShaderError` naming file:line:
- unmatched `#elif`/`#else`/`#endif`, an `#if` never closed, `#elif`/`#else` after `#else`, a malformed
  condition the lab would resolve, a `/*` comment never closed;
- `#include` inside a group left to the compiler (the lab expands includes before the compiler runs, so
  it could not know whether they count); includes in a branch the lab drops are not read at all;
- `#define`/`#undef` of a lab define (the lab's values would no longer be the compiler's), `#line` (the
  lab numbers lines itself to map compiler messages to file:line), `#version` inside a conditional.
Comments and backslash continuations are handled as the C preprocessor does: a directive inside `/* */`
is a comment, and `/* */` or `\\` may spread one directive over several lines.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field

from .errors import ShaderError
from .features import DEFINE_NAMES

_NEWLINE = re.compile(r"\r\n|\r|\n")
_COMMENT_OR_QUOTE = re.compile(r'/\*|//|"')
_DIRECTIVE = re.compile(r"[ \t\f\v]*#[ \t\f\v]*([A-Za-z_]\w*)?(.*)$", re.S)
_IDENTIFIER = re.compile(r"[A-Za-z_]\w*$")
_MACRO_NAME = re.compile(r"([A-Za-z_]\w*)")
_INCLUDE_NAME = re.compile(r'\s*"([^"]+)"\s*$')
_PP_TOKEN = re.compile(r"\s*(\d\w*|[A-Za-z_]\w*|\|\||&&|==|!=|>=|<=|<<|>>|\S)")
_INTEGER = re.compile(r"(0[xX][0-9A-Fa-f]+|0[0-7]*|[1-9]\d*)[uU]?$")
_BEYOND_LAB_GRAMMAR = frozenset("+ - * / % ~ ^ & | << >> ? :".split())
"""Valid in a GLSL `#if` but not evaluated by the lab: a condition using them is left to the compiler."""
MAX_NESTING = 64
"""Conditional groups nest at most this deep (C guarantees 63 levels; deeper is refused, not a crash)."""
LAB_GRAMMAR = "integers, defined(NAME), !, &&, ||, ==, !=, <, >, <=, >= and parentheses"


@dataclass(frozen=True, eq=False)
class Line:
    """One logical line of a file: physical lines `number`.. (`raw`, as written) and their `code` without
    comments or continuations. `number` is None for lines the lab inserts (the `#define`s). Lines, includes and
    groups are occurrences in one parse and compare by identity (`eq=False`)."""

    source: int
    number: int | None
    raw: tuple[str, ...]
    code: str

    def directive(self) -> tuple[str, str] | None:
        """(name, rest) of a directive line, name '' for a lone `#`; None for code."""
        m = _DIRECTIVE.match(self.code)
        return (m.group(1) or "", m.group(2).strip()) if m else None


@dataclass(frozen=True, eq=False)
class Include:
    """An `#include "name"` the lab expands."""

    line: Line
    name: str


@dataclass(eq=False)
class Branch:
    """One branch of a group: its directive line, the condition, the nodes it holds."""

    line: Line
    kind: str
    condition: Callable[[Mapping[str, int]], bool] | None
    """None for `#else`, and for a condition the compiler decides."""
    body: list[Node] = field(default_factory=list)


@dataclass(eq=False)
class Group:
    """`#if … #endif` with its branches; `lab` when the lab resolves it."""

    branches: list[Branch]
    end: Line | None = None

    @property
    def lab(self) -> bool:
        return all(b.condition is not None for b in self.branches if b.kind != "else")


Node = Line | Include | Group


def logical_lines(text: str, name: str, source: int) -> list[Line]:
    """Split a file into logical lines: `\\` continuations join lines, a `/* */` comment spanning lines
    makes them one line (as in C, where it counts as one space), `//` comments end at the line's end."""
    physical = _NEWLINE.split(text)
    if physical[-1] == "":
        physical.pop()
    out: list[Line] = []
    raw: list[str] = []
    code: list[str] = []
    start, in_block, block_from = 0, False, 0
    i = 0
    while i < len(physical):
        first = i
        while physical[i].endswith("\\") and i + 1 < len(physical):
            i += 1
        group = physical[first:i + 1]
        body = "".join(p[:-1] for p in group[:-1]) + group[-1]
        i += 1
        raw.extend(group)
        j = 0
        while j < len(body):
            if in_block:
                end = body.find("*/", j)
                if end < 0:
                    break
                in_block, j = False, end + 2
                continue
            m = _COMMENT_OR_QUOTE.search(body, j)
            if not m:
                code.append(body[j:])
                break
            code.append(body[j:m.start()])
            if m.group() == "/*":
                in_block, block_from, j = True, first + 1, m.end()
                code.append(" ")
            elif m.group() == "//":
                break
            else:
                end = body.find('"', m.end())
                end = len(body) if end < 0 else end + 1
                code.append(body[m.start():end])
                j = end
        if in_block:
            continue
        out.append(Line(source, start + 1, tuple(raw), "".join(code)))
        start, raw, code = i, [], []
    if in_block:
        raise ShaderError(f"{name}:{block_from}: this /* comment is never closed with */; everything after it, "
                          "directives included, would be comment.")
    return out


def _tokens(expr: str) -> list[str]:
    tokens, pos = [], 0
    while pos < len(expr):
        m = _PP_TOKEN.match(expr, pos)
        if not m:
            break
        tokens.append(m.group(1))
        pos = m.end()
    return tokens


def _parse_condition(tokens: list[str]) -> Callable[[Mapping[str, int]], int]:
    """Recursive descent with C's precedence: || < && < == != < relational < unary !. Nothing reaches eval."""
    at = 0

    def peek() -> str | None:
        return tokens[at] if at < len(tokens) else None

    def take(expected: str | None = None) -> str:
        nonlocal at
        tok = peek()
        if tok is None:
            raise ValueError("it ends too early")
        if expected is not None and tok != expected:
            raise ValueError(f"'{expected}' was expected where '{tok}' stands")
        at += 1
        return tok

    def primary() -> Callable[[Mapping[str, int]], int]:
        tok = take()
        if tok == "(":
            inner = disjunction()
            take(")")
            return inner
        if tok == "!":
            operand = primary()
            return lambda d: int(not operand(d))
        if tok == "defined":
            paren = peek() == "("
            if paren:
                take()
            name = take()
            if not _IDENTIFIER.match(name):
                raise ValueError(f"defined needs a name, not '{name}'")
            if paren:
                take(")")
            return lambda d: int(name in d)
        if _INTEGER.match(tok):
            digits = tok.rstrip("uU")
            value = int(digits, 16) if digits[:2] in ("0x", "0X") else int(digits, 8) if digits.startswith("0") else int(digits)
            return lambda d: value
        if tok in DEFINE_NAMES:
            return lambda d: int(d.get(tok, 0))
        raise ValueError(f"'{tok}' is not an operand")

    def binary(operand: Callable[[], Callable], ops: dict[str, Callable[[int, int], bool]]) -> Callable[[], Callable]:
        def parse() -> Callable[[Mapping[str, int]], int]:
            left = operand()
            while peek() in ops:
                op, right, prev = ops[take()], operand(), left
                left = (lambda a, b, f: lambda d: int(f(a(d), b(d))))(prev, right, op)
            return left
        return parse

    relational = binary(primary, {"<": int.__lt__, ">": int.__gt__, "<=": int.__le__, ">=": int.__ge__})
    equality = binary(relational, {"==": int.__eq__, "!=": int.__ne__})
    conjunction = binary(equality, {"&&": lambda a, b: bool(a and b)})
    disjunction = binary(conjunction, {"||": lambda a, b: bool(a or b)})
    if not tokens:
        raise ValueError("it is empty")
    result = disjunction()
    if at != len(tokens):
        raise ValueError(f"'{tokens[at]}' follows a complete expression")
    return result


def lab_condition(kind: str, expr: str, where: str) -> Callable[[Mapping[str, int]], bool] | None:
    """The evaluator of a conditional directive if the lab resolves it, None if the compiler must decide.

    A condition that names only lab defines but cannot be parsed is a `ShaderError` (at `where`)."""
    tokens = _tokens(expr)
    if kind in ("ifdef", "ifndef"):
        if len(tokens) != 1 or not _IDENTIFIER.match(tokens[0]):
            raise ShaderError(f"{where}: #{kind} needs exactly one macro name, not '{expr}'.")
        if tokens[0] not in DEFINE_NAMES:
            return None
        name, wanted = tokens[0], kind == "ifdef"
        return lambda d: (name in d) == wanted
    names = [t for t in tokens if _IDENTIFIER.match(t) and t != "defined"]
    if any(n not in DEFINE_NAMES for n in names) or any(t in _BEYOND_LAB_GRAMMAR for t in tokens):
        return None
    try:
        evaluate = _parse_condition(tokens)
    except RecursionError:
        raise ShaderError(f"{where}: #{kind}: the condition nests too deeply to be read.") from None
    except ValueError as exc:
        raise ShaderError(f"{where}: #{kind} {expr}: the condition cannot be read ({exc}); the lab evaluates "
                          f"conditions on its feature defines made of {LAB_GRAMMAR}.") from None
    return lambda d: bool(evaluate(d))


def _check_plain_directive(name: str, rest: str, where: str) -> None:
    m = _MACRO_NAME.match(rest)
    word = m.group(1) if m else ""
    if name in ("define", "undef") and word in DEFINE_NAMES:
        raise ShaderError(f"{where}: #{name} {word}: {word} is one of the lab's feature defines, set from the scene "
                          f"({', '.join(DEFINE_NAMES)}); a shader may test it but not change it. Use a name of your own.")
    if name == "line":
        raise ShaderError(f"{where}: #line is not allowed in the lab's shaders: the lab numbers lines itself so that "
                          "compiler messages name the file and line.")


def parse(text: str, name: str, source: int) -> list[Node]:
    """A file as a tree of code lines, includes and conditional groups; malformed directives are ShaderErrors."""
    root: list[Node] = []
    open_groups: list[Group] = []
    body = root
    for line in logical_lines(text, name, source):
        d = line.directive()
        if d is None:
            body.append(line)
            continue
        word, rest = d
        where = f"{name}:{line.number}"
        if word in ("if", "ifdef", "ifndef"):
            if len(open_groups) >= MAX_NESTING:
                raise ShaderError(f"{where}: conditionals nested deeper than {MAX_NESTING} levels.")
            group = Group([Branch(line, word, lab_condition(word, rest, where))])
            body.append(group)
            open_groups.append(group)
            body = group.branches[-1].body
        elif word in ("elif", "else", "endif"):
            if not open_groups:
                raise ShaderError(f"{where}: #{word} without an #if, #ifdef or #ifndef before it.")
            group = open_groups[-1]
            last = group.branches[-1]
            if word != "elif" and rest:
                raise ShaderError(f"{where}: #{word} takes nothing after it, not '{rest}'.")
            if word == "endif":
                group.end = line
                open_groups.pop()
                body = open_groups[-1].branches[-1].body if open_groups else root
                continue
            if last.kind == "else":
                raise ShaderError(f"{where}: #{word} after the #else of line {last.line.number}; "
                                  "#else must be the group's last branch.")
            cond = lab_condition(word, rest, where) if word == "elif" else None
            group.branches.append(Branch(line, word, cond))
            body = group.branches[-1].body
        elif word == "include":
            m = _INCLUDE_NAME.match(rest)
            if not m:
                raise ShaderError(f'{where}: #include {rest}: a file name in double quotes was expected, '
                                  'as in #include "lighting.glsl".')
            body.append(Include(line, m.group(1)))
        else:
            if word == "version" and open_groups:
                raise ShaderError(f"{where}: #version inside a conditional; it must be the first line of a stage file.")
            _check_plain_directive(word, rest, where)
            body.append(line)
    if open_groups:
        first = open_groups[-1].branches[0]
        raise ShaderError(f"{name}:{first.line.number}: #{first.kind} is never closed: no #endif before the end "
                          "of the file.")
    return root


def active(nodes: list[Node], defines: Mapping[str, int], name: str,
           within: Group | None = None) -> Iterator[Line | Include]:
    """The lines and includes that remain for these defines, in order: lab groups resolved, others kept
    whole (`within` is the outermost such group, where an #include cannot be expanded soundly)."""
    for node in nodes:
        if isinstance(node, Line):
            yield node
        elif isinstance(node, Include):
            if within is not None:
                opened = within.branches[0].line
                raise ShaderError(
                    f"{name}:{node.line.number}: #include inside '{opened.code.strip()}' (line {opened.number}), a "
                    "condition the GLSL compiler decides, not the lab; the lab expands includes before the compiler "
                    "runs. Move the #include outside that group, or make its condition use only the lab's feature "
                    f"defines ({', '.join(DEFINE_NAMES)}).")
            yield node
        elif node.lab:
            for branch in node.branches:
                if branch.condition is None or branch.condition(defines):
                    yield from active(branch.body, defines, name, within)
                    break
        else:
            for branch in node.branches:
                yield branch.line
                yield from active(branch.body, defines, name, within or node)
            assert node.end is not None
            yield node.end


def _all_lines(nodes: list[Node]) -> Iterator[Line]:
    for node in nodes:
        if isinstance(node, Line):
            yield node
        elif isinstance(node, Include):
            yield node.line
        else:
            for branch in node.branches:
                yield branch.line
                yield from _all_lines(branch.body)


def inactive(nodes: list[Node], defines: Mapping[str, int]) -> Iterator[Line]:
    """The lines of the branches the lab drops for these defines: what `active` leaves out."""
    for node in nodes:
        if not isinstance(node, Group):
            continue
        taken = None
        if node.lab:
            taken = next((b for b in node.branches if b.condition is None or b.condition(defines)), None)
        for branch in node.branches:
            if node.lab and branch is not taken:
                yield from _all_lines(branch.body)
            else:
                yield from inactive(branch.body, defines)
