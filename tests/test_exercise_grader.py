"""The exercise grader on its own small exercise, tests/data/exercises/diffuse: full marks for the
solution and for a correct variant, 0 for the starter without a crash, each planted mistake named by its own id
with the right direction and region, a shader that never finishes stopped without stopping the batch or leaving
a process behind, and the refusals of untrusted input."""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import pytest

from shading_lab.errors import ExerciseError
import importlib

from shading_lab.exercises import Grader, compose, load_catalogue, load_exercise
from shading_lab.paths import CACHE_ENV

grade_module = importlib.import_module("shading_lab.exercises.grade")
expected_module = importlib.import_module("shading_lab.exercises.expected")

DATA = Path(__file__).parent / "data" / "exercises"
EXERCISE = DATA / "diffuse"
SOLUTION = (EXERCISE / "solution" / "diffuse.glsl").read_text()
LOOP = SOLUTION.replace("return kd", "float s = dot(N, L);\n    while (s < 2.0) { s = " + "sin(" * 64 + "s" + ")" * 64
                       + " + 0.5; }\n    return s * kd")
"""A loop that never ends (|sin| + 0.5 < 2). llvmpipe gives up on a loop after 65535 iterations, so with 64 sines
an iteration a 64x48 image takes minutes (about 2 s per sine)."""


