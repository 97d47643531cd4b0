"""Time the exercise grader: one submission through the real command, cold and warm, and a real class.

    .venv/bin/python benchmarks/bench_check.py [--exercise DIR] [--repeats N] [--baseline ROOT]
    .venv/bin/python benchmarks/bench_check.py --class 60 [--exercise DIR] [--jobs 2] [--resume-test]

One submission: `shading-lab check EXERCISE SUBMISSION` run as a command, so the times include Python's start,
the child process (its imports and GL context) and every render. Without --exercise the exercise is 5 scenes x
3 modes at 320x240, built from the grader's test exercise (tests/data/exercises/diffuse, with the test
catalogue's three mistakes). Printed, each the median of --repeats runs with the load average (the machine is
shared):

* cold: an empty cache (the first submission a machine grades: it computes the references and, for a wrong
  submission, the mutant images); the starter fails every check, so it is the slowest;
* warm: the cache a first wrong submission left (every later student, and every Gradescope run after the
  first on one machine); the target is <= 5 s;
* the per-check times of one warm wrong submission.

--baseline ROOT runs the same commands with another checkout's code (PYTHONPATH=ROOT) in the same run,
interleaved, for a before/after figure.

--class N grades N submission folders of one exercise (default exercises/02-phong-specular) with
`shading-lab check EXERCISE subs/*/ --jobs J --csv grades.csv`: correct solutions, correct variants written
another way (tests/data/exercise_variants/), starters, each catalogued mistake the student's file can make, a
compile error, a shader that loops for minutes, a literal `while (true) {}`, a file over the size cap, a
symbolic link and a folder without the file. It checks one CSV row per submission with the grade each kind
must get, that the looping one is "timed out" with 0 points, and that no grading process is left behind (every
child's process group seen during the run is gone); it writes Gradescope's results.json for the looping
submission and for a correct one, and prints the wall time and the per-check times. --resume-test then kills a
second run half way (SIGTERM, as Ctrl-C or a scheduler would) and finishes it with --resume.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import resource
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).parent))

from common import load_text  # noqa: E402

TEST_EXERCISES = ROOT / "tests" / "data" / "exercises"
VARIANTS = ROOT / "tests" / "data" / "exercise_variants"
SCENES = {
    "sphere_side": ('primitive = "icosphere"\nsubdivisions = 4', "-1.0, -0.2, -0.3"),
    "sphere_front": ('primitive = "icosphere"\nsubdivisions = 3', "-0.3, -0.5, -1.0"),
    "torus": ('primitive = "torus"\nmajor_segments = 48\nminor_segments = 24', "-0.5, -1.0, -0.6"),
    "cube": ('primitive = "cube"\nrotate = [30.0, 40.0, 0.0]', "-0.6, -0.8, -0.4"),
    "teapot": ('primitive = "teapot"\nscale = [0.8, 0.8, 0.8]', "-0.4, -0.9, -0.7"),
}
HEAVY_LOOP = "float s_ = 0.5;\n    while (s_ < 2.0) { s_ = " + "sin(" * 64 + "s_" + ")" * 64 + " + 0.5; }\n    "
"""A loop that never ends (|sin| + 0.5 < 2); llvmpipe stops any loop after 65535 iterations, so each iteration
is made slow: a render takes minutes."""
WORKER = "shading_lab.exercises.worker"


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


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def check_command(code: Path, *args: object, cache: Path,
                  timeout: float = 900) -> tuple[float, subprocess.CompletedProcess]:
    """`shading-lab check ARGS` with the code of checkout `code`; its wall time (and, in `.cpu` of the result,
    the CPU seconds of the command and its grading children together: a steadier figure on a shared machine)."""
    env = {**os.environ, "PYTHONPATH": str(code), "SHADING_LAB_CACHE": str(cache)}
    start, cpu = time.perf_counter(), _children_cpu()
    done = subprocess.run([sys.executable, "-m", "shading_lab.cli", "check", *map(str, args)], capture_output=True,
                          text=True, env=env, timeout=timeout, cwd=code)
    done.cpu = _children_cpu() - cpu
    return time.perf_counter() - start, done


def _score(done: subprocess.CompletedProcess) -> str:
    lines = [l for l in done.stdout.splitlines() if l.startswith("score ")]
    return lines[-1].removeprefix("score ") if lines else f"exit {done.returncode}: {done.stderr.strip()[-200:]}"


def wrong_submission(exercise, catalogue, folder: Path) -> Path:
    """The exercise's solution with its first catalogued mistake (or the starter, without a catalogue)."""
    from shading_lab.exercises import compose

    folder.mkdir(parents=True)
    mistakes = catalogue.for_exercise(exercise.name)
    mutant = compose.mutant(exercise, mistakes[0]).files if mistakes else {}
    for f in exercise.files:
        data = mutant.get(f.path) or (exercise.starter / f.path).read_bytes()
        (folder / f.path).write_bytes(data)
    return folder


