"""The shipped exercises: folders that load, solutions that match the NumPy reference in every check,
starters that compile and pass none, correct variants that pass all, and a mistake catalogue whose every entry
applies to its solution and changes the picture beyond the tolerance, told apart from the other mistakes.

Each composed program (solution, starter, mutant, variant) is drawn once per check, at the exercise's grading size,
by a module-scoped cache; tests/exercise_compose.py composes them as docs/exercises.md says the grader does.
"""

from __future__ import annotations

import re
import tomllib

import exercise_compose as xc
import pytest

from shading_lab.exercises.hooks import find_hooks, hook_name
from shading_lab.modes import reference_names
from shading_lab.paths import SHADER_DIR
from shading_lab.scene import load_scene

# One worker for the whole module: its references, mutant images and graders are made once, not once per worker.
pytestmark = pytest.mark.xdist_group("exercises")

LECTURE_ORDER = ["01-ambient-diffuse", "02-phong-specular", "03-blinn-phong", "04-attenuation-spot",
                 "05-gouraud-phong", "06-flat-normal"]
REQUIRED_IDS = ["abs-not-max", "specular-without-guard", "reflect-sign", "unnormalized-normal", "view-vector-sign",
                "blinn-for-phong", "phong-for-blinn", "half-vector-unnormalized", "attenuation-wrong",
                "spot-cutoff-degrees", "spot-exponent-missing", "pow-negative-base", "lit-in-wrong-stage",
                "vertex-normal-for-face"]
TOP_KEYS = {"title", "instructions", "files", "grading", "checks"}
CHECK_KEYS = {"name", "scene", "modes", "points"}
MAX_STARTER_LINES = 40
MUTANTS = [(e, m["id"]) for m in xc.mistakes() for e in sorted({edit["exercise"] for edit in m["edit"]})]
VARIANTS = [(e.name, v.name) for e in sorted(xc.VARIANTS.iterdir()) for v in sorted(e.iterdir())]


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    """rendered(exercise, program) -> xc.Rendered, drawn on first use; program is "solution", "starter", a mistake
    id or "variant:NAME"."""
    from shading_lab.gpu.renderer import Renderer

    cache: dict[tuple[str, str], xc.Rendered] = {}
    work = tmp_path_factory.mktemp("exercises")
    # One context for every program folder (a context costs more than the renders it makes); each folder's
    # renderer has its own programs and meshes on it.
    base = Renderer(backend="egl")

    def get(name: str, program: str) -> xc.Rendered:
        key = (name, program)
        if key not in cache:
            if program in ("solution", "starter"):
                files = xc.read_files(xc.EXERCISES / name / program, xc.student_paths(name))
            elif program.startswith("variant:"):
                files = xc.read_files(xc.VARIANTS / name / program.split(":", 1)[1], xc.student_paths(name))
            else:
                files = xc.mutant_files(name, next(m for m in xc.mistakes() if m["id"] == program))
            folder = work / f"{name}-{program.replace(':', '-')}"
            cache[key] = xc.render_all(name, files, folder, lambda d: Renderer(ctx=base.ctx, shader_dir=d))
        return cache[key]

    yield get
    base.release()


def mutants_of(name: str) -> list[str]:
    return [m for e, m in MUTANTS if e == name]


# -- the folders ------------------------------------------------------------------------------------------------


def test_six_exercises_in_the_lecture_order():
    assert xc.exercise_names() == LECTURE_ORDER


@pytest.mark.parametrize("name", LECTURE_ORDER)
def test_exercise_toml_is_complete(name):
    """The spec's keys and nothing else; every named file in starter/ and solution/, every scene loads, modes the
    reference can render, and a hidden set that is graded."""
    folder = xc.EXERCISES / name
    spec = xc.spec(name)
    assert set(spec) == TOP_KEYS
    assert isinstance(spec["title"], str) and spec["title"].strip()
    assert isinstance(spec["instructions"], str) and len(spec["instructions"].split()) > 30
    assert set(spec["grading"]) <= {"size", "tolerance"} and spec["grading"]["size"] == [320, 240]
    for f in spec["files"]:
        assert set(f) == {"path", "functions"} and f["functions"]
        for part in ("starter", "solution"):
            text = (folder / part / f["path"]).read_text(encoding="utf-8")
            for fn in f["functions"]:
                assert re.search(rf"^\w+ {fn}\(", text, re.MULTILINE), f"{part}/{f['path']} lacks {fn}"
    scenes = set()
    for check in spec["checks"]:
        assert set(check) == CHECK_KEYS and check["points"] > 0
        assert set(check["modes"]) <= set(reference_names()) and check["modes"]
        load_scene(folder / check["scene"])
        scenes.add(check["scene"])
    on_disk = {f"{d}/{p.name}" for d in ("scenes", "hidden") for p in (folder / d).glob("*.toml")}
    assert scenes == on_disk, "every scene file is a check, and every check's scene is a file"
    assert any(s.startswith("hidden/") for s in scenes) and any(s.startswith("scenes/") for s in scenes)