@pytest.fixture(scope="module")
def cache(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("cache")
    old = os.environ.get(CACHE_ENV)
    os.environ[CACHE_ENV] = str(path)
    yield path
    if old is None:
        os.environ.pop(CACHE_ENV, None)
    else:
        os.environ[CACHE_ENV] = old


@pytest.fixture(scope="module")
def grader(cache):
    exercise = load_exercise(EXERCISE)
    with Grader(exercise, load_catalogue(DATA / "catalogue.toml")) as g:
        yield g


def _submission(tmp_path: Path, text: str, name: str = "sub") -> Path:
    folder = tmp_path / name
    folder.mkdir()
    (folder / "diffuse.glsl").write_text(text)
    return folder


def test_solution_scores_full_marks_and_the_starter_zero(grader):
    solution = grader.grade(EXERCISE / "solution")
    assert [c.status for c in solution.checks] == ["pass"] * 3
    assert solution.score == solution.max_score == 4.0
    starter = grader.grade(EXERCISE / "starter")
    assert starter.score == 0.0 and [c.status for c in starter.checks] == ["fail"] * 3
    for c in starter.checks:
        assert c.diagnosis.terms == ["diffuse"] and c.diagnosis.direction == "too dark"
        assert c.diagnosis.region == "lit side" and c.diagnosis.mistakes == []
    assert [c.hidden for c in starter.checks] == [False, False, True]


EXPECTED = {"abs-not-max": ("too bright", "facing away"), "kd-missing": ("too bright", "lit side"),
            "half-diffuse": ("too dark", "lit side")}
"""Independently of the grader: |n·l| lights the side facing away, kd ≤ 1 left out brightens the lit side,
halving darkens it."""


@pytest.mark.parametrize("mistake", sorted(EXPECTED))
def test_each_planted_mistake_is_named_by_its_own_id(grader, tmp_path, mistake):
    m = grader.catalogue.get(mistake)
    text = compose.mutant(grader.exercise, m).files["diffuse.glsl"].decode()
    assert text != SOLUTION
    report = grader.grade(_submission(tmp_path, text))
    assert report.mistakes == [mistake]
    direction, region = EXPECTED[mistake]
    failed = [c for c in report.checks if c.status == "fail"]
    assert failed, report.text()
    for c in failed:
        assert (c.diagnosis.direction, c.diagnosis.region) == (direction, region), c.diagnosis
        assert c.diagnosis.terms == ["diffuse"] and c.diagnosis.hints == [m.hint.strip()]
    assert f"({mistake})" in report.text()


def test_a_correct_variant_scores_full_marks(grader, tmp_path):
    variant = ("vec3 diffuse_term(vec3 kd, vec3 I, vec3 N, vec3 L) {\n"
               "    float c = clamp(dot(L, N), 0.0, 1.0);\n    return c * I * kd;\n}\n")
    assert grader.grade(_submission(tmp_path, variant)).score == 4.0


def test_a_mistake_is_named_only_where_it_explains_every_check(cache, tmp_path):
    """The Phong starter's empty specular term matches `reflect-sign` on the sphere whose mirrored highlight is out
    of sight, but not on the sphere lit from behind: no mistake is named. The real sign error is named."""
    folder = Path(__file__).parent.parent / "exercises" / "02-phong-specular"
    exercise = load_exercise(folder)
    with Grader(exercise, load_catalogue(folder.parent / "catalogue.toml")) as g:
        starter = g.grade(folder / "starter")
        assert starter.score == 0 and all(c.status == "fail" for c in starter.checks)
        assert [c.diagnosis.mistakes for c in starter.checks] == [[]] * len(starter.checks)
        mistake = g.catalogue.get("reflect-sign")
        (edit,) = [e for e in mistake.edits if e.exercise == folder.name]
        flipped = tmp_path / "reflect-sign"
        flipped.mkdir()
        text = (folder / "solution" / edit.file).read_text()
        (flipped / edit.file).write_text(text.replace(edit.find, edit.replace))
        named = {m for c in g.grade(flipped).checks if c.diagnosis for m in c.diagnosis.mistakes}
        assert named == {"reflect-sign"}


def test_shading_lab_check_takes_a_string_of_glsl(cache):
    import shading_lab

    report = shading_lab.check(EXERCISE, SOLUTION)
    assert report.score == 4.0 and report.submission == "GLSL string"
    assert "<table>" in report._repr_html_()


def test_the_mutants_are_rendered_once_per_exercise_and_cached(cache, grader, tmp_path):
    """A second grader of the same exercise (a new run) finds the mutant images on disk: no mutant is rendered."""
    wrong = _submission(tmp_path, SOLUTION.replace("return kd", "return 0.25 * kd"))
    grader.grade(wrong)
    assert any(cache.rglob("mutant-*.arrays"))
    with Grader(grader.exercise, grader.catalogue) as again:
        report = again.grade(wrong)
        assert again.data.mutant_renders == 0
    assert report.score == 0 and report.mistakes == []


def test_compile_errors_name_the_students_file_and_line(grader, tmp_path):
    report = grader.grade(_submission(tmp_path, SOLUTION.replace("max(0.0, dot(N, L))", "max(0.0, dot(N, L)")))
    assert [c.status for c in report.checks] == ["compile error"] * 3
    assert "diffuse.glsl:3" in report.checks[0].details[0], report.checks[0].details


class _Recorded(grade_module.Worker):
    pids: list[int] = []

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        _Recorded.pids.append(self.proc.pid)


def _gone(pid: int) -> bool:
    try:
        os.killpg(pid, 0)
    except ProcessLookupError:
        return True
    return False


BOMB = ("#define M0 s\n" + "".join(f"#define M{i} (M{i - 1} + M{i - 1})\n" for i in range(1, 40))
        + SOLUTION.replace("return kd", "float s = 1.0;\n    s = M39;\n    return s * kd"))
"""A compile bomb: 39 macros, each twice the one before, expand to 2^39 terms in the driver's preprocessor."""


@pytest.mark.parametrize("text", [LOOP, BOMB], ids=["loop", "compile bomb"])
def test_a_shader_that_never_ends_times_out_and_the_batch_goes_on(cache, tmp_path, monkeypatch, text):
    monkeypatch.setattr(grade_module, "Worker", _Recorded)
    _Recorded.pids = []
    exercise = load_exercise(EXERCISE)
    with Grader(exercise, timeout=1.0) as g:
        looping = g.grade(_submission(tmp_path, text))
        assert len(_Recorded.pids) == 2 and all(_gone(pid) for pid in _Recorded.pids)
        after = g.grade(EXERCISE / "solution")
    assert [c.status for c in looping.checks] == ["timed out"] * 3 and looping.score == 0
    assert "longer than 1 s" in looping.checks[0].details[0]
    assert "not run" in looping.checks[2].details[0]
    assert after.score == 4.0
    assert len(_Recorded.pids) == 3
    assert all(_gone(pid) for pid in _Recorded.pids)


TERM_LOOP = SOLUTION.replace("    return kd", "#ifndef USE_AMBIENT\n    float s = dot(N, L);\n"
                            + "    while (s < 2.0) { s = " + "sin(" * 64 + "s" + ")" * 64 + " + 0.5; }\n"
                            + "    kd *= s;\n#endif\n    return kd")
"""The solution, with LOOP's endless loop where the ambient term is not compiled: a check renders as the
solution, its diffuse term alone never ends."""


def test_a_term_render_nobody_needs_that_hangs_costs_the_next_check_nothing(cache, tmp_path, monkeypatch):
    """The first check's term renders are queued before the second check's render; when the first check passes
    and one of them hangs, the child is stopped and the second check is rendered by a fresh one: not "not run",
    and no stop counted against the submission."""
    monkeypatch.setattr(grade_module, "Worker", _Recorded)
    _Recorded.pids = []
    with Grader(load_exercise(EXERCISE), timeout=1.0) as g:
        report = g.grade(_submission(tmp_path, TERM_LOOP))
    assert [c.status for c in report.checks] == ["pass"] * 3 and report.score == 4.0
    assert len(_Recorded.pids) == 2 and all(_gone(pid) for pid in _Recorded.pids)


def test_a_grading_process_that_dies_is_crashed_and_the_batch_goes_on(cache, tmp_path):
    exercise = load_exercise(EXERCISE)
    with Grader(exercise, memory=64 << 20) as g:
        report = g.grade(EXERCISE / "solution")
    assert [c.status for c in report.checks] == ["crashed"] * 3 and report.score == 0
    assert "the grading process ended" in report.checks[0].details[0]


def test_links_special_and_large_files_are_refused(grader, tmp_path):
    linked = tmp_path / "linked"
    linked.mkdir()
    (linked / "diffuse.glsl").symlink_to(EXERCISE / "solution" / "diffuse.glsl")
    report = grader.grade(linked)
    assert {c.status for c in report.checks} == {"refused"} and "symbolic link" in report.checks[0].details[0]
    big = _submission(tmp_path, SOLUTION + "//" + "x" * (compose.MAX_FILE_BYTES + 1), "big")
    assert "at most 256 KiB" in grader.grade(big).checks[0].details[0]
    fifo = tmp_path / "fifo"
    fifo.mkdir()
    os.mkfifo(fifo / "diffuse.glsl")
    assert "FIFO" in grader.grade(fifo).checks[0].details[0]
    empty = tmp_path / "empty"
    empty.mkdir()
    assert "does not exist" in grader.grade(empty).checks[0].details[0]


ENDLESS = {
    "while (true) {}": 1, "x;\nwhile(true){ x += 1.0; }": 2, "for (;;) { }": 1, "for (int i = 0; ; i++) { y++; }": 1,
    "do { x++; } while (true);": 1, "/* while (true) {} */ while (1) x++;": 1, "while (!false) { }": 1,
}
ENDING = ["while (true) { if (a) break; }", "for (int i = 0; i < 4; i++) { }",
          "do { if (x) return 1.0; } while (true);", "while (s < 2.0) { s = sin(s); }", "// while (true) {}\nreturn x;", "while (true) return x;",
          "float truest = 1.0; while (truest > 0.0) {}", "while (true) { discard; }",
          "while (true) if (a) { b = 1; } else break;", "#define STOP break\nwhile (true) { STOP; }",
          "for(;;){break;" * 4000]
"""The last: 4,000 loop headers, which a search per header through the text took 10 s to read (the checker runs
in the grading parent, before any time limit); brackets are matched once."""


def test_loops_that_can_never_end_are_found_and_loops_that_can_are_not():
    from shading_lab.exercises.endless import endless_loop

    assert {src: endless_loop(src) for src in ENDLESS} == ENDLESS
    assert [src for src in ENDING if endless_loop(src) is not None] == []


def test_a_loop_that_never_ends_is_refused_with_its_line_and_the_batch_goes_on(grader, tmp_path):
    """llvmpipe stops `while (true) {}` after 65,535 rounds and renders on (a GPU hangs): the grader refuses it
    before anything runs, naming the file and line, for 0 points."""
    lines = SOLUTION.splitlines()
    at = next(i for i, line in enumerate(lines) if "return kd" in line)
    lines.insert(at, "    while (true) {}")
    report = grader.grade(_submission(tmp_path, "\n".join(lines) + "\n", "endless"))
    assert {c.status for c in report.checks} == {"refused"} and report.score == 0
    assert f"diffuse.glsl, line {at + 1}: this loop's condition is always true" in report.checks[0].details[0]
    assert grader.grade(EXERCISE / "solution").score == report.max_score


def test_an_include_cannot_leave_the_composed_folder(grader, tmp_path):
    sneaky = '#include "../../../../../../etc/passwd"\n' + SOLUTION
    report = grader.grade(_submission(tmp_path, sneaky))
    assert [c.status for c in report.checks] == ["compile error"] * 3
    assert "includes may only reach files there" in report.checks[0].details[0]


def test_the_report_formats(grader, tmp_path):
    report = grader.grade(_submission(tmp_path, SOLUTION.replace("max(0.0, dot(N, L))", "abs(dot(N, L))")))
    data = report.to_dict()
    assert data["score"] == report.score and data["mistakes"] == ["abs-not-max"]
    assert data["checks"][0]["diagnosis"]["direction"] == "too bright"
    gs = report.gradescope()
    assert set(gs) >= {"score", "tests", "output"}
    assert [set(t) for t in gs["tests"]] == [{"name", "score", "max_score", "output", "visibility"}] * 3
    assert [t["visibility"] for t in gs["tests"]] == ["visible", "visible", "after_published"]
    html = report._repr_html_()
    assert "<table>" in html and "data:image/png;base64," in html and "abs-not-max" in html
    paths = report.write_sheets(tmp_path / "sheets")
    assert len(paths) == len([c for c in report.checks if c.status == "fail"]) >= 1


def test_the_sheet_shows_red_where_too_bright_and_outlines_the_region(grader, tmp_path):
    from PIL import Image

    report = grader.grade(_submission(tmp_path, SOLUTION.replace("return kd", "return 0.5 * kd")))
    path = report.write_sheets(tmp_path / "sheets")[0]
    sheet = np.asarray(Image.open(path).convert("RGB")).astype(int)
    third = (sheet.shape[1] - 12) // 3
    diff = sheet[22:22 + third * 48 // 64, 2 * (third + 6):]
    blue = (diff[..., 2] > 150) & (diff[..., 0] < 60)
    red = (diff[..., 0] > 150) & (diff[..., 2] < 60) & (diff[..., 1] < 100)
    assert blue.sum() > 500 and red.sum() == 0, (blue.sum(), red.sum())
    yellow = (sheet[..., 0] > 200) & (sheet[..., 1] > 180) & (sheet[..., 2] < 60)
    assert yellow[22:22 + third * 48 // 64, :third].sum() > 50


def test_a_bad_exercise_file_names_the_file_and_key(tmp_path):
    import shutil

    folder = tmp_path / "diffuse"
    shutil.copytree(EXERCISE, folder)
    toml = folder / "exercise.toml"
    toml.write_text(toml.read_text().replace("[grading]", "[grading]\nsise = [1, 2]"))
    with pytest.raises(ExerciseError, match=r"exercise.toml: key 'grading.sise' is not a key of grading"):
        load_exercise(folder)
    toml.write_text(toml.read_text().replace("sise = [1, 2]\n", "").replace('modes = ["flat"]', 'modes = ["flta"]'))
    with pytest.raises(ExerciseError, match=r"key 'checks\[1\].modes' is \['flta'\], but a list of distinct modes"):
        load_exercise(folder)


def test_a_catalogue_edit_that_does_not_apply_is_refused_at_load(tmp_path):
    import shutil

    shutil.copytree(DATA, tmp_path / "ex")
    cat = tmp_path / "ex" / "catalogue.toml"
    cat.write_text(cat.read_text().replace('find = "max(0.0, dot(N, L))"', 'find = "max(0.0, dot(L, N))"'))
    with pytest.raises(ExerciseError, match=r"mistake\[0\].edit\[0\].find' = 'max\(0.0, dot\(L, N\)\)' occurs 0 times"):
        load_catalogue(cat)


def test_a_full_copy_of_shaders_is_a_submission(grader, tmp_path):
    import shutil

    from shading_lab.paths import SHADER_DIR

    copy = tmp_path / "shaders"
    shutil.copytree(SHADER_DIR, copy)
    report = grader.grade(copy)
    assert {c.status for c in report.checks} == {"refused"} and "without diffuse.glsl" in report.checks[0].details[0]
    (copy / "diffuse.glsl").write_text(SOLUTION)
    assert grader.grade(copy).score == 4.0


def test_a_grading_process_killed_mid_render_is_crashed(cache, tmp_path, monkeypatch):
    """As a driver crash would: the child dies of SIGSEGV while it draws; that check is "crashed" with the
    signal named, the next one is graded by a fresh child."""
    import signal
    import threading
    import time

    monkeypatch.setattr(grade_module, "Worker", _Recorded)
    _Recorded.pids = []

    def crash_first_child() -> None:
        deadline = time.monotonic() + 60
        while not _Recorded.pids and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(1.0)
        os.kill(_Recorded.pids[0], signal.SIGSEGV)

    killer = threading.Thread(target=crash_first_child)
    killer.start()
    with Grader(load_exercise(EXERCISE), timeout=4.0) as g:
        report = g.grade(_submission(tmp_path, LOOP))
    killer.join()
    assert report.checks[0].status == "crashed", report.text()
    assert "killed by SIGSEGV" in report.checks[0].details[0]
    assert report.checks[1].status == "timed out" and len(_Recorded.pids) >= 2
    assert all(_gone(pid) for pid in _Recorded.pids)


def test_the_regions_agree_with_the_reference_shading(grader):
    """Independently of regions.py's geometry: the side facing away is where the reference's diffuse term alone is
    0 (n·l ≤ 0), the lit side where it is not; the silhouette band runs along the outline."""
    gc = grader.exercise.graded[0]
    masks = grader.data.regions(gc)
    ref = grader.data.reference(gc)
    covered = ref.owner >= 0
    dark = covered & (grader.data.reference(gc, ("diffuse",)).image.max(axis=2) == 0)
    agree = np.count_nonzero((masks["facing away"] == dark) & covered) / np.count_nonzero(covered)
    assert agree > 0.99 and dark.sum() > 100, agree
    assert not (masks["lit side"] & masks["facing away"]).any()
    assert ((masks["lit side"] | masks["facing away"]) == covered).all()
    from shading_lab.compare import coverage_edges

    edge = coverage_edges(covered) & covered
    assert (masks["silhouette"] >= edge).all() and masks["silhouette"].sum() < 3 * edge.sum()


def test_requests_sent_together_come_back_to_their_own_sender(grader, tmp_path):
    """The child renders requests sent at once in order; each answer reaches its own request, whichever is waited
    for first, and is the image the same request gives alone."""
    from shading_lab.exercises.sandbox import Worker

    folder = compose.compose(grader.exercise, {"diffuse.glsl": SOLUTION.encode()}, None).write(tmp_path / "shaders")
    asks = [(gc.check.scene_path, gc.mode, None) for gc in grader.exercise.graded]
    asks.append((grader.exercise.graded[0].check.scene_path, "phong", ("ambient",)))
    with Worker(folder) as worker:
        pending = [worker.send(scene, mode, grader.exercise.size, terms) for scene, mode, terms in asks]
        together = [worker.receive(p) for p in reversed(pending)][::-1]
        alone = [worker.render(scene, mode, grader.exercise.size, terms) for scene, mode, terms in asks]
        assert worker.renderer_string
    assert [r.status for r in together] == ["ok"] * len(asks)
    for a, b in zip(together, alone):
        assert np.array_equal(a.image, b.image) and np.array_equal(a.coverage, b.coverage)
    assert len({a.image.tobytes() for a in together}) == len(asks)


def test_requests_behind_one_that_hangs_are_not_run_and_nothing_is_left(tmp_path):
    from shading_lab.exercises.sandbox import NOT_RUN, Worker

    exercise = load_exercise(EXERCISE)
    folder = compose.compose(exercise, {"diffuse.glsl": LOOP.encode()}, None).write(tmp_path / "shaders")
    gc = exercise.graded[0]
    with Worker(folder, timeout=1.0) as worker:
        first, second = (worker.send(gc.check.scene_path, gc.mode, exercise.size) for _ in range(2))
        assert worker.receive(second).status == NOT_RUN
        assert first.result.status == "timed out" and worker.dead == "timed out"
        assert worker.render(gc.check.scene_path, gc.mode, exercise.size).status == NOT_RUN
        assert _gone(worker.proc.pid)


def test_an_answer_waiting_in_the_pipe_counts_however_late_the_parent_reads_it(tmp_path):
    """The parent may be busy (a cold reference, the mutants' lock) past a check's time limit while the child has
    long answered: the answer in the pipe is the check's, not "timed out"."""
    from shading_lab.exercises.sandbox import Worker

    exercise = load_exercise(EXERCISE)
    folder = compose.compose(exercise, {"diffuse.glsl": SOLUTION.encode()}, None).write(tmp_path / "shaders")
    gc = exercise.graded[0]
    with Worker(folder, timeout=5.0) as worker:
        assert worker.render(gc.check.scene_path, gc.mode, exercise.size).status == "ok"
        worker.timeout = 0.2
        late = worker.send(gc.check.scene_path, gc.mode, exercise.size)
        time.sleep(3.0)
        assert worker.receive(late).status == "ok" and worker.dead is None


def test_the_first_renders_time_limit_counts_from_the_childs_start_not_the_parents_first_read(tmp_path):
    """The parent reads the child's first answer only after computing the references: a render that hangs from
    the moment the child is ready is stopped `timeout` after that moment, not `timeout` after the parent looks."""
    from shading_lab.exercises.sandbox import Worker

    exercise = load_exercise(EXERCISE)
    folder = compose.compose(exercise, {"diffuse.glsl": LOOP.encode()}, None).write(tmp_path / "shaders")
    gc = exercise.graded[0]
    with Worker(folder, timeout=1.0) as worker:
        pending = worker.send(gc.check.scene_path, gc.mode, exercise.size)
        time.sleep(4.0)  # the child is ready within about 1 s, and hangs from then on
        start = time.monotonic()
        assert worker.receive(pending).status == "timed out"
        assert time.monotonic() - start < 0.5


def test_a_solution_renders_no_mutant_and_computes_no_region(tmp_path, monkeypatch):
    """Mutant images and region masks serve the diagnosis of a failed check only: a student who passes every
    check, even the first one a machine grades, pays for neither."""
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "cache"))

    def no_regions(*args, **kwargs):
        raise AssertionError("region masks computed for a check that passed")

    monkeypatch.setattr(expected_module, "region_masks", no_regions)
    with Grader(load_exercise(EXERCISE), load_catalogue(DATA / "catalogue.toml")) as g:
        report = g.grade(EXERCISE / "solution")
        assert report.score == 4.0 and g.data.mutant_renders == 0
    assert not list((tmp_path / "cache").rglob("mutant-*")) and list((tmp_path / "cache").rglob("ref-*"))


def test_the_region_masks_are_kept_on_disk(tmp_path, monkeypatch):
    """A later grader (a new run) reads a check's region masks from the cache instead of computing them."""
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "cache"))
    exercise = load_exercise(EXERCISE)
    gc = exercise.graded[0]
    with Grader(exercise) as g:
        computed = g.data.regions(gc)
    monkeypatch.setattr(expected_module, "region_masks", None)
    with Grader(exercise) as g:
        loaded = g.data.regions(gc)
    assert list(loaded) == list(computed) and "facing away" in loaded
    assert all(np.array_equal(loaded[k], computed[k]) and loaded[k].dtype == bool for k in computed)


