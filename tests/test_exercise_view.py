"""`view --exercise` and `Viewer(exercise=...)`: the X key flips between the student's program and the solution.

The folders are checked against the exercise's own files (starter/ and solution/), the notebook's frames
against a headless render with a solution folder composed here, and the refusals through the CLI."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from shading_lab import render
from shading_lab.exercises import load_exercise
from shading_lab.exercises.compose import solution
from shading_lab.image import to_8bit
from shading_lab.scene import load_scene
from shading_lab.window.exercise_view import NO_EXERCISE, SOLUTION, STUDENT, ExerciseView, flip_shown
from shading_lab.window.keys import action_for_key

ROOT = Path(__file__).resolve().parents[1]
EXERCISE = ROOT / "exercises" / "01-ambient-diffuse"
SIZE = (80, 60)


def _files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()}


def test_x_is_the_flip_key():
    assert action_for_key()["X"] == "flip_solution"


def test_the_two_folders_differ_exactly_in_the_students_file_and_x_flips_the_drawn_folder():
    from shading_lab.gpu.renderer import Renderer
    from shading_lab.window.draw import Drawers
    from shading_lab.window.reloading import Reloader, Reporter
    from shading_lab.window.session import Session

    view = ExerciseView(EXERCISE)
    try:
        student, answer = _files(view.folders[STUDENT]), _files(view.folders[SOLUTION])
        assert student.keys() == answer.keys()
        assert [n for n in student if student[n] != answer[n]] == ["diffuse.glsl"]
        assert student["diffuse.glsl"] == (EXERCISE / "starter" / "diffuse.glsl").read_bytes()
        assert answer["diffuse.glsl"] == (EXERCISE / "solution" / "diffuse.glsl").read_bytes()

        scene = view.first_scene()
        session = Session(load_scene(scene))
        context = Renderer(backend="egl")  # the window's context: the reload path replaces renderers on it
        drawers = Drawers(Renderer(ctx=context.ctx, shader_dir=view.shader_dir), view.shader_dir)
        reloader = Reloader(session, drawers, scene, load_scene, Reporter(session), lambda: None)
        try:
            assert flip_shown(view, session, reloader.switch_shaders)
            assert drawers.shader_dir == view.folders[SOLUTION] == drawers.renderer.shader_dir
            assert "solution" in session.notices.live()[-1].text
            assert flip_shown(view, session, reloader.switch_shaders)
            assert drawers.shader_dir == view.folders[STUDENT] == drawers.renderer.shader_dir
            assert "student" in session.notices.live()[-1].text
            before = drawers.shader_dir
            assert not flip_shown(None, session, reloader.switch_shaders)
            assert drawers.shader_dir == before and session.notices.live()[-1].text == NO_EXERCISE
        finally:
            drawers.release()
            context.release()
    finally:
        root = view.folders[STUDENT].parent
        view.close()
    assert not root.exists()


def test_an_edit_of_the_submission_is_composed_again(tmp_path: Path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "diffuse.glsl").write_bytes((EXERCISE / "starter" / "diffuse.glsl").read_bytes())
    view = ExerciseView(EXERCISE, mine)
    try:
        assert not view.refresh()
        edited = (EXERCISE / "solution" / "diffuse.glsl").read_bytes()
        (mine / "diffuse.glsl").write_bytes(edited)
        assert view.refresh()
        assert (view.folders[STUDENT] / "diffuse.glsl").read_bytes() == edited
    finally:
        view.close()


def _headless(scene, shader_dir: Path) -> np.ndarray:
    return to_8bit(render(scene, size=SIZE, shader_dir=shader_dir), scene.render.gamma)


def test_x_in_the_notebook_changes_the_starters_picture_to_the_solutions(tmp_path: Path):
    from shading_lab.notebook import Viewer

    exercise = load_exercise(EXERCISE)
    answer = solution(exercise).write(tmp_path / "solution")
    viewer = Viewer(exercise=EXERCISE, size=SIZE)
    try:
        starter = viewer.get_frame().copy()
        shown = viewer.session.shown()
        expected = _headless(shown, answer)
        assert np.abs(starter.astype(int) - expected.astype(int)).max() > 16, "the starter draws the solution"
        viewer.press("x")
        flipped = viewer.get_frame()
        assert np.abs(flipped.astype(int) - expected.astype(int)).max() <= 2
        viewer.press("x")
        assert np.array_equal(viewer.get_frame(), starter)
    finally:
        viewer.close()


def _view(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "shading_lab.cli", "view", *args], capture_output=True, text=True,
                          timeout=120, env={**os.environ, "DISPLAY": ""}, cwd=ROOT)


VIEW_CASES = {
    "E75": (("--exercise", str(EXERCISE), "--shaders", "shaders"), "--exercise and --shaders cannot be combined"),
    "E76": (("scenes/teapot.toml", "--submission", "mine"), "--submission needs --exercise"),
    "E77": (("--exercise", str(EXERCISE), "--submission", "nowhere"), "--submission nowhere: is not a folder"),
}
VIEW_ROWS = {row: ["test_exercise_view::test_error_row"] for row in VIEW_CASES}
"""The rows of docs/errors.md this file runs (tests/test_cli_errors.py checks that every row is run)."""


@pytest.mark.parametrize("row", sorted(VIEW_CASES))
def test_error_row(row: str):
    args, expected = VIEW_CASES[row]
    done = _view(*args)
    assert done.returncode == 2, (done.returncode, done.stderr)
    assert "Traceback" not in done.stderr and expected in " ".join(done.stderr.split()), done.stderr


WINDOW_SCRIPT = """
import shutil, sys, time
from pathlib import Path
import numpy as np
from shading_lab.window.app import View
from shading_lab.window.exercise_view import ExerciseView