@pytest.mark.parametrize("name", LECTURE_ORDER)
def test_starter_holds_only_the_functions_to_write(name):
    """Short stubs: the named functions, each with a TODO, no #include, #define or #ifdef; the harness holds those,
    and each of its files fills a hook a shipped file marks (or replaces a file the lab ships)."""
    for f in xc.spec(name)["files"]:
        text = (xc.EXERCISES / name / "starter" / f["path"]).read_text(encoding="utf-8")
        assert len(text.splitlines()) <= MAX_STARTER_LINES
        defined = re.findall(r"^\w+ (\w+)\(", text, re.MULTILINE)
        assert defined == f["functions"]
        assert text.count("TODO") >= len(f["functions"])
        assert "#" not in text
    harness = sorted(p.name for p in (xc.EXERCISES / name / "harness").iterdir())
    marked = {h for p in SHADER_DIR.iterdir() for h in find_hooks(p.read_text(encoding="utf-8"), p.name)}
    fills = [h for h in harness if hook_name(h) in marked or (SHADER_DIR / h).is_file()]
    included = "".join((xc.EXERCISES / name / "harness" / h).read_text() for h in fills)
    assert fills and all(h in fills or f'#include "{h}"' in included for h in harness)
    includes = "".join((xc.EXERCISES / name / "harness" / h).read_text() for h in harness)
    for f in xc.spec(name)["files"]:
        assert f'#include "{f["path"]}"' in includes


MAX_SHARED_LINES = 4
"""A harness file may share at most this many consecutive code lines with a shipped shader file (a varying and
its `#ifdef TWO_SIDED` twin, as gouraud.vert declares them); more is a copy, which a fix to shaders/ would not
reach (the harnesses were copies of lighting.glsl: 70 to 120 lines in one run)."""
HARNESS_FILES = sorted([*xc.EXERCISES.glob("*/harness/*"), *(xc.ROOT / "tests/data/exercises").glob("*/harness/*")])


def code_lines(text: str) -> list[str]:
    """The lines that hold code, white space folded (blank and comment-only lines do not count)."""
    lines = (" ".join(line.split()) for line in text.splitlines())
    return [line for line in lines if line and not line.startswith("//")]


def longest_shared_run(a: list[str], b: list[str]) -> int:
    import difflib

    match = difflib.SequenceMatcher(None, a, b, autojunk=False).find_longest_match(0, len(a), 0, len(b))
    return match.size


@pytest.mark.parametrize("harness", HARNESS_FILES, ids=lambda p: f"{p.parts[-3]}/{p.name}")
def test_harness_holds_glue_not_a_copy_of_the_shipped_shaders(harness):
    """The model is written once, in shaders/: a harness fills its hooks with calls to the student's functions and
    copies no run of the shipped files (a copy would keep the old model when shaders/ is fixed)."""
    mine = code_lines(harness.read_text(encoding="utf-8"))
    for shipped in sorted(SHADER_DIR.iterdir()):
        run = longest_shared_run(mine, code_lines(shipped.read_text(encoding="utf-8")))
        assert run <= MAX_SHARED_LINES, f"{harness.name} repeats {run} lines of shaders/{shipped.name}"


def test_the_copy_check_sees_a_copy():
    """A harness that is shaders/lighting.glsl with one line changed (what the harnesses were) fails the check."""
    shipped = code_lines((SHADER_DIR / "lighting.glsl").read_text(encoding="utf-8"))
    copy = [line.replace("max(0.0, n_dot_l)", "diffuse_term(N, L)") for line in shipped]
    assert longest_shared_run(copy, shipped) > MAX_SHARED_LINES
    assert longest_shared_run(code_lines("#ifdef TWO_SIDED\n    vec3 c = v_color_back;\n#endif\n"), shipped) <= 1


# -- solutions, starters, variants -------------------------------------------------------------------------------


@pytest.mark.parametrize("name", LECTURE_ORDER)
def test_solution_matches_the_reference_in_every_check(name, rendered):
    result = rendered(name, "solution")
    failed = {f"{c.scene} {c.mode}": result.comparisons[c].failures() for c in xc.checks(name) if not result.passed(c)}
    assert not failed


