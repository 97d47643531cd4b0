"""GLSL source composition: `#include` resolution, feature `#define`s, `#line` markers, error mapping.

No OpenGL here, so the exact text every program compiles can be printed and tested without a GPU.
Each file of a program gets a GLSL source-string number; compiler messages such as `2:17(3): error`
are mapped back to `shaders/lighting.glsl:17(3): error`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from . import glsl_cache
from .errors import ShaderError
from .features import DEFINE_NAMES, Features
from .modes import mode as mode_entry
from .paths import SHADER_DIR
from .safe_files import UnusableFile, describe_size, read_regular

if TYPE_CHECKING:
    from .glsl_preprocess import Line

_SHIPPED = SHADER_DIR.resolve()
MAX_INCLUDE_DEPTH = 16
MAX_SHADER_BYTES = 1 << 20
"""The largest shader file read (1 MiB; the lab's largest is under 9 KB): a 50 MB file took 8-10 s and 470 MB to
refuse or compile, as mesh files have MAX_MESH_BYTES."""
LINE_BASE = 10000
"""`#line` numbers are `file_index * LINE_BASE + line`: Mesa reports the line but drops the source-string
number, so the file is encoded in the line number too (drivers that keep the source number agree)."""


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


def compose(path: Path, defines: dict[str, int], roots: tuple[Path, ...] = (SHADER_DIR,),
            texts: dict[Path, str] | None = None) -> tuple[str, tuple[Path, ...]]:
    """Expand includes once each (recursively, with cycle detection), insert defines after #version, resolve
    the `#if` groups on the lab's defines (glsl_preprocess) and drop what nothing uses (glsl_prune). `texts`, if
    given, receives the text of each file as it was read.

    An include in a branch the lab drops is not read and does not count as included."""
    from .glsl_preprocess import Include, Line, active, inactive, parse
    from .glsl_prune import drop_unused

    _check_defines(defines)
    files: list[Path] = []
    done: set[Path] = set()
    out: list[Line] = []
    left_out: list[Line] = []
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
            text = read_regular(file, MAX_SHADER_BYTES, "a shader file").decode("utf-8")
        except UnusableFile as exc:
            raise ShaderError(f"{display_path(file)}: {exc.reason}; a shader file (a regular file of at most "
                              f"{describe_size(MAX_SHADER_BYTES)}, MAX_SHADER_BYTES) was expected.") from None
        except UnicodeDecodeError as exc:
            raise ShaderError(f"{display_path(file)}: is not UTF-8 text (byte {exc.start}).") from None
        index, name = len(files), display_path(file)
        files.append(file)
        if texts is not None:
            texts[file] = text
        tree = parse(text, name, index)
        left_out.extend(inactive(tree, defines))
        for item in active(tree, defines, name):
            if isinstance(item, Include):
                emit(_resolve_include(item.name, file, roots), (*stack, file))
                continue
            if item.directive() is not None and item.directive()[0] == "version":
                if stack or version_seen:
                    raise ShaderError(f"{name}:{item.number}: #version may only appear once, at the top of a stage file.")
                if any(line.code.strip() for line in out):
                    raise ShaderError(f"{name}:{item.number}: #version must come before everything but comments.")
                version_seen = True
                inserted = ["\n".join(item.raw), *(f"#define {k} {v}" for k, v in defines.items())]
                out[:0] = [Line(index, None, (added,), added) for added in inserted]
                continue
            out.append(item)

    emit(path.resolve(), ())
    if not version_seen:
        raise ShaderError(f"{display_path(path)}: has no #version line; '#version 330 core' was expected on line 1.")
    return _numbered(drop_unused(out, left_out)), tuple(files)


def _numbered(lines: list[Line]) -> str:
    """The program's text with a `#line` marker wherever the next line is not the one the compiler expects."""
    out: list[str] = []
    expected: tuple[int, int] | None = None
    for line in lines:
        if line.number is not None and expected != (line.source, line.number):
            out.append(_line_directive(line.source, line.number))
        out.extend(line.raw)
        expected = None if line.number is None else (line.source, line.number + len(line.raw))
    return "\n".join(out) + "\n"


def stage_sources(files: dict[str, str], shader_dir: Path = SHADER_DIR,
                  defines: dict[str, int | bool] | None = None) -> dict[str, StageSource]:
    """The exact GLSL of each stage ({stage: file name in `shader_dir`}), composed with `defines` (none: a program
    of the lab's own that no scene feature shapes). The shipped folder's programs are kept composed between
    processes while their files are unchanged (`glsl_cache`); a folder of edits (`--shaders`, an exercise, the
    grader's) is composed afresh each time."""
    defines = defines or {}
    shipped = Path(shader_dir).resolve() == _SHIPPED
    composed = glsl_cache.load(files, shader_dir, defines, MAX_SHADER_BYTES) if shipped else None
    if composed is None:
        read: dict[str, dict[Path, str]] = {stage: {} for stage in files}
        composed = {stage: compose(shader_dir / name, defines, (shader_dir,), read[stage])
                    for stage, name in files.items()}
        if shipped:
            glsl_cache.store(files, shader_dir, defines, composed, read)
    return {stage: StageSource(stage, text, used) for stage, (text, used) in composed.items()}


def program_sources(mode: str, features: Features, shader_dir: Path = SHADER_DIR) -> dict[str, StageSource]:
    """The exact GLSL of each stage of a mode's program (its registry entry's files) for these features."""
    return stage_sources(dict(mode_entry(mode).stages), shader_dir, mode_features(mode, features).defines())
