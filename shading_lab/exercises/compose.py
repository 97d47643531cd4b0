"""The shader folder a submission is rendered with (docs/exercises.md, "Shader composition").

1. a copy of the shipped shaders/ (or of the submission, when it is a full edited copy of shaders/),
2. every file of the exercise's harness/ copied over it; a harness file `NAME.hook.glsl` fills the hook NAME
   that a shaders/ file marks (`hooks`), so the harness holds only the glue and the model stays in shaders/,
3. the submission's files named in exercise.toml's [[files]] copied over that.

The folder holds plain copies only, so `#include` (which never leaves the shader folder) reaches nothing but
the exercise and the submission. Submissions are untrusted: only regular files are read (no links), each at
most MAX_FILE_BYTES, and nothing in them is run but GLSL, in the grading child process.
"""

from __future__ import annotations

import hashlib
import os
import stat
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from .. import modes as registry
from ..errors import ExerciseError
from ..paths import SHADER_DIR
from ..safe_files import UnusableFile, read_regular
from .endless import endless_loop
from .hooks import HOOK_SUFFIX, Hook, HookError, find_hooks, fill, hook_name
from .model import Exercise, Mistake

MAX_FILE_BYTES = 256 << 10
"""A student's GLSL file: at most 256 KiB (a compile bomb needs more, or is caught by the time limit)."""
MAX_FOLDER_FILES = 64
"""A full copy of shaders/ holds about 30 files; more are refused."""
SHADER_SUFFIXES = (".glsl", ".vert", ".frag", ".geom")


class Refused(Exception):
    """A submission the grader does not run (a link, a special file, a file too large, a missing file)."""


@dataclass(frozen=True)
class Sources:
    """The files of a composed shader folder, by name: what is written, hashed and cached on."""

    files: dict[str, bytes]

    def digest(self) -> str:
        h = hashlib.sha256()
        for name in sorted(self.files):
            h.update(name.encode() + b"\0" + hashlib.sha256(self.files[name]).digest())
        return h.hexdigest()

    def write(self, folder: Path) -> Path:
        folder.mkdir(parents=True, exist_ok=True)
        for name, data in self.files.items():
            (folder / name).parent.mkdir(parents=True, exist_ok=True)
            (folder / name).write_bytes(data)
        return folder


def _read_file(path: Path, shown: str) -> bytes:
    try:
        info = os.lstat(path)
    except OSError:
        raise Refused(f"{shown}: does not exist; the exercise asks for this file.") from None
    if stat.S_ISLNK(info.st_mode):
        raise Refused(f"{shown}: is a symbolic link; only regular files are read from a submission.")
    try:
        return read_regular(path, MAX_FILE_BYTES, "a submitted shader file")
    except UnusableFile as exc:
        raise Refused(f"{shown}: {exc.reason}; a regular GLSL file of at most {MAX_FILE_BYTES >> 10} KiB was "
                      "expected.") from None


def _folder_files(folder: Path, shown: str) -> dict[str, bytes]:
    """Every shader file at the top of a folder, read as `_read_file` does."""
    names = sorted(p.name for p in folder.iterdir() if p.suffix in SHADER_SUFFIXES)
    if len(names) > MAX_FOLDER_FILES:
        raise Refused(f"{shown}: holds {len(names)} shader files; at most {MAX_FOLDER_FILES} were expected.")
    return {n: _read_file(folder / n, f"{shown}/{n}") for n in names}


def shipped_files(shaders: Path = SHADER_DIR) -> dict[str, bytes]:
    """Step 1: the shader folder the lab renders with (the shipped one, or `--shaders DIR`)."""
    return {p.name: p.read_bytes() for p in sorted(shaders.iterdir()) if p.is_file() and p.suffix in SHADER_SUFFIXES}


def is_full_copy(folder: Path) -> bool:
    """A full edited copy of shaders/: it holds lighting.glsl and every mode's stage files."""
    return all((folder / f).is_file() for f in ("lighting.glsl", *registry.stage_files()))


def read_submission(exercise: Exercise, submission: str | Path) -> tuple[dict[str, bytes], dict[str, bytes] | None]:
    """(the named student files, the full shader folder or None) of a submission: a folder, one file (for a
    one-file exercise) or a string of GLSL (the same); `Refused` says why it cannot be graded."""
    names = [f.path for f in exercise.files]
    if isinstance(submission, str) and not looks_like_path(submission):
        if len(names) != 1:
            raise Refused(f"a string of GLSL can only stand for a one-file exercise; {exercise.name} asks for "
                          f"{', '.join(names)} (give a folder).")
        data = submission.encode("utf-8")
        if len(data) > MAX_FILE_BYTES:
            raise Refused(f"the GLSL string is {len(data):,} bytes; at most {MAX_FILE_BYTES >> 10} KiB was expected.")
        return _refuse_endless_loops({names[0]: data}, lambda _: "the GLSL string"), None
    path = Path(submission)
    shown = str(path)
    if path.is_symlink():
        raise Refused(f"{shown}: is a symbolic link; a submission folder was expected.")
    if path.is_file():
        if len(names) != 1:
            raise Refused(f"{shown}: is one file, but {exercise.name} asks for {', '.join(names)}; a folder was "
                          "expected.")
        return _refuse_endless_loops({names[0]: _read_file(path, shown)}, lambda _: shown), None
    if not path.is_dir():
        raise Refused(f"{shown}: is not a folder; a submission folder holding {', '.join(names)} was expected.")
    if is_full_copy(path):
        base = _folder_files(path, shown)
        missing = [n for n in names if n not in base]
        if missing:
            raise Refused(f"{shown}: is a copy of shaders/ without {', '.join(missing)}; the exercise's files were "
                          "expected in it.")
        _refuse_endless_loops(base, lambda n: f"{shown}/{n}")
        return {n: base[n] for n in names}, base
    student = {n: _read_file(path / n, f"{shown}/{n}") for n in names}
    return _refuse_endless_loops(student, lambda n: f"{shown}/{n}"), None


