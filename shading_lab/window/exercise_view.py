"""A student's program against the solution, on one view (`view --exercise`, `Viewer(exercise=...)`).

The student's and the solution's shader folders are composed as the grader composes them (`exercises.compose`)
into two temporary folders, removed by `close()` (or at exit). `flip()` says which folder to draw with next; the
window's reload path compiles it, keeping the last good program on an error. `refresh()` composes the student's
folder again when a file of the submission changed, so an edit shows live (the window then sees the composed
folder change, as it sees any shader edit).
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Callable

from ..errors import LabError, ShaderError
from ..exercises.compose import Refused, compose, read_submission, solution
from ..exercises.load import load_exercise
from ..paths import SHADER_DIR
from .reloading import Reporter
from .session import Session
from .watch import Stamp, stamp

STUDENT, SOLUTION = "student", "solution"
NO_EXERCISE = "no exercise loaded (start with --exercise EXERCISE_DIR to flip to the solution)"


class ExerciseView:
    """The two composed folders of one exercise and which of them is shown (`showing`, `shader_dir`)."""

    def __init__(self, exercise_dir: str | Path, submission: str | Path | None = None):
        self.exercise = load_exercise(exercise_dir)
        self.submission = Path(submission) if submission is not None else self.exercise.starter
        self._temp = tempfile.TemporaryDirectory(prefix="shading-lab-exercise-")
        root = Path(self._temp.name)
        self.folders = {STUDENT: root / STUDENT, SOLUTION: root / SOLUTION}
        solution(self.exercise).write(self.folders[SOLUTION])
        self._stamps: dict[Path, Stamp] = {}
        self._full_copy = False
        try:
            self._compose_student()
        except LabError:
            self.close()
            raise
        self.showing = STUDENT

    @property
    def shader_dir(self) -> Path:
        return self.folders[self.showing]

    def first_scene(self) -> Path:
        """The scene of the exercise's first shown (not hidden) check: what `view --exercise` opens by default."""
        shown = [c for c in self.exercise.checks if not c.hidden] or list(self.exercise.checks)
        if not shown:
            raise LabError(f"{self.exercise.folder}/exercise.toml: has no [[checks]]; give a SCENE to view.")
        return shown[0].scene_path

    def _watched(self) -> list[Path]:
        if self.submission.is_dir():
            return [self.submission / f.path for f in self.exercise.files]
        return [self.submission]

    def _compose_student(self) -> None:
        self._stamps = {p: stamp(p) for p in self._watched()}
        try:
            student, base = read_submission(self.exercise, self.submission)
        except Refused as exc:
            raise LabError(f"--submission {exc}") from None
        self._full_copy = base is not None
        compose(self.exercise, student, base).write(self.folders[STUDENT])

    def refresh(self) -> bool:
        """Compose the student's folder again if a submitted file changed since; True when it was composed. A
        submission that cannot be read now (a file being saved, removed) raises `LabError` and keeps the folder."""
        if {p: stamp(p) for p in self._watched()} == self._stamps:
            return False
        self._compose_student()
        return True

    def student_paths(self, error: LabError) -> LabError:
        """A compiler message about a composed folder, naming the files it was composed from: the student's own
        file, the exercise's harness or the shipped shaders (each copy is byte for byte the same, so the line
        numbers hold)."""
        if not isinstance(error, ShaderError):
            return error
        own = {f.path: self.submission / f.path if self.submission.is_dir() else self.submission
               for f in self.exercise.files}
        text = str(error)
        for folder in self.folders.values():
            for copy in sorted(folder.iterdir(), key=lambda p: -len(p.name)):
                if folder is self.folders[STUDENT] and copy.name in own:
                    source = own[copy.name]
                elif (self.exercise.harness / copy.name).is_file():
                    source = self.exercise.harness / copy.name
                elif copy.name in own:
                    source = self.exercise.solution / copy.name
                elif folder is self.folders[STUDENT] and self._full_copy:
                    source = self.submission / copy.name
                else:
                    source = SHADER_DIR / copy.name
                text = text.replace(str(copy), str(source))
        return ShaderError(text)

    def flip(self) -> Path:
        """Show the other program; its folder."""
        self.showing = SOLUTION if self.showing == STUDENT else STUDENT
        return self.shader_dir

    def close(self) -> None:
        self._temp.cleanup()


class StudentReporter(Reporter):
    """The window's `Reporter`, with a student's compile errors naming the student's files."""

    def __init__(self, session: Session, exercise: ExerciseView):
        super().__init__(session)
        self.exercise = exercise

    def report(self, exc: LabError, keeping: str, pin: str | None = None) -> None:
        super().report(self.exercise.student_paths(exc), keeping, pin)


def flip_shown(exercise: ExerciseView | None, session: Session, switch: Callable[[Path], bool]) -> bool:
    """The X key: draw with the other program's folder (`switch` compiles it, keeping the last good program on an
    error) and say which is shown; without an exercise say so and change nothing. True when the folder changed."""
    if exercise is None:
        session.notify(NO_EXERCISE, "refused")
        return False
    folder = exercise.flip()
    if switch(folder):
        session.notify(f"showing the {exercise.showing}'s program ({exercise.exercise.name})", "info")
    else:
        other = STUDENT if exercise.showing == SOLUTION else SOLUTION
        session.notify(f"the {exercise.showing}'s program does not build: still drawing the {other}'s", "refused")
    return True
