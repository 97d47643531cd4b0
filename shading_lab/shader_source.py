"""GLSL source composition: `#include` resolution, feature `#define`s, `#line` markers, error mapping.

No OpenGL here, so the exact text every program compiles can be printed and tested without a GPU.
Each file of a program gets a GLSL source-string number; compiler messages such as `2:17(3): error`
are mapped back to `shaders/lighting.glsl:17(3): error`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from .errors import ShaderError
from .features import DEFINE_NAMES, Features
from .modes import mode as mode_entry
from .paths import SHADER_DIR

MAX_INCLUDE_DEPTH = 16
LINE_BASE = 10000
"""`#line` numbers are `file_index * LINE_BASE + line`: Mesa reports the line but drops the source-string
number, so the file is encoded in the line number too (drivers that keep the source number agree)."""
_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"\s*$')
_VERSION = re.compile(r"^\s*#\s*version\b")


@dataclass(frozen=True)
class StageSource:
    """The text of one shader stage as compiled, and the files behind its source-string numbers."""

    stage: str
    text: str
    files: tuple[Path, ...]

    def map_message(self, message: str) -> str:
        """Rewrite `N:L(C)` (Mesa) and `N(L)` (NVIDIA) locations in a compiler log to `file:L(C)`."""

        def where(line: str) -> str:
            index, number = divmod(int(line), LINE_BASE)
            name = display_path(self.files[index]) if 0 <= index < len(self.files) else f"<source {index}>"
            return f"{name}:{number}"

        out = re.sub(r"(?m)^\d+:(\d+)\((\d+)\)", lambda m: f"{where(m.group(1))}({m.group(2)})", message)
        out = re.sub(r"(?m)^\d+\((\d+)\)", lambda m: where(m.group(1)), out)
        return out


def display_path(path: Path) -> str:
    """A shader file as messages name it: relative to the project (shaders/lighting.glsl) where it can be."""
    try:
        return str(path.relative_to(SHADER_DIR.parent))
    except ValueError:
        return str(path)


def mode_features(mode: str, features: Features) -> Features:
    """The features a mode's program actually uses: an unlit mode (ambient) lights nothing."""
    if not mode_entry(mode).lit:
        return Features(ambient=features.ambient, diffuse=False, specular=False, guards=features.guards)
    return features


ProgramKey = tuple[str, Features]


def program_key(mode: str, features: Features) -> ProgramKey:
    """The identity of a program for one shader folder: its mode and the features it uses (the renderer's
    cache key for built programs and for failures alike)."""
    return (mode, mode_features(mode, features))


def _line_directive(index: int, line: int) -> str:
    return f"#line {index * LINE_BASE + line} {index}"


def _check_defines(defines: dict[str, int]) -> None:
    unknown = [name for name in defines if name not in DEFINE_NAMES]
    if unknown:
        raise ValueError(f"unknown shader feature define(s) {unknown}; known: {DEFINE_NAMES}")


def _resolve_include(name: str, including: Path, roots: tuple[Path, ...]) -> Path:
    for base in (including.parent, *roots):
        candidate = (base / name).resolve()
        if candidate.is_file() and any(candidate.is_relative_to(r.resolve()) for r in roots):
            return candidate
    raise ShaderError(f"{display_path(including)}: #include \"{name}\" names no file inside the shader folders "
                      f"({', '.join(str(r) for r in roots)}); includes may only reach files there.")


def compose(path: Path, defines: dict[str, int], roots: tuple[Path, ...] = (SHADER_DIR,)) -> tuple[str, tuple[Path, ...]]:
    """Expand includes once each (recursively, with cycle detection) and insert defines after #version."""
    _check_defines(defines)
    files: list[Path] = []
    done: set[Path] = set()
    out: list[str] = []
    version_seen = False

    def emit(file: Path, stack: tuple[Path, ...]) -> None:
        nonlocal version_seen
        if file in stack:
            chain = " -> ".join(display_path(p) for p in (*stack, file))
            raise ShaderError(f"{display_path(file)}: #include cycle: {chain}.")
        if len(stack) > MAX_INCLUDE_DEPTH:
            raise ShaderError(f"{display_path(file)}: includes nested deeper than {MAX_INCLUDE_DEPTH} levels.")
        if file in done:
            return
        done.add(file)
        try:
            lines = file.read_text(encoding="utf-8").splitlines()
        except OSError as exc:
            raise ShaderError(f"{display_path(file)}: cannot be read ({exc.strerror}).") from None
        index = len(files)
        files.append(file)
        out.append(_line_directive(index, 1))
        for number, line in enumerate(lines, start=1):
            if _VERSION.match(line):
                if stack or version_seen:
                    raise ShaderError(f"{display_path(file)}:{number}: #version may only appear once, at the top of a stage file.")
                version_seen = True
                out.pop()
                out.append(line)
                out.extend(f"#define {k} {v}" for k, v in defines.items())
                out.append(_line_directive(index, number + 1))
                continue
            m = _INCLUDE.match(line)
            if m:
                emit(_resolve_include(m.group(1), file, roots), (*stack, file))
                out.append(_line_directive(index, number + 1))
                continue
            out.append(line)

    emit(path.resolve(), ())
    if not version_seen:
        raise ShaderError(f"{display_path(path)}: has no #version line; '#version 330 core' was expected on line 1.")
    return "\n".join(out) + "\n", tuple(files)