def one_submission(args: argparse.Namespace, work: Path) -> None:
    from shading_lab.exercises import default_catalogue, load_exercise

    exercise = load_exercise(args.exercise or build(work))
    catalogue = default_catalogue(exercise)
    wrong = wrong_submission(exercise, catalogue, work / "wrong")
    codes = {"this": ROOT} | ({"baseline": args.baseline.resolve()} if args.baseline else {})
    print(f"exercise {exercise.name}: {len(exercise.graded)} checks at {exercise.size[0]}x{exercise.size[1]}, "
          f"{len(catalogue.for_exercise(exercise.name))} mutants; {args.repeats} repeats; load {load_text()}")
    cases = [("cold", "starter", exercise.starter), ("cold", "solution", exercise.solution),
             ("warm", "starter", exercise.starter), ("warm", "wrong", wrong), ("warm", "solution", exercise.solution)]
    times: dict[tuple[str, str, str], list[float]] = {}
    cpus: dict[tuple[str, str, str], list[float]] = {}
    scores: dict[tuple[str, str, str], str] = {}
    for r in range(args.repeats):
        for name, code in codes.items():
            warm = work / f"warm-{name}"
            if r == 0:  # the cache a first wrong submission leaves
                check_command(code, exercise.folder, wrong, cache=warm)
            for state, what, sub in cases:
                cache = warm if state == "warm" else work / f"cold-{name}-{r}-{what}"
                seconds, done = check_command(code, exercise.folder, sub, cache=cache)
                times.setdefault((name, state, what), []).append(seconds)
                cpus.setdefault((name, state, what), []).append(done.cpu)
                scores[(name, state, what)] = _score(done)
    for (name, state, what), values in times.items():
        print(f"{name:8s} {state} {what:9s} median {statistics.median(values):5.2f} s  "
              f"(of {', '.join(f'{v:.2f}' for v in values)}), CPU {statistics.median(cpus[(name, state, what)]):5.2f} s"
              f"  score {scores[(name, state, what)]}")
    check_command(ROOT, exercise.folder, wrong, "--json", work / "wrong.json", cache=work / "warm-this")
    report = json.loads((work / "wrong.json").read_text())
    print("per check (warm, wrong, s): " + ", ".join(f"{c['name']} [{c['mode']}] {c['seconds']:.2f}"
                                                     for c in report["checks"]))
    print(f"target: one submission <= 5 s; load {load_text()}")


def _student_file(exercise) -> str:
    return exercise.files[0].path


