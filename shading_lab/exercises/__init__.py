"""Exercises: students write parts of the shading, the lab grades it against the NumPy reference and says which
term is off, where on the surface, which way, and which catalogued mistake it looks like (docs/exercises.md).

    from shading_lab.exercises import load_exercise, grade
    report = grade(load_exercise("exercises/01-ambient-diffuse"), Path("my_submission"))
    report.score, report.max_score, [c.status for c in report.checks]

    load.py      exercise.toml and catalogue.toml, validated
    compose.py   the shader folder a submission renders with (harness and student files over shaders/)
    hooks.py     the `// exercise-hook` markers of shaders/ that a harness's NAME.hook.glsl files fill
    worker.py    the child process that renders untrusted GLSL;  sandbox.py  its parent side (limits, kill)
    expected.py  reference, term, bound, region and mutant images: once per exercise, cached on disk
    regions.py   where on the surface: lit side, facing away, highlight, spot's edge, silhouette
    grade.py     one submission's checks and diagnoses;  results.py  what they give
    report.py    text, JSON, Gradescope, CSV, HTML
    sheet.py     the PNG of a failed check
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import TYPE_CHECKING, Any

_PUBLIC = {
    "Grader": "grade", "default_catalogue": "grade", "grade": "grade",
    "load_catalogue": "load", "load_exercise": "load",
    "Catalogue": "model", "Exercise": "model", "Mistake": "model",
    "Report": "report", "CheckResult": "results", "Diagnosis": "results",
}
"""Each public name and its module, imported on first use: the grading child (`python -m
shading_lab.exercises.worker`) imports this package too, and needs none of the grader's side."""

if TYPE_CHECKING:
    from .grade import Grader, default_catalogue, grade
    from .load import load_catalogue, load_exercise
    from .model import Catalogue, Exercise, Mistake
    from .report import Report
    from .results import CheckResult, Diagnosis


def __getattr__(name: str) -> Any:
    if name in _PUBLIC:
        return getattr(importlib.import_module(f".{_PUBLIC[name]}", __name__), name)
    raise AttributeError(f"module 'shading_lab.exercises' has no attribute {name!r}")


def check(exercise: str | Path | Exercise, submission: str | Path) -> Report:
    """`shading_lab.check`: grade a submission (a folder, or a string of GLSL typed in a cell for a one-file
    exercise) of an exercise (its folder or a loaded Exercise); the report shows itself in a notebook."""
    from .grade import grade
    from .load import load_exercise
    from .model import Exercise

    ex = exercise if isinstance(exercise, Exercise) else load_exercise(exercise)
    return grade(ex, submission)


__all__ = ["Catalogue", "CheckResult", "Diagnosis", "Exercise", "Grader", "Mistake", "Report", "check",
           "default_catalogue", "grade", "load_catalogue", "load_exercise"]