@pytest.mark.parametrize("name", LECTURE_ORDER)
def test_starter_compiles_and_passes_no_check(name, rendered):
    result = rendered(name, "starter")
    solution = rendered(name, "solution")
    for c in xc.checks(name):
        assert not result.passed(c), f"{c.scene} {c.mode}"
        assert xc.pixels_apart(name, c, result.images[c], solution.images[c]) >= xc.DISTINCT_PIXELS


@pytest.mark.parametrize("name,variant", VARIANTS)
def test_correct_variant_matches_the_reference(name, variant, rendered):
    result = rendered(name, f"variant:{variant}")
    assert all(result.passed(c) for c in xc.checks(name)), {
        f"{c.scene} {c.mode}": result.comparisons[c].failures() for c in xc.checks(name) if not result.passed(c)}


def test_every_exercise_has_correct_variants():
    assert sorted({e for e, _ in VARIANTS}) == LECTURE_ORDER
    for name, variant in VARIANTS:
        assert {p.name for p in (xc.VARIANTS / name / variant).iterdir()} == set(xc.student_paths(name))


# -- the catalogue -----------------------------------------------------------------------------------------------


def test_catalogue_holds_every_required_id_once():
    ids = [m["id"] for m in xc.mistakes()]
    assert len(ids) == len(set(ids))
    assert set(REQUIRED_IDS) <= set(ids)
    for m in xc.mistakes():
        assert set(m) == {"id", "title", "hint", "edit"}, m["id"]
        assert re.fullmatch(r"[a-z0-9]+(-[a-z0-9]+)*", m["id"])
        assert "\n" not in m["hint"].strip() and len(m["hint"].split()) >= 25, f"{m['id']}: one paragraph"
        for e in m["edit"]:
            assert set(e) == {"exercise", "file", "find", "replace"} and e["exercise"] in LECTURE_ORDER


@pytest.mark.parametrize("name,mistake", MUTANTS)
def test_mistake_edits_apply_once_to_the_solution(name, mistake):
    """Each find occurs exactly once in the composed solution's file, before and after the other edits."""
    m = next(m for m in xc.mistakes() if m["id"] == mistake)
    solution = {**xc.harness_files(name), **xc.read_files(xc.EXERCISES / name / "solution", xc.student_paths(name))}
    for e in m["edit"]:
        if e["exercise"] == name:
            assert solution[e["file"]].count(e["find"]) == 1, e["find"]
    mutated = xc.mutant_files(name, m)
    assert mutated != solution


@pytest.mark.parametrize("name,mistake", MUTANTS)
def test_mutant_is_told_apart_from_the_solution_and_every_other_mutant(name, mistake, rendered):
    """The mutant fails `compare` somewhere; wherever it differs from the solution it also differs from each other
    mutant of the exercise (so a student who makes this mistake can be named by it and no other)."""
    mine = rendered(name, mistake)
    solution = rendered(name, "solution")
    differs = [c for c in xc.checks(name)
               if not mine.passed(c) and xc.pixels_apart(name, c, mine.images[c], solution.images[c]) >= xc.DISTINCT_PIXELS]
    assert differs, "the mistake changes no check's picture beyond the tolerance"
    for other in mutants_of(name):
        if other == mistake:
            continue
        theirs = rendered(name, other)
        for c in differs:
            apart = xc.pixels_apart(name, c, mine.images[c], theirs.images[c])
            assert apart >= xc.DISTINCT_PIXELS, f"{mistake} and {other} look alike in {c.scene} {c.mode}"


def test_every_exercise_has_a_mistake_and_pow_negative_base_is_tested_with_a_fractional_p():
    assert {e for e, _ in MUTANTS} == set(LECTURE_ORDER)
    with open(xc.EXERCISES / "02-phong-specular" / "scenes" / "highlight.toml", "rb") as f:
        p = tomllib.load(f)["objects"][0]["material"]["shininess"]
    assert p != int(p)


def test_flat_mode_gives_a_shader_folder_the_vertex_normals(tmp_path):
    """The vertex-normal mistake of exercise 06 reads in_normal in flat mode: on a cube whose vertex normals are its
    face normals (normals = "face") that mutant must match the reference, which it cannot with unbound normals."""
    from shading_lab.compare import compare_draw_list
    from shading_lab.draw_list import prepare
    from shading_lab.gpu.renderer import Renderer

    name = "06-flat-normal"
    mistake = next(m for m in xc.mistakes() if m["id"] == "vertex-normal-for-face")
    folder = xc.compose(name, xc.mutant_files(name, mistake), tmp_path / "shaders")
    scene = load_scene(xc.EXERCISES / name / "scenes" / "cube.toml").with_values({"objects[0].normals": "face"})
    with Renderer(backend="egl", shader_dir=folder) as renderer:
        assert compare_draw_list(renderer, prepare(scene, mode="flat", size=(160, 120))).passed


