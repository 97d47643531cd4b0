"""Grading one submission: render every check in a child process, compare with the NumPy reference, and for
each failed check say which term is off, where, which way, and which catalogued mistake it looks like."""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..paths import SHADER_DIR
from .compose import Refused, compose, looks_like_path, read_submission
from .expected import ExerciseData
from .model import EMPTY_CATALOGUE, Catalogue, Exercise, GradedCheck
from .regions import locate
from .report import Report
from .results import CheckResult, Diagnosis, SheetData
from .sandbox import DEFAULT_MEMORY, DEFAULT_TIMEOUT, NOT_RUN, Pending, Worker

MAX_STOPS = 2
"""After this many timed-out or crashed renders of one submission, its remaining checks are not run."""
TERMS_LOOKAHEAD = 2
"""A failed check's term renders are sent with those of this many checks after it: a wrong submission usually
fails those too, and then their terms are rendered by the time they are asked for."""


def _direction(signed: np.ndarray, wrong: np.ndarray) -> str | None:
    if not wrong.any():
        return None
    return "too bright" if float(signed[wrong].sum()) > 0 else "too dark"


MIXED_SHARE = 0.25
"""A wrong image counts as too bright in places and too dark in others when each holds this share of its pixels."""


def _elsewhere(signed: np.ndarray, wrong: np.ndarray, direction: str) -> str:
    """' and too dark elsewhere' where the other sign holds a real share of the wrong pixels (a highlight moved)."""
    n = int(np.count_nonzero(wrong))
    bright, dark = int(np.count_nonzero(wrong & (signed > 0))), int(np.count_nonzero(wrong & (signed < 0)))
    if n and min(bright, dark) >= MIXED_SHARE * n:
        return " (and too " + ("dark" if direction == "too bright" else "bright") + " elsewhere)"
    return ""


def _words(terms: list[str]) -> str:
    if not terms:
        return "the sum of the terms"
    names = " and ".join(terms) if len(terms) < 3 else ", ".join(terms[:-1]) + " and " + terms[-1]
    return f"the {names} term{'s' if len(terms) > 1 else ''}"


@dataclass
class _Run:
    """One submission's grading: its composed folder, its checks, its grading child and each check's request to
    it, the renderer string of the first child, the seconds each check's reference took (it is counted in the
    check's time), the term renders sent ahead, per check, with the child they went to, and the failed checks'
    images (index, image, coverage), matched with the mutants once every check is graded."""

    folder: Path
    graded: tuple[GradedCheck, ...]
    worker: Worker
    pending: list[Pending] = field(default_factory=list)
    renderer: str = ""
    reference_seconds: dict[GradedCheck, float] = field(default_factory=dict)
    terms_sent: dict[GradedCheck, tuple[Worker, list[tuple[str, Pending]]]] = field(default_factory=dict)
    failed: list[tuple[int, np.ndarray, np.ndarray]] = field(default_factory=list)


