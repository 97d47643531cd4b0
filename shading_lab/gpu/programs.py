"""The GLSL programs of one GL context, built once however many drawers use them (`GpuResources.programs`).

A program is keyed by the text it compiles (each stage's composed source), not by a name or a folder: two
drawers asking for the same text share one program, a live reload that left a file alone builds nothing again,
and an edited file composes to new text, so a program of its old version is never handed out for it (while the
last good renderer, whose text is the old one, keeps drawing with its own). Clearing by folder could not tell
those two apart: it would drop the last good programs on a reload that does not build.

Every program's uniform blocks are bound once, when it is built, to their `shader_abi.BINDINGS`. A text that
failed to build raises the same `ShaderError` again without compiling (moderngl 5.13 leaks the program and the
stages compiled before a stage that fails, and a window asks for a broken program every frame); the failures
are kept per text and the files it names, so an edit (new text) is tried afresh.

Programs nobody holds are kept up to `max_programs`, least recently used going first, each with the vertex
arrays the mesh buffers bound to it. A drawer that keeps a program (its own vertex arrays, uniforms set once)
`hold`s it: the program then stays until the drawer's `release()` of it.
"""

from __future__ import annotations

from collections import OrderedDict
from typing import Iterator

import moderngl

from ..errors import ShaderError
from ..shader_abi import BINDINGS
from ..shader_source import StageSource, display_path
from .mesh_buffers import MeshBuffers

MAX_PROGRAMS = 64
"""Programs kept that no drawer holds (the comparison view of a scene with all four exact surfaces needs 16
exact-surface map programs and 4 modes' at once)."""
MAX_FAILED = 8
"""Texts remembered as failing to build."""

SourceKey = tuple[tuple[str, str], ...]
"""(stage, composed text) of each stage: what a program is."""


def source_key(sources: dict[str, StageSource]) -> SourceKey:
    return tuple([(stage, src.text) for stage, src in sources.items()])


def compile_program(ctx: moderngl.Context, sources: dict[str, StageSource]) -> moderngl.Program:
    """Build a program from composed stages (the caller's to release; drawers ask `ProgramCache` instead); a
    failure becomes a ShaderError with the log mapped to file:line."""
    kwargs = {"vertex": "vertex_shader", "geometry": "geometry_shader", "fragment": "fragment_shader"}
    try:
        return ctx.program(**{kwargs[s]: src.text for s, src in sources.items()})
    except moderngl.Error as exc:
        raise ShaderError("GLSL program failed to build:\n" + _map_log(str(exc), sources)) from None


def _map_log(log: str, sources: dict[str, StageSource]) -> str:
    """Map each stage's section of moderngl's log (headed 'vertex_shader' and so on) to file:line."""
    stage_of = {"vertex_shader": "vertex", "geometry_shader": "geometry", "fragment_shader": "fragment"}
    lines, out, current = log.splitlines(), [], None
    for line in lines:
        if line.strip() in stage_of:
            current = sources.get(stage_of[line.strip()])
            out.append(f"{stage_of[line.strip()]} stage:")
            continue
        if line.strip() == "GLSL Linker failed":
            current = None
            out.append("linking " + " + ".join(display_path(src.files[0]) for src in sources.values()) + ":")
            continue
        if set(line.strip()) == {"="} or line.strip() in ("GLSL Compiler failed", "Program"):
            continue
        out.append(current.map_message(line) if current is not None else line)
    return "\n".join(l for l in out if l.strip()).strip()


class _Entry:
    __slots__ = ("program", "holds")

    def __init__(self, program: moderngl.Program):
        self.program = program
        self.holds = 0