exercise, mine = Path(sys.argv[1]), Path(sys.argv[2])
view = ExerciseView(exercise, mine)
window = View(view.first_scene(), size=(80, 60), shader_dir=view.shader_dir, exercise=view, visible=False,
              panel=False)
def shot():
    window.draw()
    return window.read_screen((80, 60)).astype(int)
student = shot()
window.do("flip_solution")
answer = shot()
assert "solution's program" in window.title(), window.title()
assert np.abs(student - answer).max() > 16
window.do("flip_solution")
assert np.array_equal(shot(), student)
shutil.copy(exercise / "solution" / "diffuse.glsl", mine / "diffuse.glsl")
window.poll_files()
assert np.abs(shot() - answer).max() <= 2, "the edit did not show"
(mine / "diffuse.glsl").write_text("broken(\\n")
window.poll_files()
assert np.abs(shot() - answer).max() <= 2, "a compile error did not keep the last good program"
root = view.folders["student"].parent
window.close()
assert not root.exists()
print("ok")
"""


def test_the_window_flips_and_shows_an_edit_of_the_submission(xdisplay, tmp_path: Path):
    """The real window (under the module's Xvfb): X flips, and saving the student's file shows the edit."""
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "diffuse.glsl").write_bytes((EXERCISE / "starter" / "diffuse.glsl").read_bytes())
    done = subprocess.run([sys.executable, "-c", WINDOW_SCRIPT, str(EXERCISE), str(mine)], capture_output=True,
                          text=True, timeout=120, env={**os.environ, "DISPLAY": xdisplay}, cwd=ROOT)
    assert done.returncode == 0 and done.stdout.strip().endswith("ok"), done.stderr
    assert f"{mine / 'diffuse.glsl'}:1" in done.stderr and "shading-lab-exercise-" not in done.stderr, done.stderr


def test_the_viewer_refuses_an_exercise_with_its_own_shader_folder():
    from shading_lab.errors import LabError
    from shading_lab.notebook import Viewer

    with pytest.raises(LabError, match="shader_dir"):
        Viewer(exercise=EXERCISE, shader_dir=ROOT / "shaders-copy", size=SIZE)
    with pytest.raises(LabError, match="exercise=EXERCISE_DIR"):
        Viewer(ROOT / "scenes" / "teapot.toml", submission="mine", size=SIZE)
