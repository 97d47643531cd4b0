"""Time the exercise grader: one submission of 5 scenes x 3 modes at 320x240, and a class.

    .venv/bin/python benchmarks/bench_check.py [--exercise DIR] [--class-size N] [--jobs J]

Without --exercise it builds a 5-scene exercise from the grader's test exercise (tests/data/exercises/diffuse:
a harness lighting.glsl that includes the student's diffuse.glsl) at 320x240 in phong, gouraud and flat, with
the test catalogue's three mistakes. It prints, each with the load average (the machine is shared):

* cold: a fresh cache, the solution and then a wrong submission (the references, the float32 bound and every
  mutant image are computed now);
* warm: a new grader on the same cache (a second run, as every later student's), the solution and a wrong
  submission, each including its child process, with the per-check times; the target is <= 5 s;
* the class: N submissions (solutions, each catalogued mistake, the starter) graded by the real command with
  --jobs J --csv, and one submission that loops forever timed alone; from them an estimate for 60 with one that
  loops (target <= 5 min for 60 with --jobs 2). The estimate is scaled, not measured on 60.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).parent))

from common import load_text  # noqa: E402

TEST_EXERCISES = ROOT / "tests" / "data" / "exercises"
SCENES = {
    "sphere_side": ('primitive = "icosphere"\nsubdivisions = 4', "-1.0, -0.2, -0.3"),
    "sphere_front": ('primitive = "icosphere"\nsubdivisions = 3', "-0.3, -0.5, -1.0"),
    "torus": ('primitive = "torus"\nmajor_segments = 48\nminor_segments = 24', "-0.5, -1.0, -0.6"),
    "cube": ('primitive = "cube"\nrotate = [30.0, 40.0, 0.0]', "-0.6, -0.8, -0.4"),
    "teapot": ('primitive = "teapot"\nscale = [0.8, 0.8, 0.8]', "-0.4, -0.9, -0.7"),
}


def build(folder: Path) -> Path:
    """The benchmark's exercise (in `folder`/diffuse) and catalogue (`folder`/catalogue.toml)."""
    ex = folder / "diffuse"
    shutil.copytree(TEST_EXERCISES / "diffuse", ex)
    shutil.copy(TEST_EXERCISES / "catalogue.toml", folder / "catalogue.toml")
    checks = []
    for name, (obj, direction) in SCENES.items():
        (ex / "scenes" / f"{name}.toml").write_text(
            f'[render]\nsize = [320, 240]\nterms = ["ambient", "diffuse"]\n\n[camera]\nposition = [0.0, 0.5, 3.5]\n\n'
            f'[[lights]]\ntype = "directional"\ndirection = [{direction}]\n\n[[objects]]\n{obj}\n'
            '[objects.material]\nka = [0.2, 0.2, 0.2]\nkd = [0.7, 0.5, 0.3]\nks = [0.0, 0.0, 0.0]\n')
        checks.append(f'[[checks]]\nname = "{name}"\nscene = "scenes/{name}.toml"\n'
                      'modes = ["phong", "gouraud", "flat"]\n')
    (ex / "exercise.toml").write_text('title = "benchmark"\n[[files]]\npath = "diffuse.glsl"\n'
                                      'functions = ["diffuse_term"]\n[grading]\nsize = [320, 240]\n\n'
                                      + "\n".join(checks))
    return ex