# -- through the grader (shading_lab.exercises) --------------------------------------------------------------------


def _grader():
    from shading_lab import exercises

    return exercises


@pytest.fixture(scope="module")
def graders():
    """graders(name) -> one shading_lab.exercises.Grader per exercise, so its reference and mutant images are
    made once for all the submissions graded here."""
    made = {}

    def get(name: str):
        ex = _grader()
        if name not in made:
            exercise = ex.load_exercise(xc.EXERCISES / name)
            made[name] = ex.Grader(exercise, ex.default_catalogue(exercise))
        return made[name]

    yield get
    for g in made.values():
        g.close()


@pytest.mark.slow
@pytest.mark.parametrize("name", LECTURE_ORDER)
def test_grader_gives_the_solution_full_marks_and_the_starter_none(name, graders):
    full = graders(name).grade(xc.EXERCISES / name / "solution")
    assert full.score == full.max_score > 0
    zero = graders(name).grade(xc.EXERCISES / name / "starter")
    assert zero.score == 0 and all(c.status == "fail" for c in zero.checks)


@pytest.mark.slow
@pytest.mark.parametrize("name,variant", VARIANTS)
def test_grader_gives_variants_full_marks(name, variant, graders):
    report = graders(name).grade(xc.VARIANTS / name / variant)
    assert report.score == report.max_score


@pytest.mark.slow
@pytest.mark.parametrize("name,mistake", MUTANTS)
def test_grader_names_each_planted_mistake_and_no_other(name, mistake, graders, tmp_path):
    m = next(m for m in xc.mistakes() if m["id"] == mistake)
    files = xc.mutant_files(name, m)
    for path in xc.student_paths(name):
        (tmp_path / path).write_text(files[path], encoding="utf-8")
    report = graders(name).grade(tmp_path)
    failed = [c for c in report.checks if c.status != "pass"]
    assert failed and report.score < report.max_score
    assert all(c.status == "fail" for c in failed)
    named = [set(c.diagnosis.mistakes) for c in failed]
    assert any(mistake in ids for ids in named), named
    assert all(ids <= {mistake} for ids in named), named


# -- Gradescope: setup.sh, run_autograder and make_zip.sh against a fake /autograder ------------------------------

GRADESCOPE = xc.EXERCISES / "gradescope"


def _fake_root(tmp_path, exercise: str | None = "01-ambient-diffuse"):
    """$AUTOGRADER_ROOT as Gradescope lays it out: source/ (the zip: here exercises/ and the `exercise` file),
    submission/, results/ made by run_autograder."""
    root = tmp_path / "autograder"
    (root / "source").mkdir(parents=True)
    (root / "source" / "exercises").symlink_to(xc.EXERCISES)
    if exercise is not None:
        (root / "source" / "exercise").write_text(exercise + "\n")
    (root / "submission").mkdir()
    return root


def _run(script: str, root, **env):
    import os
    import subprocess

    full = {**os.environ, "AUTOGRADER_ROOT": str(root), **env}
    return subprocess.run(["bash", str(GRADESCOPE / script)], check=False, capture_output=True, text=True, timeout=600, env=full)


