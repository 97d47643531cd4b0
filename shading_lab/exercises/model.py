"""Exercises and the mistake catalogue as plain data, as `load` reads them from exercise.toml and catalogue.toml."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..scene import Scene

DEFAULT_SIZE = (320, 240)
"""Render size of every check unless [grading] size says otherwise."""


@dataclass(frozen=True)
class StudentFile:
    """A file the student edits: its name inside the submission folder and the functions to write in it."""

    path: str
    functions: tuple[str, ...]


@dataclass(frozen=True)
class Check:
    """One [[checks]] entry: a scene graded in each of its modes, `points` per mode."""

    name: str
    scene_path: Path
    scene_name: str
    """The scene as exercise.toml writes it (relative to the exercise folder): what reports show."""
    scene: Scene
    modes: tuple[str, ...]
    points: float
    hidden: bool


@dataclass(frozen=True)
class GradedCheck:
    """One (scene, mode) pair of a check: the unit that passes or fails."""

    check: Check
    mode: str

    @property
    def label(self) -> str:
        return f"{self.check.name} [{self.mode}]"


@dataclass(frozen=True)
class Exercise:
    """An exercise folder: harness/, starter/, solution/, scenes/, hidden/ and what exercise.toml says of them."""

    folder: Path
    title: str
    instructions: str
    files: tuple[StudentFile, ...]
    size: tuple[int, int]
    tolerance: float
    checks: tuple[Check, ...]

    @property
    def name(self) -> str:
        """The folder's name: what catalogue edits name (`exercise = "01-ambient-diffuse"`)."""
        return self.folder.name

    @property
    def graded(self) -> tuple[GradedCheck, ...]:
        return tuple(GradedCheck(c, m) for c in self.checks for m in c.modes)

    @property
    def max_score(self) -> float:
        return float(sum(c.points * len(c.modes) for c in self.checks))

    @property
    def harness(self) -> Path:
        return self.folder / "harness"

    @property
    def solution(self) -> Path:
        return self.folder / "solution"

    @property
    def starter(self) -> Path:
        return self.folder / "starter"


@dataclass(frozen=True)
class Edit:
    """One planted change: in `file` of an exercise's composed solution, `find` (exactly once) becomes `replace`."""

    exercise: str
    file: str
    find: str
    replace: str


@dataclass(frozen=True)
class Mistake:
    """A catalogue entry: a stable id, a title, a hint in the lecture's terms and its edits."""

    id: str
    title: str
    hint: str
    edits: tuple[Edit, ...]

    def edits_for(self, exercise: str) -> tuple[Edit, ...]:
        return tuple(e for e in self.edits if e.exercise == exercise)


@dataclass(frozen=True)
class Catalogue:
    path: Path | None
    mistakes: tuple[Mistake, ...]

    def for_exercise(self, exercise: str) -> tuple[Mistake, ...]:
        """The mistakes with edits for this exercise (their mutants are what a student image is matched with)."""
        return tuple(m for m in self.mistakes if m.edits_for(exercise))

    def get(self, mistake_id: str) -> Mistake:
        return next(m for m in self.mistakes if m.id == mistake_id)


EMPTY_CATALOGUE = Catalogue(None, ())