def timed(grader, submission) -> tuple[float, object]:
    start = time.perf_counter()
    report = grader.grade(submission)
    return time.perf_counter() - start, report


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--exercise", type=Path, help="grade this exercise folder instead (its solution and starter)")
    p.add_argument("--class-size", type=int, default=8)
    p.add_argument("--jobs", type=int, default=2)
    args = p.parse_args()
    work = Path(tempfile.mkdtemp(prefix="bench-check-"))
    os.environ["SHADING_LAB_CACHE"] = str(work / "cache")
    from shading_lab.exercises import Grader, compose, default_catalogue, load_exercise

    exercise = load_exercise(args.exercise or build(work))
    catalogue = default_catalogue(exercise)
    wrong_text = None
    for m in catalogue.for_exercise(exercise.name):
        wrong_text = compose.mutant(exercise, m).files[exercise.files[0].path].decode()
        break
    wrong = work / "wrong"
    wrong.mkdir()
    source = exercise.starter
    for f in exercise.files:
        (wrong / f.path).write_bytes(wrong_text.encode() if wrong_text and f is exercise.files[0]
                                     else (source / f.path).read_bytes())
    print(f"exercise {exercise.name}: {len(exercise.graded)} checks at {exercise.size[0]}x{exercise.size[1]}, "
          f"{len(catalogue.for_exercise(exercise.name))} mutants; load {load_text()}")
    with Grader(exercise, catalogue) as grader:
        t_solution, report = timed(grader, exercise.solution)
        print(f"cold  solution  {t_solution:6.2f} s  {report.score:g}/{report.max_score:g}  (references and bounds "
              f"computed)  on {report.renderer}")
        t_wrong, report = timed(grader, wrong)
        print(f"cold  wrong     {t_wrong:6.2f} s  {report.score:g}/{report.max_score:g}  "
              f"({grader.data.mutant_renders} mutant renders)")
    with Grader(exercise, catalogue) as grader:
        for name, submission in (("solution", exercise.solution), ("wrong", wrong)):
            seconds, report = timed(grader, submission)
            print(f"warm  {name:9s} {seconds:6.2f} s  {report.score:g}/{report.max_score:g}  "
                  f"({grader.data.mutant_renders} mutant renders so far)  target <= 5 s")
            print("      per check: " + ", ".join(f"{c.label} {c.seconds:.2f}" for c in report.checks))
    print(f"load {load_text()}")
    subs = []
    mistakes = catalogue.for_exercise(exercise.name)
    for i in range(args.class_size):
        folder = work / "class" / f"s{i:02d}"
        folder.mkdir(parents=True)
        kind = i % (len(mistakes) + 2)
        for f in exercise.files:
            if kind == 0:
                data = (exercise.solution / f.path).read_bytes()
            elif kind == 1:
                data = (exercise.starter / f.path).read_bytes()
            else:
                data = compose.mutant(exercise, mistakes[kind - 2]).files[f.path]
            (folder / f.path).write_bytes(data)
        subs.append(folder)
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "shading_lab.cli", "check", str(exercise.folder), *map(str, subs),
                           "--jobs", str(args.jobs), "--csv", str(work / "grades.csv")], capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": str(ROOT)})
    seconds = time.perf_counter() - start
    each = seconds / args.class_size
    print(f"class {args.class_size} submissions --jobs {args.jobs}: {seconds:.1f} s (exit {done.returncode}), "
          f"{each:.2f} s each; load {load_text()}")
    looping = work / "class" / "loops"
    looping.mkdir()
    text = (exercise.solution / exercise.files[0].path).read_text()
    loop = "float s_ = 0.5;\n    while (s_ < 2.0) { s_ = " + "sin(" * 64 + "s_" + ")" * 64 + " + 0.5; }\n    "
    (looping / exercise.files[0].path).write_text(text.replace("return ", loop + "return s_ * ", 1))
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "shading_lab.cli", "check", str(exercise.folder), str(looping)],
                          capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(ROOT)})
    t_loop = time.perf_counter() - start
    statuses = sorted({line[2:16].strip() for line in done.stdout.splitlines()[1:-1] if line.startswith("  ")
                       and line[2:16].strip().isupper()})
    print(f"one submission that loops forever: {t_loop:.1f} s ({' '.join(statuses)}, default limit 20 s a render, "
          f"two stops per submission)")
    estimate = 59 * each + t_loop / args.jobs
    print(f"a class of 60 with one that loops: about {estimate / 60:.1f} min, scaled from {args.class_size} "
          f"(target <= 5 min); load {load_text()}")
    shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