def _refuse_endless_loops(files: dict[str, bytes], shown: Callable[[str], str]) -> dict[str, bytes]:
    """`files`, unless one holds a loop that can never end (`endless.py`): then `Refused`, naming its line."""
    for name, data in files.items():
        line = endless_loop(data.decode("utf-8", "replace"))
        if line is not None:
            raise Refused(f"{shown(name)}, line {line}: this loop's condition is always true and nothing in it "
                          "leaves it (no break, return or discard), so it never ends: a GPU hangs on it, and llvmpipe "
                          "stops it after 65,535 rounds and would grade what comes out. A loop that ends was expected.")
    return files


def looks_like_path(text: str) -> bool:
    """A string names a submission (rather than holding GLSL) when it is one line naming something that exists."""
    return "\n" not in text and len(text) < 4096 and Path(text).exists()


def harness_files(exercise: Exercise) -> dict[str, bytes]:
    folder = exercise.harness
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()} if folder.is_dir() else {}


def _marks(files: dict[str, bytes], shown: str) -> dict[str, tuple[str, dict[str, Hook]]]:
    """{hook name: (the file that marks it, that file's hooks)}; `HookError` for a bad or repeated marker."""
    out: dict[str, tuple[str, dict[str, Hook]]] = {}
    for name in sorted(files):
        text = files[name].decode("utf-8", "replace")
        if "exercise-hook" not in text:
            continue
        hooks = find_hooks(text, f"{shown}/{name}")
        for hook in hooks:
            if hook in out:
                raise HookError(f"{shown}/{name}: marks the hook '{hook}', which {out[hook][0]} marks too; a hook "
                                "name stands in one file.")
            out[hook] = (name, hooks)
    return out


def _filled(exercise: Exercise, harness: dict[str, bytes], base: dict[str, bytes] | None,
            shipped: dict[str, bytes], shaders: Path) -> dict[str, bytes]:
    """The step-1 files that hold the hooks the harness fills, filled. A submission's full copy is filled where
    its file marks every hook the harness fills there; a copy without those markers (made before them, or
    edited) gets the file of `shaders` instead, as if the harness replaced that file whole."""
    wanted = {n for n in map(hook_name, harness) if n is not None}
    if not wanted:
        return {}
    try:
        marked = _marks(shipped, str(shaders))
    except HookError as exc:
        raise ExerciseError(f"{exc} The exercises' harnesses fill these hooks.") from None
    unknown = sorted(wanted - set(marked))
    if unknown:
        name = unknown[0]
        raise ExerciseError(f"{exercise.harness}/{name}{HOOK_SUFFIX}: fills the hook '{name}', which no shader file "
                            f"in {shaders} marks; a line '// exercise-hook: {name}' (or '// exercise-hook: {name} "
                            f"begin' ... '{name} end' around the piece it replaces) was expected there, as the "
                            "shipped shaders/ have it.")
    try:
        theirs = _marks(base, "submission") if base is not None else {}
    except HookError:
        theirs = {}
    out = {}
    for file in sorted({marked[n][0] for n in wanted}):
        names = {n for n in wanted if marked[n][0] == file}
        own = all(n in theirs and theirs[n][0] == file for n in names)
        text, hooks = (base[file], theirs[min(names)][1]) if own else (shipped[file], marked[min(names)][1])
        out[file] = fill(text.decode("utf-8", "replace"), hooks, names).encode("utf-8")
    return out


def compose(exercise: Exercise, student: dict[str, bytes], base: dict[str, bytes] | None = None,
            shaders: Path = SHADER_DIR) -> Sources:
    """The three steps: `shaders` (or `base`, a submission's full copy), harness over them (hooks filled), the
    student's files."""
    shipped = shipped_files(shaders)
    files = dict(base if base is not None else shipped)
    harness = harness_files(exercise)
    files.update(_filled(exercise, harness, base, shipped, shaders))
    files.update(harness)
    files.update(student)
    return Sources(files)


def solution(exercise: Exercise, shaders: Path = SHADER_DIR) -> Sources:
    return compose(exercise, {f.path: (exercise.solution / f.path).read_bytes() for f in exercise.files},
                   shaders=shaders)


def starter(exercise: Exercise, shaders: Path = SHADER_DIR) -> Sources:
    return compose(exercise, {f.path: (exercise.starter / f.path).read_bytes() for f in exercise.files},
                   shaders=shaders)


def mutant(exercise: Exercise, mistake: Mistake, shaders: Path = SHADER_DIR) -> Sources:
    """The solution with the mistake's edits for this exercise applied (the catalogue checked they apply on the
    shipped shaders; on another `shaders` folder an edit that does not apply leaves that file as it is)."""
    files = dict(solution(exercise, shaders).files)
    for edit in mistake.edits_for(exercise.name):
        if edit.file not in files:
            continue
        text = files[edit.file].decode("utf-8", "replace")
        files[edit.file] = text.replace(edit.find, edit.replace, 1).encode("utf-8")
    return Sources(files)