def test_a_damaged_cache_file_is_computed_again(tmp_path, monkeypatch):
    """Cache files are renamed into place without fsync: one a power cut truncated, or of the right length with a
    damaged byte, must not load (it is computed again), and the grade is the same as from a clean cache."""
    from shading_lab.exercises.arrays import read_arrays

    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "cache"))
    exercise = load_exercise(EXERCISE)
    catalogue = load_catalogue(DATA / "catalogue.toml")
    wrong = _submission(tmp_path, SOLUTION.replace("max(0.0, dot(N, L))", "abs(dot(N, L))"))
    with Grader(exercise, catalogue) as g:
        first = g.grade(wrong)
    files = sorted((tmp_path / "cache").rglob("*.arrays"))
    assert {p.name.split("-")[0] for p in files} >= {"ref", "regions", "mutant"}
    assert not list((tmp_path / "cache").rglob("*.tmp"))
    flipped = {}
    for i, p in enumerate(files):
        data = p.read_bytes()
        if i % 4 == 3:  # the right length, one byte of an array's data damaged
            flipped[p] = data[:len(data) // 2] + bytes([data[len(data) // 2] ^ 0x10]) + data[len(data) // 2 + 1:]
            p.write_bytes(flipped[p])
        else:
            p.write_bytes(data[: [len(data) // 2, len(data) - 30, 0][i % 4]])
    assert {p.name.split("-")[0] for p in flipped} >= {"ref", "regions", "mutant"}
    with Grader(exercise, catalogue) as g:
        again = g.grade(wrong)
        assert g.data.mutant_renders > 0
    assert all(p.read_bytes() != damaged and read_arrays(p) for p, damaged in flipped.items())
    assert [(c.status, c.points, c.diagnosis and c.diagnosis.message) for c in again.checks] == \
        [(c.status, c.points, c.diagnosis and c.diagnosis.message) for c in first.checks]
    assert again.mistakes == ["abs-not-max"]


def test_a_checks_fragments_are_let_go_once_its_references_and_regions_are_kept(tmp_path, monkeypatch):
    """The reference's rasterization of a check (megabytes) is not kept for the grader's lifetime: once a failed
    check's references (each term alone too) and regions are computed it is dropped, and a bound asked for later
    rasterizes it again without keeping it, and gives the bound of a rasterization of its own."""
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "cache"))
    exercise = load_exercise(EXERCISE)
    wrong = _submission(tmp_path, SOLUTION.replace("max(0.0, dot(N, L))", "abs(dot(N, L))"))
    from shading_lab.numerics import expected
    from shading_lab.reference.render import rasterize_draw_list

    with Grader(exercise) as g:
        report = g.grade(wrong)
        failed = [gc for gc, c in zip(exercise.graded, report.checks) if c.status == "fail"]
        assert failed and all(("fragments", gc) not in g.data._memo for gc in failed)
        bounds = [g.data.bound(gc) for gc in failed]
        assert all(("fragments", gc) not in g.data._memo for gc in failed), "a late bound kept its fragments"
        draw_lists = [g.data.draw_list(gc) for gc in failed]
    for b, dl in zip(bounds, draw_lists):
        assert np.array_equal(b, expected(dl, rasterize_draw_list(dl)).bound)


def test_the_cache_key_holds_the_code_it_keeps_results_of(tmp_path, monkeypatch):
    """A change to the reference renderer (or any file of CODE_FILES) moves the exercise's cache folder, so old
    images are never reused; every file named there exists."""
    import shutil

    exercise = load_exercise(EXERCISE)
    for name in expected_module.CODE_FILES:
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(expected_module.PACKAGE / name, tmp_path / name)
    monkeypatch.setattr(expected_module, "PACKAGE", tmp_path)
    folders = [expected_module.ExerciseData(exercise, load_catalogue(DATA / "catalogue.toml")).folder]
    for name in ("reference/render.py", "exercises/regions.py"):
        with (tmp_path / name).open("a") as fh:
            fh.write("\n# changed\n")
        folders.append(expected_module.ExerciseData(exercise, load_catalogue(DATA / "catalogue.toml")).folder)
    assert len(set(folders)) == 3


def test_one_child_renders_several_folders_each_with_its_own_programs(grader, tmp_path):
    """The mutants share a child: requests for two folders, interleaved, give each folder's own image (the one a
    child of that folder alone gives), not the programs of the folder asked for before."""
    from shading_lab.exercises.sandbox import Worker

    mutant = compose.mutant(grader.exercise, grader.catalogue.get("abs-not-max")).write(tmp_path / "mutant")
    solution = compose.solution(grader.exercise).write(tmp_path / "solution")
    gc = grader.exercise.graded[0]
    ask = (gc.check.scene_path, gc.mode, grader.exercise.size)
    with Worker(solution) as worker:
        shared = [worker.render(*ask, shaders=folder) for folder in (solution, mutant, solution, mutant)]
    alone = {}
    for folder in (solution, mutant):
        with Worker(folder) as worker:
            alone[folder] = worker.render(*ask)
    assert not np.array_equal(alone[solution].image, alone[mutant].image)
    for rendered, folder in zip(shared, (solution, mutant, solution, mutant)):
        assert rendered.status == "ok" and np.array_equal(rendered.image, alone[folder].image)


class _Logged(grade_module.Worker):
    """A student's grading child that records the requests it is sent."""

    sent: list[tuple[str, str, tuple | None]] = []

    def send(self, scene, mode, size, terms=None, shaders=None):
        _Logged.sent.append((Path(scene).name, mode, terms))
        return super().send(scene, mode, size, terms, shaders)


def test_a_failed_check_sends_the_next_checks_terms_and_the_diagnosis_is_unchanged(tmp_path, monkeypatch):
    """The first check's term renders are sent right behind its render, and those of the checks after a failed one
    with its own (a wrong student fails those too), behind the checks' renders; the report is the one sending each
    check's terms only when it fails gives."""
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "cache"))
    monkeypatch.setattr(grade_module, "Worker", _Logged)
    exercise, catalogue = load_exercise(EXERCISE), load_catalogue(DATA / "catalogue.toml")
    wrong = _submission(tmp_path, SOLUTION.replace("max(0.0, dot(N, L))", "abs(dot(N, L))"))
    reports = {}
    for lookahead in (0, grade_module.TERMS_LOOKAHEAD):
        monkeypatch.setattr(grade_module, "TERMS_LOOKAHEAD", lookahead)
        _Logged.sent = []
        with Grader(exercise, catalogue) as g:
            reports[lookahead] = g.grade(wrong).to_dict()
        full = [(gc.check.scene_path.name, gc.mode, None) for gc in exercise.graded]
        terms = [[(s, m, (t,)) for t in ("ambient", "diffuse")] for s, m, _ in full]
        assert _Logged.sent[:5] == [full[0], *terms[0], *full[1:]]
        if lookahead:
            assert _Logged.sent[5:] == terms[1] + terms[2]
    for r in reports.values():
        for c in r["checks"]:
            c.pop("seconds")
    assert reports[0] == reports[grade_module.TERMS_LOOKAHEAD]
    failed = [c for c in reports[0]["checks"] if c["status"] == "fail"]
    assert len(failed) >= 2 and all(c["diagnosis"]["terms"] == ["diffuse"] for c in failed)
    assert any("abs-not-max" in c["diagnosis"]["mistakes"] for c in failed)


