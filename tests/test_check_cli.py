"""`shading-lab check` through the real command line: exit codes, the table, --sheet, --json, --gradescope,
--csv with --resume and --jobs, --show, and the error rows E60-E68 of docs/errors.md."""

from __future__ import annotations

import csv
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

DATA = Path(__file__).parent / "data" / "exercises"
EXERCISE = DATA / "diffuse"
SOLUTION = (EXERCISE / "solution" / "diffuse.glsl").read_text()


@pytest.fixture(scope="module")
def env(tmp_path_factory) -> dict:
    return {**os.environ, "SHADING_LAB_CACHE": str(tmp_path_factory.mktemp("cache"))}


def _check(args: list, env: dict, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "shading_lab.cli", "check", *map(str, args)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)


def _class(tmp_path: Path) -> list[Path]:
    """Three submissions: the solution, a |n·l| mistake and one that is broken (its file missing)."""
    root = tmp_path / "submissions"
    out = []
    for name, text in (("alice", SOLUTION), ("bob", SOLUTION.replace("max(0.0, dot(N, L))", "abs(dot(N, L))")),
                       ("carol", None)):
        folder = root / name
        folder.mkdir(parents=True)
        if text is not None:
            (folder / "diffuse.glsl").write_text(text)
        out.append(folder)
    return out


def test_the_solution_exits_0_and_a_mistake_1_with_its_diagnosis(env, tmp_path):
    done = _check([EXERCISE, EXERCISE / "solution"], env, tmp_path)
    assert done.returncode == 0, done.stderr
    assert "score 4/4" in done.stdout and "FAIL" not in done.stdout
    alice, bob, _ = _class(tmp_path)
    done = _check([EXERCISE, bob, "--sheet", tmp_path / "sheet", "--json", tmp_path / "r.json",
                   "--gradescope", tmp_path / "results.json"], env, tmp_path)
    assert done.returncode == 1, done.stderr
    assert "side facing away from the light (n·l ≤ 0), too bright" in done.stdout
    assert "likely mistake: |n·l| instead of max(0, n·l) (abs-not-max)" in done.stdout
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["mistakes"] == ["abs-not-max"] and report["score"] == 2.0
    gs = json.loads((tmp_path / "results.json").read_text())
    assert gs["score"] == 2.0 and isinstance(gs["output"], str)
    assert [(t["name"], t["score"], t["max_score"], t["visibility"]) for t in gs["tests"]] == [
        ("sphere lit from the side [phong]", 0.0, 1.0, "visible"),
        ("sphere lit from the side [gouraud]", 0.0, 1.0, "visible"),
        ("sphere lit from the front [flat]", 2.0, 2.0, "after_published")]
    assert "max(0, n·l), not |n·l|" in gs["tests"][0]["output"]
    sheets = sorted((tmp_path / "sheet").glob("*.png"))
    assert [p.name for p in sheets] == ["01-sphere-lit-from-the-side--phong.png",
                                        "02-sphere-lit-from-the-side--gouraud.png"]


def test_a_class_into_a_csv_goes_on_past_a_broken_submission_and_resumes(env, tmp_path):
    alice, bob, carol = _class(tmp_path)
    grades = tmp_path / "grades.csv"
    done = _check([EXERCISE, alice, bob, "--csv", grades, "--jobs", "2"], env, tmp_path)
    assert done.returncode == 1, done.stderr
    assert "grading [" in done.stderr and "left" in done.stderr
    rows = list(csv.DictReader(grades.open()))
    assert sorted((r["submission"], r["score"]) for r in rows) == [(str(alice), "4"), (str(bob), "2")]
    assert {r["sphere lit from the front [flat]"] for r in rows} == {"2"}
    assert {r["sphere lit from the side [phong]"] for r in rows} == {"0", "1"}
    done = _check([EXERCISE, alice, bob, carol, "--csv", grades, "--resume"], env, tmp_path)
    assert done.returncode == 1, done.stderr
    assert "2 submission(s) already in" in done.stdout
    rows = list(csv.DictReader(grades.open()))
    assert len(rows) == 3 and rows[2]["submission"] == str(carol)
    assert rows[2]["score"] == "0" and rows[2]["status"] == "refused"


def test_show_prints_the_instructions_and_no_hidden_scene(env, tmp_path):
    done = _check([EXERCISE, "--show"], env, tmp_path)
    assert done.returncode == 0, done.stderr
    assert "Write `diffuse_term` in diffuse.glsl" in done.stdout and "scenes/side.toml" in done.stdout
    assert "hidden/" not in done.stdout and "and 1 hidden check(s)" in done.stdout


def _bad_key(folder: Path) -> None:
    toml = folder / "diffuse" / "exercise.toml"
    toml.write_text(toml.read_text().replace("[grading]", "[grading]\nsise = [1, 2]"))


def _bad_modes(folder: Path) -> None:
    toml = folder / "diffuse" / "exercise.toml"
    toml.write_text(toml.read_text().replace('modes = ["flat"]', 'modes = ["flta"]'))


def _bad_scene(folder: Path) -> None:
    toml = folder / "diffuse" / "exercise.toml"
    toml.write_text(toml.read_text().replace('"hidden/front.toml"', '"hidden/gone.toml"'))