_DIRECTIVE = re.compile(r"^\s*#\s*(if|ifdef|ifndef|elif|else|endif)\b(.*)$")
_LINE = re.compile(r"^#line (\d+) (\d+)$")
_TOKEN = re.compile(r"\s*(\d+|[A-Za-z_]\w*|\|\||&&|==|!=|>=|<=|[()!<>])")


def _eval_condition(expr: str, defines: dict[str, int]) -> bool:
    """Evaluate a `#if` expression over the feature defines (ints, names, defined(), ! && || and comparisons).

    A small recursive-descent parser: nothing is passed to eval, and an unknown construct is an error.
    """
    tokens: list[str] = []
    pos, expr = 0, expr.split("//")[0].strip()
    while pos < len(expr):
        m = _TOKEN.match(expr, pos)
        if not m:
            raise ValueError(f"unsupported #if expression {expr!r}")
        tokens.append(m.group(1))
        pos = m.end()
        while pos < len(expr) and expr[pos].isspace():
            pos += 1
    at = 0

    def peek() -> str | None:
        return tokens[at] if at < len(tokens) else None

    def take() -> str:
        nonlocal at
        at += 1
        return tokens[at - 1]

    def primary() -> int:
        tok = take()
        if tok == "(":
            value = disjunction()
            take()
            return value
        if tok == "!":
            return int(not primary())
        if tok == "defined":
            paren = peek() == "("
            if paren:
                take()
            name = take()
            if paren:
                take()
            return int(name in defines)
        if tok.isdigit():
            return int(tok)
        return int(defines.get(tok, 0))

    def comparison() -> int:
        left = primary()
        ops = {">": int.__gt__, "<": int.__lt__, ">=": int.__ge__, "<=": int.__le__, "==": int.__eq__, "!=": int.__ne__}
        while peek() in ops:
            op = ops[take()]
            left = int(op(left, primary()))
        return left

    def conjunction() -> int:
        value = comparison()
        while peek() == "&&":
            take()
            value = int(comparison() and value)
        return value

    def disjunction() -> int:
        value = conjunction()
        while peek() == "||":
            take()
            value = int(conjunction() or value)
        return value

    result = disjunction()
    if at != len(tokens):
        raise ValueError(f"unsupported #if expression {expr!r}")
    return bool(result)


def strip_inactive(text: str, defines: dict[str, int]) -> str:
    """Remove the code that `#if`/`#ifdef` blocks exclude for these defines, keeping `#line` numbering right.

    The printed program is then exactly what the compiler sees: a scene without spotlights has no
    spotlight code in it at all.
    """
    out: list[str] = []
    stack: list[tuple[bool, bool]] = []
    active = True
    source, line = 0, 0
    resync = False
    for raw in text.splitlines():
        m_line = _LINE.match(raw)
        if m_line:
            line, source = int(m_line.group(1)) - 1, int(m_line.group(2))
            out.append(raw)
            resync = False
            continue
        line += 1
        m = _DIRECTIVE.match(raw)
        if m:
            kind, rest = m.group(1), m.group(2).strip()
            if kind in ("if", "ifdef", "ifndef"):
                if kind == "if":
                    cond = _eval_condition(rest, defines)
                else:
                    cond = (rest.split()[0] in defines) == (kind == "ifdef")
                stack.append((active, cond))
                active = active and cond
            elif kind == "elif":
                parent, taken = stack[-1]
                cond = (not taken) and _eval_condition(rest, defines)
                stack[-1] = (parent, taken or cond)
                active = parent and cond
            elif kind == "else":
                parent, taken = stack[-1]
                stack[-1] = (parent, True)
                active = parent and not taken
            else:
                active = stack.pop()[0]
            resync = True
            continue
        if not active:
            resync = True
            continue
        if resync:
            out.append(f"#line {line} {source}")
            resync = False
        out.append(raw)
    return "\n".join(out) + "\n"


def program_sources(mode: str, features: Features, shader_dir: Path = SHADER_DIR) -> dict[str, StageSource]:
    """The exact GLSL of each stage of a mode's program (its registry entry's files) for these features."""
    stages = mode_entry(mode).stages
    defines = mode_features(mode, features).defines()
    out = {}
    for stage, name in stages.items():
        text, files = compose(shader_dir / name, defines, (shader_dir,))
        text = strip_inactive(text, defines)
        out[stage] = StageSource(stage, text, files)
    return out