def test_a_fresh_child_is_sent_only_the_renders_the_stopped_one_did_not_answer(tmp_path, monkeypatch):
    """A wrong submission whose diffuse term alone hangs stops the child at each failed check's terms; the third
    check is answered already when the second one's terms stop it (it was queued before them): it is not
    rendered again."""
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "cache"))
    monkeypatch.setattr(grade_module, "Worker", _Logged)
    _Logged.sent = []
    wrong = TERM_LOOP.replace("max(0.0, dot(N, L))", "abs(dot(N, L))")
    with Grader(load_exercise(EXERCISE), timeout=1.0) as g:
        report = g.grade(_submission(tmp_path, wrong))
    assert [c.status for c in report.checks] == ["fail", "fail", "pass"]
    full = [s for s, m, terms in _Logged.sent if terms is None]
    first, second, third = (gc.check.scene_path.name for gc in g.exercise.graded)
    assert full == [first, second, third, second, third]


class _HangsAt(grade_module.Worker):
    """A student's grading child whose render of one request (scene file, mode, terms) runs `loop`'s shaders."""

    target: tuple = ()
    loop: Path | None = None

    def send(self, scene, mode, size, terms=None, shaders=None):
        if (Path(scene).name, mode, terms) == self.target:
            shaders = self.loop
        return super().send(scene, mode, size, terms, shaders)