def test_setup_sh_installs_mesa_python_and_this_repository(tmp_path):
    root = tmp_path / "autograder"
    (root / "source").mkdir(parents=True)
    plan = _run("setup.sh", root, SHADING_LAB_DRY_RUN="1")
    assert plan.returncode == 1 and "holds no pyproject.toml" in plan.stderr
    (root / "source" / "pyproject.toml").write_text((xc.ROOT / "pyproject.toml").read_text())
    plan = _run("setup.sh", root, SHADING_LAB_DRY_RUN="1")
    assert plan.returncode == 0, plan.stderr
    lines = plan.stdout.splitlines()
    apt = next(line for line in lines if "apt-get install" in line and "libegl1" in line)
    assert all(p in apt for p in ("libegl-mesa0", "libgl1-mesa-dri", "python3-venv"))
    assert any("libosmesa6" in line for line in lines)
    assert any(line.endswith(f"-m venv {root}/venv") for line in lines)
    assert lines[-1] == f"would run: {root}/venv/bin/python -m pip install -q {root}/source"
    skipped = _run("setup.sh", root, SHADING_LAB_DRY_RUN="1", SHADING_LAB_SKIP_APT="1")
    assert skipped.returncode == 0 and "apt-get" not in skipped.stdout
    # With an exercise named, the starter is graded once, into the cache run_autograder reads
    (root / "source" / "exercises").symlink_to(xc.EXERCISES)
    (root / "source" / "exercise").write_text("02-phong-specular\n")
    warm = _run("setup.sh", root, SHADING_LAB_DRY_RUN="1", SHADING_LAB_SKIP_APT="1").stdout.splitlines()
    ex = f"{root}/source/exercises/02-phong-specular"
    assert warm[-1] == (f"would run: env SHADING_LAB_CACHE={root}/cache {root}/venv/bin/shading-lab check {ex} "
                        f"{ex}/starter")


def test_run_autograder_without_an_exercise_writes_a_message_for_the_student(tmp_path):
    import json

    root = _fake_root(tmp_path, exercise=None)
    done = _run("run_autograder", root)
    assert done.returncode == 0
    results = json.loads((root / "results" / "results.json").read_text())
    assert results["score"] == 0 and "SHADING_LAB_EXERCISE" in results["output"]
    root2 = _fake_root(tmp_path / "b", exercise="99-nope")
    _run("run_autograder", root2)
    assert "'99-nope' is not a folder" in json.loads((root2 / "results" / "results.json").read_text())["output"]


def test_run_autograder_writes_the_output_when_the_grader_writes_nothing(tmp_path):
    import json

    root = _fake_root(tmp_path)
    done = _run("run_autograder", root, SHADING_LAB="false")
    assert done.returncode == 0
    assert "wrote no results (exit status 1)" in json.loads((root / "results" / "results.json").read_text())["output"]


def test_make_zip_puts_the_scripts_and_the_exercise_at_the_top(tmp_path):
    import subprocess
    import zipfile

    out = tmp_path / "ag.zip"
    done = subprocess.run(["bash", str(GRADESCOPE / "make_zip.sh"), "02-phong-specular", str(out)], check=False,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    with zipfile.ZipFile(out) as z:
        names = set(z.namelist())
        assert {"setup.sh", "run_autograder", "exercise", "pyproject.toml", "shaders/lighting.glsl",
                "exercises/02-phong-specular/exercise.toml"} <= names
        assert z.read("exercise").decode().strip() == "02-phong-specular"
        assert z.getinfo("run_autograder").external_attr >> 16 & 0o111
    bad = subprocess.run(["bash", str(GRADESCOPE / "make_zip.sh"), "nope"], check=False, capture_output=True, text=True)
    assert bad.returncode == 2 and "does not exist" in bad.stderr


@pytest.mark.slow
def test_run_autograder_reads_the_cache_setup_sh_fills(tmp_path):
    """Unless told otherwise, the grader run_autograder starts reads $AUTOGRADER_ROOT/cache, where setup.sh graded
    the starter (here the "grader" prints the variable)."""
    root = _fake_root(tmp_path)
    done = _run("run_autograder", root, SHADING_LAB="printenv SHADING_LAB_CACHE", SHADING_LAB_CACHE="")
    assert done.returncode == 0 and done.stdout.splitlines()[0] == f"{root}/cache", done.stdout


def test_run_autograder_grades_a_submission_into_results_json(tmp_path):
    """The real grader through run_autograder: the solution gets full marks, the starter 0, hidden checks are
    "after_published"."""
    import json
    import shutil
    import sys

    lab = f"{sys.executable} -m shading_lab.cli"
    name = "01-ambient-diffuse"
    for part, full in (("solution", True), ("starter", False)):
        root = _fake_root(tmp_path / part, exercise=name)
        for f in xc.student_paths(name):
            shutil.copy(xc.EXERCISES / name / part / f, root / "submission" / f)
        done = _run("run_autograder", root, SHADING_LAB=lab, PYTHONPATH=str(xc.ROOT))
        assert done.returncode == 0, done.stderr
        results = json.loads((root / "results" / "results.json").read_text())
        total = sum(t["max_score"] for t in results["tests"])
        assert total > 0 and results["score"] == (total if full else 0)
        hidden = [t for t in results["tests"] if t["visibility"] == "after_published"]
        assert len(hidden) == sum(len(c["modes"]) for c in xc.spec(name)["checks"] if c["scene"].startswith("hidden/"))