class HeldProgram:
    """One drawer's hold on a program of the cache: it reads as that GL program (its uniforms and blocks, vertex
    arrays made with it: every attribute and `program["name"]` pass through), and its `release()` gives the hold
    back instead of deleting what other drawers share. A released hold reads as nothing."""

    def __init__(self, program: moderngl.Program, cache: "ProgramCache", key: SourceKey):
        self._program: moderngl.Program | None = program
        self._cache: ProgramCache | None = cache
        self._key = key

    def __getattr__(self, name: str):
        return getattr(self._held(), name)

    def _held(self) -> moderngl.Program:
        program = self.__dict__.get("_program")
        if program is None:
            raise AttributeError("this hold on a shared program was released; its program is gone with it")
        return program

    def __getitem__(self, name: str):
        return self._held()[name]

    def __contains__(self, name: str) -> bool:
        return name in self._held()

    def __iter__(self):
        return iter(self._held())

    def release(self) -> None:
        cache, self._cache, self._program = self._cache, None, None
        if cache is not None:
            cache._let_go(self._key)


class ProgramCache:
    """The programs of one context, by their text; see the module's docstring. `meshes`: the mesh buffers
    whose vertex arrays are bound to these programs (released with them)."""

    def __init__(self, ctx: moderngl.Context, meshes: MeshBuffers | None = None, max_programs: int = MAX_PROGRAMS,
                 max_failed: int = MAX_FAILED):
        self.ctx, self.meshes = ctx, meshes
        self.max_programs, self.max_failed = max_programs, max_failed
        self._entries: OrderedDict[SourceKey, _Entry] = OrderedDict()
        self._failed: OrderedDict[tuple[SourceKey, tuple], str] = OrderedDict()
        self.builds = 0
        """Programs compiled so far, failures included (a test counts rebuilds with it)."""

    def get(self, sources: dict[str, StageSource]) -> moderngl.Program:
        """The program of these stages, built on first use (raising `ShaderError`, remembered). Kept only while
        it is among the `max_programs` used last or held: ask again for each use (a dictionary look-up) rather
        than keeping it, or `hold` it."""
        key = source_key(sources)
        entry = self._entries.get(key)
        if entry is None:
            entry = self._build(key, sources)
        else:
            self._entries.move_to_end(key)
        return entry.program

    def hold(self, sources: dict[str, StageSource]) -> HeldProgram:
        """`get`, kept until the returned program's `release()` (which releases only this hold): for a drawer
        that keeps the program, and vertex arrays or uniforms of it, from one draw to the next."""
        key = source_key(sources)
        program = self.get(sources)
        entry = self._entries[key]
        entry.holds += 1
        return HeldProgram(program, self, key)

    def _build(self, key: SourceKey, sources: dict[str, StageSource]) -> _Entry:
        failed_key = (key, tuple(src.files for src in sources.values()))
        failed = self._failed.get(failed_key)
        if failed is not None:
            raise ShaderError(failed)
        self.builds += 1
        try:
            program = compile_program(self.ctx, sources)
        except ShaderError as exc:
            self._failed[failed_key] = str(exc)
            while len(self._failed) > self.max_failed:
                self._failed.popitem(last=False)
            raise
        for name, binding in BINDINGS.items():
            if name in program._members:
                program[name].binding = binding
        entry = self._entries[key] = _Entry(program)
        self._trim()
        return entry

    def _let_go(self, key: SourceKey) -> None:
        entry = self._entries.get(key)
        if entry is not None:
            entry.holds -= 1
            self._trim()

    def _trim(self) -> None:
        loose = sum(1 for e in self._entries.values() if e.holds == 0)
        for key in list(self._entries):
            if loose <= self.max_programs:
                return
            if self._entries[key].holds == 0:
                self._drop(key)
                loose -= 1

    def _drop(self, key: SourceKey) -> None:
        program = self._entries.pop(key).program
        if self.meshes is not None:
            self.meshes.drop_vaos(program.glo)
        program.release()

    def __len__(self) -> int:
        return len(self._entries)

    def __iter__(self) -> Iterator[moderngl.Program]:
        return (entry.program for entry in self._entries.values())

    def release(self) -> None:
        """Release every program (held or not) and the vertex arrays bound to them."""
        for key in list(self._entries):
            self._drop(key)
        self._failed.clear()
