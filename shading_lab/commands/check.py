"""`shading-lab check EXERCISE [SUBMISSION ...]`: grade submissions against the NumPy reference and say what is
wrong (docs/exercises.md). Exit 0 when every check of every submission passes, 1 when some fail, 2 for a user
error. A submission that is broken never stops the run: its checks fail, time out or are refused."""

from __future__ import annotations

import argparse
import csv
import io
import json
import os
import sys
import threading
import traceback
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from ..errors import LabError
from .common import add_shaders, shader_dir

FIXED_COLUMNS = ("submission", "score", "max_score", "status", "mistakes")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("exercise", type=Path, metavar="EXERCISE", help="the exercise folder (holding exercise.toml)")
    p.add_argument("submissions", type=Path, nargs="*", metavar="SUBMISSION",
                   help="submission folders (the files exercise.toml names, or a full edited copy of shaders/); "
                        "for a one-file exercise also the file itself")
    p.add_argument("--show", action="store_true", help="print the exercise's title, instructions and files, and stop")
    p.add_argument("--sheet", type=Path, metavar="DIR",
                   help="write a PNG per failed check: student | expected | signed difference, with the hint")
    p.add_argument("--json", type=Path, metavar="FILE", help="write the whole report as JSON")
    p.add_argument("--gradescope", type=Path, metavar="FILE",
                   help="write Gradescope's results.json (one submission)")
    p.add_argument("--csv", type=Path, metavar="FILE", help="write one row per submission with per-check points")
    p.add_argument("--resume", action="store_true", help="with --csv: skip submissions already in the CSV")
    p.add_argument("--jobs", type=_positive, default=1, metavar="N", help="grade N submissions at once (default 1)")
    p.add_argument("--catalogue", type=Path, metavar="FILE",
                   help="the mistake catalogue (default: catalogue.toml beside the exercise folder, if any)")
    add_shaders(p)
    p.add_argument("--memory", type=_gib, default=None, metavar="GIB",
                   help="address-space limit of the grading process in GiB (default 4; a GPU driver that maps much "
                        "virtual memory may need more)")
    p.add_argument("--timeout", type=_seconds, default=None, metavar="SECONDS",
                   help="wall-clock limit of one render in the grading process (default 20)")


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if not 1 <= value <= 64:
        raise argparse.ArgumentTypeError(f"{text!r}: a whole number from 1 to 64 was expected")
    return value


def _gib(text: str) -> int:
    try:
        value = float(text)
    except ValueError:
        value = 0.0
    if not 0.25 <= value <= 1024:
        raise argparse.ArgumentTypeError(f"{text!r}: a number of GiB from 0.25 to 1024 was expected")
    return int(value * (1 << 30))


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = 0.0
    if not 0 < value <= 3600:
        raise argparse.ArgumentTypeError(f"{text!r}: a number of seconds above 0 and at most 3600 was expected")
    return value


def _show(exercise) -> None:
    print(exercise.title)
    print()
    print(exercise.instructions.strip())
    print()
    for f in exercise.files:
        print(f"edit {f.path}: {', '.join(f.functions)} (starter: {exercise.starter / f.path})")
    shown = [c for c in exercise.checks if not c.hidden]
    for c in shown:
        print(f"check {c.name!r}: {c.scene_name}, modes {', '.join(c.modes)}, {c.points:g} point(s) each")
    hidden = len(exercise.checks) - len(shown)
    if hidden:
        print(f"and {hidden} hidden check(s)")


def _done_in_csv(path: Path) -> set[str]:
    from ..safe_files import UnusableFile, read_regular

    try:
        text = read_regular(path, 64 << 20, "a grades CSV").decode("utf-8")
    except UnusableFile as exc:
        if exc.kind == "missing":
            return set()
        raise LabError(f"{path}: {exc.reason}; the CSV of an earlier run (--resume) was expected.") from None
    except UnicodeDecodeError:
        raise LabError(f"{path}: is not UTF-8 text; the CSV of an earlier run (--resume) was expected.") from None
    rows = list(csv.DictReader(io.StringIO(text)))
    if text.strip() and (not rows or "submission" not in rows[0]):
        raise LabError(f"{path}: has no 'submission' column; the CSV an earlier `check --csv` wrote was expected "
                       "(--resume).")
    return {r["submission"] for r in rows}


