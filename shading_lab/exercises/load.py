"""`load_exercise(folder)` and `load_catalogue(path)`: read (regular files, size-capped), parse and validate.

Every problem is an `ExerciseError` naming the file, the key and what was expected; the catalogue's edits are
checked against the composed solutions at load, so an entry whose `find` no longer occurs exactly once is
refused there, not silently never matched.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from .. import modes as registry
from ..errors import ExerciseError, LabError
from ..safe_files import UnusableFile, read_regular
from ..scene import MAX_SIZE, load_scene
from .model import DEFAULT_SIZE, Catalogue, Check, Edit, Exercise, Mistake, StudentFile

MAX_TOML_BYTES = 1 << 20
"""exercise.toml and catalogue.toml: at most 1 MiB each."""
MAX_TOLERANCE = 100.0
EXERCISE_KEYS = ("title", "instructions", "files", "grading", "checks")
FILE_KEYS = ("path", "functions")
GRADING_KEYS = ("size", "tolerance")
CHECK_KEYS = ("name", "scene", "modes", "points")
MISTAKE_KEYS = ("id", "title", "hint", "edit")
EDIT_KEYS = ("exercise", "file", "find", "replace")


def read_toml(path: Path, what: str) -> dict[str, Any]:
    """A TOML file read as a regular file of at most MAX_TOML_BYTES; every failure is an ExerciseError."""
    try:
        raw = read_regular(path, MAX_TOML_BYTES, what)
    except UnusableFile as exc:
        reason = "does not exist" if exc.kind == "missing" else exc.reason
        raise ExerciseError(f"{path}: {reason}; {what} (a regular TOML file of at most 1 MiB) was expected.") from None
    try:
        return tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise ExerciseError(f"{path}: is not UTF-8 text (byte {exc.start}); {what} was expected.") from None
    except (tomllib.TOMLDecodeError, ValueError, RecursionError) as exc:
        raise ExerciseError(f"{path}: is not valid TOML ({str(exc)[:160]}); {what} was expected.") from None


class _Keys:
    """Reads one TOML table of a file, naming the file and the key in every message."""

    def __init__(self, path: Path, table: dict, where: str, allowed: tuple[str, ...]):
        self.path, self.table, self.where = path, table, where
        unknown = sorted(set(table) - set(allowed))
        if unknown:
            raise ExerciseError(f"{path}: key '{self._key(unknown[0])}' is not a key of {where or 'the file'}; "
                                f"the keys there are: {', '.join(allowed)}.")

    def _key(self, key: str) -> str:
        return f"{self.where}.{key}" if self.where else key

    def fail(self, key: str, expected: str) -> ExerciseError:
        value = self.table.get(key)
        shown = repr(value) if len(repr(value)) <= 80 else repr(value)[:77] + "..."
        return ExerciseError(f"{self.path}: key '{self._key(key)}' is {shown}, but {expected} was expected.")

    def missing(self, key: str, expected: str) -> ExerciseError:
        return ExerciseError(f"{self.path}: {self.where or 'the file'} has no key '{key}'; {expected} was expected.")

    def string(self, key: str, default: str | None = None, nonempty: bool = True) -> str:
        if key not in self.table:
            if default is None:
                raise self.missing(key, "a string")
            return default
        value = self.table[key]
        if not isinstance(value, str) or (nonempty and not value.strip()):
            raise self.fail(key, "a non-empty string" if nonempty else "a string")
        return value

    def tables(self, key: str) -> list[dict]:
        value = self.table.get(key)
        if value is None:
            raise self.missing(key, f"at least one [[{self._key(key)}]] table")
        if not isinstance(value, list) or not value or not all(isinstance(v, dict) for v in value):
            raise self.fail(key, f"at least one [[{self._key(key)}]] table")
        return value


def _relative_name(keys: _Keys, key: str, what: str) -> str:
    name = keys.string(key)
    parts = Path(name).parts
    if Path(name).is_absolute() or ".." in parts or not parts:
        raise keys.fail(key, f"{what}, a relative path inside the folder (no '..')")
    return name


def _student_files(path: Path, data: dict) -> tuple[StudentFile, ...]:
    out = []
    for i, table in enumerate(_Keys(path, data, "", EXERCISE_KEYS).tables("files")):
        keys = _Keys(path, table, f"files[{i}]", FILE_KEYS)
        name = _relative_name(keys, "path", "the name of a file the student edits")
        functions = table.get("functions", [])
        if not isinstance(functions, list) or not all(isinstance(f, str) and f.isidentifier() for f in functions):
            raise keys.fail("functions", "a list of GLSL function names")
        out.append(StudentFile(name, tuple(functions)))
    names = [f.path for f in out]
    if len(set(names)) != len(names):
        raise ExerciseError(f"{path}: [[files]] names a file twice ({', '.join(names)}); each file once was expected.")
    return tuple(out)


def _grading(path: Path, data: dict) -> tuple[tuple[int, int], float]:
    table = data.get("grading", {})
    if not isinstance(table, dict):
        raise _Keys(path, data, "", EXERCISE_KEYS).fail("grading", "a [grading] table")
    keys = _Keys(path, table, "grading", GRADING_KEYS)
    size = table.get("size", list(DEFAULT_SIZE))
    if (not isinstance(size, list) or len(size) != 2
            or not all(isinstance(v, int) and not isinstance(v, bool) and 1 <= v <= MAX_SIZE for v in size)):
        raise keys.fail("size", f"[width, height], two integers from 1 to {MAX_SIZE}")
    tolerance = table.get("tolerance", 1.0)
    if isinstance(tolerance, bool) or not isinstance(tolerance, (int, float)) or not 0 < tolerance <= MAX_TOLERANCE:
        raise keys.fail("tolerance", f"a factor on compare's tolerance, greater than 0 and at most {MAX_TOLERANCE:g}")
    return (size[0], size[1]), float(tolerance)


def _checks(path: Path, folder: Path, data: dict) -> tuple[Check, ...]:
    out = []
    for i, table in enumerate(_Keys(path, data, "", EXERCISE_KEYS).tables("checks")):
        keys = _Keys(path, table, f"checks[{i}]", CHECK_KEYS)
        name = keys.string("name")
        scene_name = _relative_name(keys, "scene", "a scene file")
        modes = table.get("modes")
        known = registry.reference_names()
        if (not isinstance(modes, list) or not modes or not all(isinstance(m, str) and m in known for m in modes)
                or len(set(modes)) != len(modes)):
            raise keys.fail("modes", f"a list of distinct modes from {', '.join(known)}")
        points = table.get("points", 1)
        if isinstance(points, bool) or not isinstance(points, (int, float)) or not 0 <= points <= 1000:
            raise keys.fail("points", "a number of points per mode from 0 to 1000")
        scene_path = folder / scene_name
        try:
            scene = load_scene(scene_path)
        except LabError as exc:
            raise ExerciseError(f"{path}: key 'checks[{i}].scene' = {scene_name!r}: {exc}") from None
        hidden = Path(scene_name).parts[0] == "hidden"
        out.append(Check(name, scene_path.resolve(), scene_name, scene, tuple(modes), float(points), hidden))
    labels = [f"{c.name} [{m}]" for c in out for m in c.modes]
    twice = sorted({l for l in labels if labels.count(l) > 1})
    if twice:
        raise ExerciseError(f"{path}: the check {twice[0]!r} appears twice; each [[checks]] name once was expected.")
    return tuple(out)


def load_exercise(folder: str | Path) -> Exercise:
    """Read an exercise folder's exercise.toml and its scenes; `ExerciseError` names what is wrong."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ExerciseError(f"{folder}: is not a folder; an exercise folder holding exercise.toml was expected "
                            "(see docs/exercises.md).")
    path = folder / "exercise.toml"
    data = read_toml(path, "an exercise file")
    keys = _Keys(path, data, "", EXERCISE_KEYS)
    title = keys.string("title")
    instructions = keys.string("instructions", default="", nonempty=False)
    files = _student_files(path, data)
    size, tolerance = _grading(path, data)
    checks = _checks(path, folder, data)
    for sub in ("solution", "starter"):
        for f in files:
            if not (folder / sub / f.path).is_file():
                raise ExerciseError(f"{folder / sub / f.path}: does not exist; exercise.toml's [[files]] names "
                                    f"{f.path!r}, so {sub}/ must hold it.")
    return Exercise(folder.resolve(), title, instructions, files, size, tolerance, checks)