def _bad_find(folder: Path) -> None:
    cat = folder / "catalogue.toml"
    cat.write_text(cat.read_text().replace('find = "max(0.0, dot(N, L))"', 'find = "max(0.0, dot(L, N))"'))


def _shaders_without_hooks(folder: Path) -> None:
    """A copy of shaders/ from before the exercise hooks: no `// exercise-hook` markers."""
    from shading_lab.paths import SHADER_DIR

    shutil.copytree(SHADER_DIR, folder / "old-shaders")
    for path in (folder / "old-shaders").iterdir():
        lines = path.read_text().splitlines(keepends=True)
        path.write_text("".join(line for line in lines if "exercise-hook" not in line))


CHECK_CASES: dict[str, tuple[list[str], object, list[str]]] = {
    "E60": (["nowhere", "diffuse/solution"], None, ["nowhere: is not a folder; an exercise folder holding "
                                                    "exercise.toml was expected"]),
    "E61": (["diffuse", "diffuse/solution"], _bad_key, ["exercise.toml: key 'grading.sise' is not a key of grading; "
                                                        "the keys there are: size, tolerance."]),
    "E62": (["diffuse", "diffuse/solution"], _bad_modes, ["key 'checks[1].modes' is ['flta'], but a list of distinct "
                                                          "modes from ambient, flat, gouraud, phong was expected."]),
    "E63": (["diffuse", "diffuse/solution"], _bad_scene, ["key 'checks[1].scene' = 'hidden/gone.toml':",
                                                          "no such scene file"]),
    "E64": (["diffuse", "diffuse/solution"], _bad_find, ["catalogue.toml: key 'mistake[0].edit[0].find' = "
                                                         "'max(0.0, dot(L, N))' occurs 0 times in diffuse's composed "
                                                         "diffuse.glsl; exactly once was expected"]),
    "E65": (["diffuse"], None, ["no SUBMISSION was given"]),
    "E66": (["diffuse", "missing"], None, ["missing: no such submission folder; a folder holding diffuse.glsl was "
                                           "expected."]),
    "E67": (["diffuse", "diffuse/solution", "--resume"], None, ["--resume skips the submissions already in the CSV, "
                                                                "so --csv FILE was expected with it."]),
    "E68": (["diffuse", "diffuse/solution", "diffuse/starter", "--gradescope", "results.json"], None,
            ["--gradescope writes one submission's results.json, but 2 submissions were given"]),
    "E69": (["diffuse", "diffuse/solution", "--shaders", "old-shaders"], _shaders_without_hooks,
            ["diffuse/harness/diffuse.hook.glsl: fills the hook 'diffuse', which no shader file in", "old-shaders marks;",
             "a line '// exercise-hook: diffuse' (or '// exercise-hook: diffuse begin' ... 'diffuse end' around the "
             "piece it replaces) was expected there"]),
}

CHECK_ROWS = {row: ["test_check_cli::test_error_row"] for row in CHECK_CASES}
"""The rows of docs/errors.md this file runs (tests/test_cli_errors.py checks that every row is run)."""


@pytest.mark.parametrize("row", sorted(CHECK_CASES))
def test_error_row(row: str, tmp_path: Path, env: dict) -> None:
    """docs/errors.md row `row`: exit 2, one paragraph naming file, key and what was expected, nothing written."""
    args, breaks, expect = CHECK_CASES[row]
    shutil.copytree(DATA, tmp_path / "work")
    folder = tmp_path / "work"
    if breaks is not None:
        breaks(folder)
    before = sorted(p.relative_to(folder) for p in folder.rglob("*"))
    done = _check(args, env, folder)
    assert done.returncode == 2, (done.returncode, done.stdout, done.stderr)
    assert "Traceback" not in done.stderr and done.stdout == ""
    flat = " ".join(done.stderr.split())
    for text in expect:
        assert " ".join(text.split()) in flat, flat
    assert flat.startswith("shading-lab: error: ") and len(done.stderr.strip().splitlines()) <= 6
    assert sorted(p.relative_to(folder) for p in folder.rglob("*")) == before


def test_a_bug_of_the_grader_on_one_submission_does_not_stop_the_class(tmp_path, monkeypatch, capsys):
    """The grader's own failure on one submission is shown (with its traceback) and counts as crashed; the next
    submission is graded and the CSV holds both."""
    from shading_lab.cli import main
    from shading_lab.exercises import Grader

    alice, bob, _ = _class(tmp_path)
    real = Grader.grade

    def grade(self, submission, label=None):
        if Path(submission).name == "bob":
            raise RuntimeError("planted grader bug")
        return real(self, submission, label)

    monkeypatch.setattr(Grader, "grade", grade)
    grades = tmp_path / "grades.csv"
    assert main(["check", str(EXERCISE), str(bob), str(alice), "--csv", str(grades)]) == 1
    err = capsys.readouterr().err
    assert "the grader failed on" in err and "planted grader bug" in err
    rows = {r["submission"]: r for r in csv.DictReader(grades.open())}
    assert rows[str(bob)]["status"] == "crashed" and rows[str(bob)]["score"] == "0"
    assert rows[str(alice)]["score"] == "4"