class _Csv:
    """The grades CSV, rewritten atomically after every submission, so an interrupted run keeps what is done."""

    def __init__(self, path: Path, columns: list[str], keep: bool):
        self.path, self.columns = path, columns
        self.rows: list[dict] = []
        if keep and path.is_file():
            self.rows = list(csv.DictReader(io.StringIO(path.read_text(encoding="utf-8"))))
        self.lock = threading.Lock()

    def add(self, row: dict) -> None:
        from ..atomic_io import save_text

        with self.lock:
            self.rows.append(row)
            buffer = io.StringIO()
            writer = csv.DictWriter(buffer, fieldnames=self.columns, extrasaction="ignore")
            writer.writeheader()
            writer.writerows(self.rows)
            save_text(self.path, buffer.getvalue())


def _label(path: Path) -> str:
    return os.path.normpath(str(path))


def run(args: argparse.Namespace) -> int:
    from ..exercises import Grader, default_catalogue, load_catalogue, load_exercise
    from ..exercises.sandbox import DEFAULT_MEMORY, DEFAULT_TIMEOUT
    from ..atomic_io import output_target, save_text
    from ..progress import Progress

    exercise = load_exercise(args.exercise)
    if args.show:
        _show(exercise)
        return 0
    if not args.submissions:
        raise LabError(f"no SUBMISSION was given; a submission folder (or several: submissions/*/) was expected "
                       f"after the exercise {args.exercise} (or --show for its instructions).")
    if args.resume and args.csv is None:
        raise LabError("--resume skips the submissions already in the CSV, so --csv FILE was expected with it.")
    if args.gradescope is not None and len(args.submissions) != 1:
        raise LabError(f"--gradescope writes one submission's results.json, but {len(args.submissions)} submissions "
                       "were given; one was expected (run the command once per submission).")
    for s in args.submissions:
        if not s.exists() and not s.is_symlink():
            raise LabError(f"{s}: no such submission folder; a folder holding "
                           f"{', '.join(f.path for f in exercise.files)} was expected.")
    for out in (args.json, args.gradescope, args.csv):
        if out is not None:
            output_target(out)
    catalogue = load_catalogue(args.catalogue) if args.catalogue else default_catalogue(exercise)
    todo = list(args.submissions)
    if args.resume:
        done = _done_in_csv(args.csv)
        skipped = [s for s in todo if _label(s) in done]
        todo = [s for s in todo if _label(s) not in done]
        if skipped:
            print(f"--resume: {len(skipped)} submission(s) already in {args.csv} skipped")
    labels = [gc.label for gc in exercise.graded]
    table = _Csv(args.csv, [*FIXED_COLUMNS, *labels], args.resume) if args.csv else None
    several = len(args.submissions) > 1
    threads = 1 if args.jobs > 1 else None
    reports = []
    progress = Progress(len(todo), "grading") if several and todo else None
    with Grader(exercise, catalogue, args.timeout or DEFAULT_TIMEOUT, args.memory or DEFAULT_MEMORY, threads=threads,
                shaders=shader_dir(args)) as grader:

        def one(path: Path):
            try:
                report = grader.grade(path, _label(path))
            except Exception:  # a bug of the grader's own: shown, and the class goes on
                print(f"shading-lab: the grader failed on {path}; its checks count as crashed:\n"
                      f"{traceback.format_exc()}", file=sys.stderr)
                report = grader.crashed(_label(path), "the grader itself failed on this submission")
            if table is not None:
                table.add(report.csv_row())
            return report

        pool = ThreadPoolExecutor(max_workers=args.jobs)
        try:
            for report in pool.map(one, todo):
                reports.append(report)
                if progress is not None:
                    if table is None:
                        progress.note(report.text().rstrip())
                    progress.step(f"{report.submission}: {report.score:g}/{report.max_score:g}")
                else:
                    print(report.text(), end="")
                if args.sheet is not None:
                    folder = args.sheet / Path(report.submission).name if several else args.sheet
                    for path in report.write_sheets(folder):
                        print(f"wrote {path}")
        finally:  # Ctrl-C or SIGTERM: the submissions not started are dropped, those running end with their limits
            pool.shutdown(wait=True, cancel_futures=True)
    if args.json is not None:
        data = reports[0].to_dict() if not several else {"exercise": exercise.name,
                                                         "submissions": [r.to_dict() for r in reports]}
        save_text(args.json, json.dumps(data, indent=2, ensure_ascii=False) + "\n")
        print(f"wrote {args.json}")
    if args.gradescope is not None:
        save_text(args.gradescope, json.dumps(reports[0].gradescope(), indent=2, ensure_ascii=False) + "\n")
        print(f"wrote {args.gradescope}")
    if table is not None:
        print(f"wrote {args.csv} ({len(table.rows)} rows)")
    return 0 if all(r.passed for r in reports) else 1