def test_a_checks_terms_queued_behind_another_checks_render_that_hangs_are_rendered_by_a_fresh_child(
        tmp_path, monkeypatch):
    """The second check's terms are queued behind the third check's render: when that one hangs, the third check
    is "timed out" and the second one's terms are rendered by a fresh child, so its diagnosis is the first one's
    (the diffuse term is off), not "each term alone matches"."""
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "cache"))
    monkeypatch.setattr(grade_module, "Worker", _HangsAt)
    exercise = load_exercise(EXERCISE)
    third = exercise.graded[2]
    _HangsAt.target = (third.check.scene_path.name, third.mode, None)
    _HangsAt.loop = compose.compose(exercise, {"diffuse.glsl": LOOP.encode()}, None).write(tmp_path / "loop")
    with Grader(exercise, timeout=1.0) as g:
        report = g.grade(_submission(tmp_path, SOLUTION.replace("max(0.0, dot(N, L))", "abs(dot(N, L))")))
    assert [c.status for c in report.checks] == ["fail", "fail", "timed out"]
    assert [c.diagnosis.terms for c in report.checks[:2]] == [["diffuse"], ["diffuse"]]


def test_mutant_renders_queued_behind_a_child_that_died_are_sent_again(tmp_path, monkeypatch):
    """A failed check sends the mutant renders of the next checks too; when the mutants' child dies, those not run
    are rendered by a fresh child: the same images as a grader that asks for them one check at a time."""
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "cache"))
    exercise, catalogue = load_exercise(EXERCISE), load_catalogue(DATA / "catalogue.toml")
    first, later = exercise.graded[0], exercise.graded[-1]
    with grade_module.Worker(compose.solution(exercise).write(tmp_path / "s")) as worker:
        renderer = worker.renderer_string
    with Grader(exercise, catalogue) as g:
        data = g.data
        data.start_mutants(first, renderer)
        assert len(data._mutant_sent) == len(exercise.graded) * len(data.mistakes)
        data._mutant_worker.kill()
        got = data.mutants(later, data.mistakes, renderer)
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "fresh"))
    with Grader(exercise, catalogue) as g:
        want = g.data.mutants(later, g.data.mistakes, renderer)
    assert set(got) == set(want) == {m.id for m in catalogue.for_exercise(exercise.name)}
    assert any(w is not None for w in want.values())
    for m, w in want.items():
        assert (got[m] is None) == (w is None) and (w is None or np.array_equal(got[m].image, w.image)), m


