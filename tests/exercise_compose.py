"""Test-only composition of the shipped exercises, independent of the grader (shading_lab.exercises).

A submission is rendered the way docs/exercises.md states it: a copy of shaders/, the exercise's harness/ over it
(its `NAME.hook.glsl` files filling the hooks shaders/ marks, with the lab's `exercises.hooks`, tested on its own
in test_exercise_hooks.py), then the student's files over that; each (scene, mode) check is drawn with
`Renderer(shader_dir=...)` and held against the NumPy reference with `compare`'s tolerance. Mutants are the
solution with a catalogue entry's edits.
"""

from __future__ import annotations

import dataclasses
import shutil
import tomllib
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np

from shading_lab.compare import TOLERANCE, Comparison, compare_images, gpu_pass
from shading_lab.draw_list import DrawList, prepare
from shading_lab.exercises.hooks import fill, find_hooks, hook_name
from shading_lab.paths import SHADER_DIR
from shading_lab.scene import load_scene

ROOT = Path(__file__).resolve().parent.parent
EXERCISES = ROOT / "exercises"
CATALOGUE = EXERCISES / "catalogue.toml"
VARIANTS = ROOT / "tests" / "data" / "exercise_variants"
DISTINCT_PIXELS = 20
"""Two images of one check count as told apart when at least this many compared pixels differ by more than the
tolerance (one pixel would already fail `compare`; twenty leaves no doubt on another driver)."""


def exercise_names() -> list[str]:
    return sorted(p.name for p in EXERCISES.iterdir() if (p / "exercise.toml").is_file())


def spec(name: str) -> dict:
    with open(EXERCISES / name / "exercise.toml", "rb") as f:
        return tomllib.load(f)


def student_paths(name: str) -> list[str]:
    return [f["path"] for f in spec(name)["files"]]


def read_files(folder: Path, names: list[str]) -> dict[str, str]:
    return {n: (folder / n).read_text(encoding="utf-8") for n in names}


def mistakes() -> list[dict]:
    with open(CATALOGUE, "rb") as f:
        return tomllib.load(f)["mistake"]


def harness_files(name: str) -> dict[str, str]:
    harness = EXERCISES / name / "harness"
    return {p.name: p.read_text(encoding="utf-8") for p in harness.iterdir() if p.is_file()}


def apply_edits(files: dict[str, str], edits: list[dict]) -> dict[str, str]:
    """The files with each edit applied; every `find` must occur exactly once in the file as it stands."""
    out = dict(files)
    for e in edits:
        text = out[e["file"]]
        count = text.count(e["find"])
        if count != 1:
            raise AssertionError(f"{e['exercise']}/{e['file']}: find {e['find']!r} occurs {count} times, not once")
        out[e["file"]] = text.replace(e["find"], e["replace"])
    return out


def mutant_files(name: str, mistake: dict) -> dict[str, str]:
    """The composed solution's student and harness files with one mistake's edits for `name` applied."""
    files = {**harness_files(name), **read_files(EXERCISES / name / "solution", student_paths(name))}
    return apply_edits(files, [e for e in mistake["edit"] if e["exercise"] == name])


def hooked_shaders(name: str) -> dict[str, str]:
    """The shipped shader files that mark a hook the exercise's harness fills, filled."""
    wanted = {n for n in map(hook_name, harness_files(name)) if n is not None}
    out = {}
    for path in sorted(SHADER_DIR.iterdir()):
        text = path.read_text(encoding="utf-8")
        hooks = find_hooks(text, path.name)
        if wanted & set(hooks):
            out[path.name] = fill(text, hooks, wanted & set(hooks))
            wanted -= set(hooks)
    assert not wanted, f"{name}: the harness fills hooks no shipped file marks: {sorted(wanted)}"
    return out


def compose(name: str, files: dict[str, str], dest: Path) -> Path:
    """shaders/ (hooks filled), then the harness, then `files` (student files, or harness files a mutant edits)
    in `dest`."""
    shutil.copytree(SHADER_DIR, dest)
    for part in (hooked_shaders(name), harness_files(name), files):
        for file_name, text in part.items():
            (dest / file_name).write_text(text, encoding="utf-8")
    return dest


@dataclass(frozen=True)
class Check:
    scene: str
    mode: str
    hidden: bool


def checks(name: str) -> list[Check]:
    return [Check(c["scene"], m, c["scene"].startswith("hidden/")) for c in spec(name)["checks"] for m in c["modes"]]


def grading_size(name: str) -> tuple[int, int]:
    return tuple(spec(name).get("grading", {}).get("size", (320, 240)))


@cache
def draw_list(name: str, check: Check) -> DrawList:
    return prepare(load_scene(EXERCISES / name / check.scene), mode=check.mode, size=grading_size(name))


@cache
def reference(name: str, check: Check):
    from shading_lab.reference.render import render_draw_list_detail

    return render_draw_list_detail(draw_list(name, check))


@cache
def derived_bound(name: str, check: Check) -> np.ndarray:
    """`compare.with_derived_bound`'s per-pixel float32 bound, computed once per check (not once per program)."""
    from shading_lab.numerics import expected

    return expected(draw_list(name, check)).bound


def sanitized(image: np.ndarray) -> np.ndarray:
    """NaN (pow of a negative base on most GPUs) as 0 and ±Inf clamped, so the 8-bit comparison can be made."""
    return np.nan_to_num(image, nan=0.0, posinf=1.0, neginf=0.0)


@dataclass
class Rendered:
    """A composed program's images of every check, and each one's comparison with the reference."""

    images: dict[Check, np.ndarray]
    comparisons: dict[Check, Comparison]

    def passed(self, check: Check) -> bool:
        return self.comparisons[check].passed


def render_all(name: str, files: dict[str, str], work: Path, renderer_factory) -> Rendered:
    """Draw every check of exercise `name` with `files` composed over its harness (one program folder)."""
    folder = compose(name, files, work)
    images, comparisons = {}, {}
    with renderer_factory(folder) as renderer:
        for check in checks(name):
            f = draw_list(name, check)
            gpu, coverage, _ = gpu_pass(renderer, f)
            gpu = sanitized(gpu)
            ref = reference(name, check)
            c = compare_images(gpu, coverage, ref.image, ref.owner, ref.triangle, f.mode, f.scene.render.gamma,
                               TOLERANCE)
            if c.over_count:
                within = np.all(np.abs(c.gpu.astype(np.float64) - c.reference) <= derived_bound(name, check), axis=2)
                c = dataclasses.replace(c, within_bound=c.colour_mask & (c.delta > TOLERANCE.max_abs_diff) & within)
            images[check] = c.gpu8
            comparisons[check] = c
    return Rendered(images, comparisons)


def pixels_apart(name: str, check: Check, a: np.ndarray, b: np.ndarray) -> int:
    """Compared pixels (the reference's eroded coverage) where 8-bit images a and b differ beyond the tolerance."""
    from shading_lab.compare import compared_mask

    ref = reference(name, check)
    mask = compared_mask(ref.owner, ref.owner >= 0, TOLERANCE.erosion_px)
    delta = np.abs(a.astype(np.int16) - b).max(axis=2)
    return int(np.count_nonzero(mask & (delta > TOLERANCE.max_abs_diff)))