def load_catalogue(path: str | Path, exercises_root: str | Path | None = None) -> Catalogue:
    """Read catalogue.toml and check every edit against the composed solution of the exercise it names (the
    folder of that name beside the catalogue, or in `exercises_root`)."""
    from .compose import solution

    path = Path(path)
    root = Path(exercises_root) if exercises_root is not None else path.parent
    data = read_toml(path, "a mistake catalogue")
    keys = _Keys(path, data, "", ("mistake",))
    mistakes, seen = [], set()
    composed: dict[str, dict[str, bytes]] = {}  # each named exercise's composed solution, composed once
    for i, table in enumerate(keys.tables("mistake")):
        mk = _Keys(path, table, f"mistake[{i}]", MISTAKE_KEYS)
        mid = mk.string("id")
        if not all(c.isalnum() or c == "-" for c in mid) or mid in seen:
            twice = f" ('{mid}' is used twice)" if mid in seen else ""
            raise mk.fail("id", "a unique id of letters, digits and '-'" + twice)
        seen.add(mid)
        edits = []
        for j, et in enumerate(mk.tables("edit")):
            ek = _Keys(path, et, f"mistake[{i}].edit[{j}]", EDIT_KEYS)
            exercise = ek.string("exercise")
            file = _relative_name(ek, "file", "a file of the composed solution")
            find, replace = ek.string("find"), ek.string("replace", nonempty=False)
            if exercise not in composed:
                folder = root / exercise
                if not (folder / "exercise.toml").is_file():
                    raise ek.fail("exercise", f"the name of an exercise folder in {root}")
                composed[exercise] = solution(load_exercise(folder)).files
            source = composed[exercise].get(file)
            if source is None:
                raise ek.fail("file", f"a file of {exercise}'s composed solution (solution/, harness/ or shaders/)")
            text = source.decode("utf-8", "replace")
            count = text.count(find)
            if count != 1:
                raise ExerciseError(f"{path}: key 'mistake[{i}].edit[{j}].find' = {find!r} occurs {count} times in "
                                    f"{exercise}'s composed {file}; exactly once was expected (the catalogue must "
                                    "follow the solution).")
            edits.append(Edit(exercise, file, find, replace))
        mistakes.append(Mistake(mid, mk.string("title"), mk.string("hint"), tuple(edits)))
    return Catalogue(path.resolve(), tuple(mistakes))