def test_named_arrays_read_back_exactly_and_a_file_cut_short_does_not_read(tmp_path):
    """The cache's and the child's file format: every array back with its dtype and bits; a file cut anywhere, or
    with bytes after its last array, fails to read (so the cache computes it again)."""
    from shading_lab.exercises.arrays import read_arrays, write_arrays

    arrays = {"image": np.random.default_rng(1).random((5, 7, 3)), "owner": np.arange(35).reshape(5, 7) - 1,
              "names": np.array(["lit side", "silhouette"]), "same": np.array(True)}
    path = tmp_path / "a.arrays"
    with open(path, "wb") as fh:
        write_arrays(fh, **arrays)
    back = read_arrays(path)
    assert list(back) == list(arrays)
    assert all(back[k].dtype == a.dtype and np.array_equal(back[k], a) for k, a in arrays.items())
    data = path.read_bytes()
    for cut in (0, 1, 100, len(data) // 2, len(data) - 30, len(data) - 1):
        path.write_bytes(data[:cut])
        with pytest.raises((ValueError, EOFError)):
            read_arrays(path)
    path.write_bytes(data + b"\0")
    with pytest.raises(ValueError):
        read_arrays(path)
    at = len(data) - 200  # in the data of "owner", the file's length unchanged
    path.write_bytes(data[:at] + bytes([data[at] ^ 1]) + data[at + 1:])
    with pytest.raises(ValueError, match="CRC-32"):
        read_arrays(path)


def test_a_cache_file_whose_header_claims_a_huge_array_reads_as_damaged(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "cache"))
    data = expected_module.ExerciseData(load_exercise(EXERCISE), load_catalogue(DATA / "catalogue.toml"))
    data.folder.mkdir(parents=True)
    for shape in ((1 << 40,), (1 << 62, 9), (10 ** 30,)):
        with open(data.folder / "ref-huge.arrays", "wb") as fh:
            np.save(fh, np.array(["image"]))
            np.save(fh, np.array([0], dtype=np.uint32))
            np.lib.format.write_array_header_1_0(fh, {"descr": "<f8", "fortran_order": False, "shape": shape})
            fh.write(bytes(64))
        assert data._load("ref-huge") is None


def test_the_regions_interpolate_as_numpys_sum_over_the_corners():
    """regions.interpolate adds the three weighted corners in order: bit for bit numpy's sum over the corner axis
    (the masks are those the (n, 3, 3) product gave), on values wide apart in magnitude."""
    from shading_lab.exercises.regions import interpolate

    rng = np.random.default_rng(7)
    values = rng.standard_normal((500, 3)) * 10.0 ** rng.integers(-8, 8, (500, 1))
    corners = rng.integers(0, 500, (20000, 3))
    weights = rng.random((20000, 3))
    weights /= weights.sum(axis=1, keepdims=True)
    assert np.array_equal(interpolate(values, corners, weights),
                          (values[corners] * weights[:, :, None]).sum(axis=1))