class Grader:
    """Grades submissions of one exercise; the exercise's expectations are computed once and shared."""

    def __init__(self, exercise: Exercise, catalogue: Catalogue = EMPTY_CATALOGUE, timeout: float = DEFAULT_TIMEOUT,
                 memory: int = DEFAULT_MEMORY, threads: int | None = None, shaders: Path = SHADER_DIR):
        """`shaders` is step 1 of the composition: the shipped shaders/ unless `--shaders DIR` names another."""
        self.exercise, self.catalogue, self.shaders = exercise, catalogue, shaders
        self.timeout, self.memory, self.threads = timeout, memory, threads
        self.data = ExerciseData(exercise, catalogue, timeout, memory, threads, shaders)

    def close(self) -> None:
        self.data.close()

    def __enter__(self) -> "Grader":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _result(self, gc: GradedCheck, status: str, details: list[str] | None = None, **more) -> CheckResult:
        c = gc.check
        return CheckResult(c.name, gc.mode, c.scene_name, c.hidden, c.points if status == "pass" else 0.0, c.points,
                           status, details=details or [], **more)

    def crashed(self, label: str, message: str) -> Report:
        """A report whose every check is "crashed" with `message` (0 points)."""
        return Report(self.exercise, label, [self._result(gc, "crashed", [message]) for gc in self.exercise.graded], "")

    def grade(self, submission: str | Path, label: str | None = None) -> Report:
        if label is None:
            glsl = isinstance(submission, str) and not looks_like_path(submission)
            label = "GLSL string" if glsl else str(submission)
        graded = self.exercise.graded
        try:
            student, base = read_submission(self.exercise, submission)
        except Refused as exc:
            return Report(self.exercise, label, [self._result(gc, "refused", [str(exc)]) for gc in graded], "")
        with tempfile.TemporaryDirectory(prefix="shading-lab-submission-") as tmp:
            folder = compose(self.exercise, student, base, self.shaders).write(Path(tmp) / "shaders")
            results, renderer = self._run(folder, graded)
        return Report(self.exercise, label, results, renderer)

    def _run(self, folder: Path, graded: tuple[GradedCheck, ...]) -> tuple[list[CheckResult], str]:
        """Every check's render is sent at once (the first check's terms' renders right behind its own), and every
        check's reference is computed (or loaded) while the child starts and renders; a failed check sends its
        terms' renders and those of the next checks (TERMS_LOOKAHEAD), and its mutants' renders to the mutants'
        child, and is matched with the mutants once every check is graded (the mutants' child starts and renders
        meanwhile). After a child stops, a fresh one gets the checks it left without an answer; a check whose
        render was not run because the child stopped at another check's term render is graded again on it (only
        a check's own render that times out or crashes counts as a stop)."""
        results: list[CheckResult] = []
        run = _Run(folder, graded, Worker(folder, self.timeout, self.memory, self.threads))
        stops = 0
        try:
            for i, gc in enumerate(graded):
                run.pending.append(run.worker.send(gc.check.scene_path, gc.mode, self.exercise.size))
                if i == 0:  # a wrong submission fails its first check: its terms are ready, not behind the rest
                    self._send_terms(run, graded[:1])
            for gc in graded:
                start = time.perf_counter()
                self.data.reference(gc)
                run.reference_seconds[gc] = time.perf_counter() - start
            for i, gc in enumerate(graded):
                if stops >= MAX_STOPS:
                    results.append(self._result(gc, results[-1].status, [
                        f"not run: the grading process was stopped {stops} times for this submission already."]))
                    continue
                for _ in range(2):  # on a fresh child this check's render is the first in its queue
                    if run.worker.dead:
                        self._restart(run)
                        self._resend(run, i)
                    result = self._check(run, i)
                    if result.status != NOT_RUN:
                        break
                if result.status in ("timed out", "crashed"):
                    stops += 1
                results.append(result)
            run.renderer = run.renderer or run.worker.renderer_string
        finally:
            run.worker.close()
        self._name_mistakes(run, results)
        self._keep_consistent_mistakes(graded, results, run.renderer)
        return results, run.renderer

    def _restart(self, run: _Run) -> None:
        """A fresh grading child in place of the one that stopped (it is sent nothing yet)."""
        run.renderer = run.renderer or run.worker.renderer_string
        run.worker.close()
        run.worker = Worker(run.folder, self.timeout, self.memory, self.threads)

    def _resend(self, run: _Run, at: int) -> None:
        """Send the child the renders of the checks from `at` on that have no answer yet."""
        run.pending[at:] = [p if _answered(p) else run.worker.send(g.check.scene_path, g.mode, self.exercise.size)
                            for g, p in zip(run.graded[at:], run.pending[at:])]

    def _name_mistakes(self, run: _Run, results: list[CheckResult]) -> None:
        """Each failed check's likely mistakes: the catalogued mutants whose image the student's matches there."""
        for at, image, coverage in run.failed:
            start = time.perf_counter()
            gc, result = run.graded[at], results[at]
            mutants = self.data.mutants(gc, self.data.mistakes, run.renderer)
            mistakes = [m.id for m in self.data.mistakes
                        if mutants[m.id] is not None and self.data.matches(gc, image, coverage, mutants[m.id])]
            d = result.diagnosis
            d.mistakes, d.hints = mistakes, [self.catalogue.get(m).hint.strip() for m in mistakes]
            d.message += _likely(self.catalogue, mistakes)
            result.seconds += time.perf_counter() - start

    def _keep_consistent_mistakes(self, graded: tuple[GradedCheck, ...], results: list[CheckResult],
                                  renderer: str) -> None:
        """A mistake is named only where it explains the whole submission: in every check its mutant can be told
        from the solution, the student failed and matched the mutant. A student who passed where the mutant
        fails, or failed there with another picture, did not make that mistake (an empty specular term looks
        like `reflect-sign` on a sphere whose mirrored highlight is out of sight, and not on the next scene)."""
        named = {m for r in results if r.diagnosis for m in r.diagnosis.mistakes}
        if not named:
            return
        refuted = set()
        for gc, r in zip(graded, results):
            if r.status not in ("pass", "fail"):
                continue
            doubtful = [self.catalogue.get(m) for m in sorted(named - refuted)
                        if not (r.status == "fail" and m in r.diagnosis.mistakes)]
            mutants = self.data.mutants(gc, doubtful, renderer)
            refuted |= {m for m, image in mutants.items() if image is not None}
        if not refuted:
            return
        for r in results:
            d = r.diagnosis
            if d is None or not set(d.mistakes) & refuted:
                continue
            kept = [m for m in d.mistakes if m not in refuted]
            d.message = d.message.split("; likely mistake: ")[0] + _likely(self.catalogue, kept)
            d.mistakes, d.hints = kept, [self.catalogue.get(m).hint.strip() for m in kept]

    def _check(self, run: _Run, at: int) -> CheckResult:
        gc = run.graded[at]
        start = time.perf_counter() - run.reference_seconds.get(gc, 0.0)
        ref = self.data.reference(gc)
        rendered = run.worker.receive(run.pending[at])
        if rendered.status != "ok":
            message = rendered.message.replace(str(run.folder) + "/", "")
            return self._result(gc, rendered.status, [message], seconds=time.perf_counter() - start)
        c = self.data.compare(gc, rendered.image, rendered.coverage, ref)
        if c.passed:
            return self._result(gc, "pass", seconds=time.perf_counter() - start)
        self._send_terms(run, run.graded[at:at + 1 + TERMS_LOOKAHEAD])
        diagnosis, sheet = self._diagnose(run, at, c)
        run.failed.append((at, rendered.image, rendered.coverage))
        return self._result(gc, "fail", c.failures(), diagnosis=diagnosis, sheet=sheet,
                            seconds=time.perf_counter() - start)

    def _diagnose(self, run: _Run, at: int, c):
        """Which terms are off, where and which way; the likely mistakes are named later (`_name_mistakes`)."""
        gc = run.graded[at]
        self.data.start_mutants(gc, run.worker.renderer_string)  # rendered while the other checks are graded
        signed = (c.gpu8.astype(np.int16) - c.reference8.astype(np.int16)).mean(axis=2)
        over = c.over_mask
        wrong = over | c.gpu_only | c.reference_only | c.edge_flips
        masks = self.data.regions(gc)
        region = locate(over if over.any() else wrong, masks)
        direction = _direction(signed, over)
        terms = self._terms(run, at)
        parts = [f"{_words(terms)} {'is' if len(terms) == 1 else 'are'} off"
                 if terms else "each term alone matches, their sum does not"]
        if region:
            parts.append(f"on the {region}" if region != "facing away" else "on the side facing away from the light "
                         "(n·l ≤ 0)")
        if direction:
            parts.append(direction + _elsewhere(signed, over, direction))
        elif c.coverage_mismatches:
            parts.append("the outline differs")
        region_mask = masks[region] & wrong if region else wrong
        sheet = SheetData(c.gpu8, c.reference8, signed, region_mask if region_mask.any() else wrong)
        return Diagnosis(terms, region, direction, [], ", ".join(parts), []), sheet

    def _send_terms(self, run: _Run, checks: tuple[GradedCheck, ...]) -> None:
        """Send the renders of each term alone of `checks` that the run's child was not sent yet (`terms_sent`
        records them)."""
        worker, sent = run.worker, run.terms_sent
        for gc in checks:
            if gc in sent and sent[gc][0] is worker:
                continue
            sent[gc] = (worker, [(t, worker.send(gc.check.scene_path, gc.mode, self.exercise.size, (t,)))
                                 for t in self.data.terms_alone(gc)])

    def _terms(self, run: _Run, at: int) -> list[str]:
        """The terms whose image alone fails, student's against the reference's (each rendered by itself). Where
        the child stopped at a render queued before them (another check's), a fresh one renders those left, then
        the checks after this one that have no answer."""
        gc = run.graded[at]
        terms = gc.check.scene.render.terms
        if len(terms) == 1:
            return list(terms)
        todo = run.terms_sent.pop(gc)[1]  # sent with the check's failure (`_check`)
        off, k, restarted = [], 0, False
        while k < len(todo):
            term, pending = todo[k]
            ref = self.data.reference(gc, (term,))
            rendered = run.worker.receive(pending)
            if rendered.status == NOT_RUN and not restarted:
                restarted = True
                self._restart(run)
                todo[k:] = [(t, run.worker.send(gc.check.scene_path, gc.mode, self.exercise.size, (t,)))
                            for t, _ in todo[k:]]
                self._resend(run, at + 1)
                continue
            if rendered.status == "ok" and not self.data.matches(gc, rendered.image, rendered.coverage, ref):
                off.append(term)
            k += 1
        return off


def _likely(catalogue: Catalogue, mistakes: list[str]) -> str:
    return "; likely mistake: " + "; ".join(f"{catalogue.get(m).title} ({m})" for m in mistakes) if mistakes else ""


def _answered(pending: Pending) -> bool:
    """Whether a request has its answer (a render a stopped child never got to has none)."""
    return pending.result is not None and pending.result.status != NOT_RUN


def grade(exercise: Exercise, submission: str | Path, catalogue: Catalogue | None = None,
          timeout: float = DEFAULT_TIMEOUT, memory: int = DEFAULT_MEMORY) -> Report:
    """Grade one submission (a folder, a file or a string of GLSL for a one-file exercise). `catalogue` defaults
    to the catalogue.toml beside the exercise folder, if there is one."""
    if catalogue is None:
        catalogue = default_catalogue(exercise)
    with Grader(exercise, catalogue, timeout, memory) as grader:
        return grader.grade(submission)


def default_catalogue(exercise: Exercise) -> Catalogue:
    from .load import load_catalogue

    path = exercise.folder.parent / "catalogue.toml"
    return load_catalogue(path) if path.is_file() else EMPTY_CATALOGUE