def make_class(exercise, catalogue, root: Path, size: int) -> dict[str, str]:
    """`size` submission folders under `root`, each named after its kind (the grade it must get)."""
    from shading_lab.exercises import compose

    path = _student_file(exercise)
    solution = (exercise.solution / path).read_text()
    files: dict[str, bytes | None] = {}
    for m in catalogue.for_exercise(exercise.name):
        edited = compose.mutant(exercise, m).files
        if all(e.file in {f.path for f in exercise.files} for e in m.edits if e.exercise == exercise.name):
            files[f"mistake-{m.id}"] = edited[path]
    for variant in sorted(p for p in (VARIANTS / exercise.name).iterdir() if p.is_dir()):
        files[f"variant-{variant.name}"] = (variant / path).read_bytes()
    first_return = solution.index("return ", solution.index("{"))
    files["loops"] = (solution[:first_return] + HEAVY_LOOP + "return s_ * "
                      + solution[first_return + len("return "):]).encode()
    files["while-true"] = solution.replace("{\n", "{\n    while (true) {}\n", 1).encode()
    files["compile-error"] = solution.replace(";", "", 1).encode()
    files["too-large"] = (solution + "//" + "x" * (compose.MAX_FILE_BYTES + 1) + "\n").encode()
    files["symlink"] = None
    files["missing-file"] = None
    kinds = list(files)
    for _ in range(max(0, (size - len(kinds)) // 6)):
        kinds.append("starter")
    while len(kinds) < size:
        kinds.append("solution")
    kinds = kinds[:size]
    out = {}
    for i, kind in enumerate(kinds):
        folder = root / f"s{i:02d}-{kind}"
        folder.mkdir(parents=True)
        for f in exercise.files:  # the other files of a several-file exercise come from the solution
            (folder / f.path).write_bytes((exercise.solution / f.path).read_bytes())
        if kind == "starter":
            for f in exercise.files:
                (folder / f.path).write_bytes((exercise.starter / f.path).read_bytes())
        elif kind == "symlink":
            (folder / path).unlink()
            (folder / path).symlink_to(exercise.solution / path)
        elif kind == "missing-file":
            (folder / path).unlink()
        elif kind != "solution":
            (folder / path).write_bytes(files[kind])
        out[os.path.normpath(str(folder))] = kind
    return out


def _workers_of(pid: int) -> dict[int, int]:
    """The grading children (pid: process group) that the grader `pid` started, from /proc."""
    found = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            argv = (entry / "cmdline").read_bytes().split(b"\0")
            if WORKER.encode() in argv and argv[-2:-1] == [str(pid).encode()]:
                found[int(entry.name)] = os.getpgid(int(entry.name))
        except (OSError, ProcessLookupError):
            continue
    return found


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class Grading:
    """`shading-lab check` of a class in the background, watching the grading children it starts."""

    def __init__(self, args: list[str], cache: Path):
        env = {**os.environ, "PYTHONPATH": str(ROOT), "SHADING_LAB_CACHE": str(cache)}
        self.start = time.perf_counter()
        self.proc = subprocess.Popen([sys.executable, "-m", "shading_lab.cli", "check", *args], env=env, cwd=ROOT,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.groups: dict[int, int] = {}
        self._done = threading.Event()
        self._watch = threading.Thread(target=self._watching, daemon=True)
        self._watch.start()

    def _watching(self) -> None:
        while not self._done.is_set():
            self.groups.update(_workers_of(self.proc.pid))
            time.sleep(0.2)

    def wait(self) -> tuple[float, str, str]:
        out, err = self.proc.communicate(timeout=3600)
        seconds = time.perf_counter() - self.start
        self._done.set()
        self._watch.join()
        return seconds, out, err

    def left_behind(self) -> list[int]:
        time.sleep(0.5)
        return [g for g in set(self.groups.values()) if _group_alive(g)]


def _verdict(kind: str, row: dict, max_score: str) -> str | None:
    """What is wrong with a submission's row, given its kind (None when it is right)."""
    score, status, mistakes = row["score"], row["status"], row["mistakes"].split()
    want = {"solution": (max_score, "ok"), "starter": ("0", "ok"), "loops": ("0", "timed out"),
            "compile-error": ("0", "compile error"), "too-large": ("0", "refused"), "symlink": ("0", "refused"),
            "missing-file": ("0", "refused"), "while-true": ("0", "refused")}
    if kind.startswith("variant-"):
        want[kind] = (max_score, "ok")
    if kind.startswith("mistake-"):
        if kind.removeprefix("mistake-") not in mistakes or score == max_score:
            return f"expected {kind.removeprefix('mistake-')} named and points lost, got {score} {mistakes}"
        return None
    score_ok, status_ok = want[kind]
    if (score, status) != (score_ok, status_ok):
        return f"expected {score_ok} points and status {status_ok!r}, got {score} {status!r}"
    return None


def a_class(args: argparse.Namespace, work: Path) -> int:
    from shading_lab.exercises import default_catalogue, load_exercise

    exercise = load_exercise(args.exercise or ROOT / "exercises" / "02-phong-specular")
    catalogue = default_catalogue(exercise)
    kinds = make_class(exercise, catalogue, work / "subs", args.class_size)
    subs = sorted(kinds)
    cache = work / "cache"
    grades = work / "grades.csv"
    command = [str(exercise.folder), *subs, "--jobs", str(args.jobs), "--csv", str(grades)]
    print(f"class: {len(subs)} submissions of {exercise.name} ({len(exercise.graded)} checks at "
          f"{exercise.size[0]}x{exercise.size[1]}), --jobs {args.jobs}, an empty cache; load {load_text()}")
    print("  kinds: " + ", ".join(f"{k} x{list(kinds.values()).count(k)}" for k in dict.fromkeys(kinds.values())))
    run = Grading(command, cache)
    seconds, _, err = run.wait()
    left = run.left_behind()
    rows = list(csv.DictReader(grades.open(encoding="utf-8")))
    problems = _problems(rows, kinds, exercise)
    print(f"  wall {seconds:.1f} s ({seconds / 60:.2f} min, exit {run.proc.returncode}), "
          f"{seconds / len(subs):.2f} s a submission, {seconds / len(subs) / len(exercise.graded):.2f} s a check; "
          f"{len(rows)} CSV rows; {len(set(run.groups.values()))} grading process groups seen, {len(left)} left "
          f"behind; load {load_text()}")
    _print_rows(rows, kinds)
    if err.strip() and "Traceback" in err:
        problems.append("the grader printed a traceback:\n" + err[-3000:])
    problems += [f"process group {g} was left behind" for g in left]
    check_command(ROOT, exercise.folder, work / "subs" / _named(kinds, "loops"), "--json", work / "loops.json",
                  cache=cache)
    per_check = json.loads((work / "loops.json").read_text())["checks"]
    print("  the looping submission alone: " + ", ".join(f"{c['name']} [{c['mode']}] {c['status']} {c['seconds']:.1f} s"
                                                          for c in per_check))
    for kind in ("loops", "solution"):
        results = work / f"results-{kind}.json"
        check_command(ROOT, exercise.folder, work / "subs" / _named(kinds, kind), "--gradescope", results,
                      cache=cache)
        gs = json.loads(results.read_text())
        print(f"  Gradescope results.json of a {kind!r} submission: score {gs['score']}, "
              f"{len(gs['tests'])} tests ({', '.join(sorted({t['visibility'] for t in gs['tests']}))})")
        if len(gs["tests"]) != len(exercise.graded):
            problems.append(f"results.json of {kind}: {len(gs['tests'])} tests")
    if args.resume_test:
        problems += _resume(command, cache, grades, subs, kinds, exercise)
    for p in problems:
        print("  PROBLEM: " + p)
    print(f"class of {len(subs)}: {'all rows as expected' if not problems else f'{len(problems)} problem(s)'}; "
          f"target <= 5 min with --jobs 2; load {load_text()}")
    return 1 if problems else 0


def _named(kinds: dict[str, str], kind: str) -> str:
    return Path(next(s for s, k in kinds.items() if k == kind)).name


def _problems(rows: list[dict], kinds: dict[str, str], exercise) -> list[str]:
    problems = []
    seen = [r["submission"] for r in rows]
    if sorted(seen) != sorted(kinds):
        problems.append(f"the CSV has {len(seen)} rows for {len(set(seen))} submissions; one per each of "
                        f"{len(kinds)} was expected")
    max_score = f"{sum(gc.check.points for gc in exercise.graded):g}"
    for r in rows:
        verdict = _verdict(kinds.get(r["submission"], "?"), r, max_score) if r["submission"] in kinds else "unknown"
        if verdict:
            problems.append(f"{Path(r['submission']).name}: {verdict}")
    return problems


def _print_rows(rows: list[dict], kinds: dict[str, str]) -> None:
    shown = set()
    for r in sorted(rows, key=lambda r: r["submission"]):
        kind = kinds.get(r["submission"], "?")
        if kind in shown:
            continue
        shown.add(kind)
        print(f"    {kind:34s} {r['score']:>3}/{r['max_score']}  {r['status']:13s} {r['mistakes']}")


def _resume(command: list[str], cache: Path, grades: Path, subs: list[str], kinds: dict[str, str],
            exercise) -> list[str]:
    """A second run into a new CSV, stopped with SIGTERM once half the rows are in, then finished with --resume."""
    problems = []
    resumed = grades.with_name("resumed.csv")
    command = [*command[:-1], str(resumed)]
    run = Grading(command, cache)
    while run.proc.poll() is None:
        try:
            n = len(list(csv.DictReader(resumed.open(encoding="utf-8"))))
        except OSError:
            n = 0
        if n >= len(subs) // 2:
            run.proc.send_signal(signal.SIGTERM)
            break
        time.sleep(0.2)
    seconds, _, _ = run.wait()
    left = run.left_behind()
    half = list(csv.DictReader(resumed.open(encoding="utf-8")))
    print(f"  --resume: stopped with SIGTERM after {seconds:.1f} s (exit {run.proc.returncode}) with {len(half)} rows; "
          f"{len(left)} process groups left behind")
    problems += [f"process group {g} was left behind by the stopped run" for g in left]
    run = Grading([*command, "--resume"], cache)
    seconds, out, _ = run.wait()
    rows = list(csv.DictReader(resumed.open(encoding="utf-8")))
    skipped = next((l for l in out.splitlines() if l.startswith("--resume:")), "nothing skipped")
    print(f"  --resume: finished in {seconds:.1f} s (exit {run.proc.returncode}): {skipped}; {len(rows)} rows")
    problems += [f"after --resume: {p}" for p in _problems(rows, kinds, exercise)]
    problems += [f"process group {g} was left behind by the resumed run" for g in run.left_behind()]
    return problems


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--exercise", type=Path, help="the exercise folder (default: see above)")
    p.add_argument("--repeats", type=int, default=3, help="runs of each one-submission case (the median is shown)")
    p.add_argument("--baseline", type=Path, metavar="ROOT", help="also time another checkout's code, interleaved")
    p.add_argument("--class", dest="class_size", type=int, metavar="N", help="grade a class of N submissions")
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--resume-test", action="store_true", help="with --class: stop a second run half way, resume it")
    args = p.parse_args()
    work = Path(tempfile.mkdtemp(prefix="bench-check-"))
    try:
        if args.class_size:
            return a_class(args, work)
        one_submission(args, work)
        return 0
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
