"""The newer commands and APIs under hostile input: no lost edits, no NaN crash, no file replaced or
made before a refusal, budgets that hold, sweeps that draw what they label, `--set` and API arguments checked.

The property tests (hypothesis) cover each class:
pixel values through every writer, `--set` paths and values, `grid` sweeps and `Viewer.handle_event` dicts.
"""

from __future__ import annotations

import errno
import io
import math
import os
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from PIL import Image

from shading_lab import nonfinite
from shading_lab.cli import main
from shading_lab.errors import LabError
from shading_lab.scene import load_scene

ROOT = Path(__file__).resolve().parent.parent

HOSTILE_ROWS = {
    "I60": ("test_hostile_commands::test_ctrl_s_into_a_read_only_folder_saves_in_the_current_folder_and_says_so",
            "test_hostile_commands::test_ctrl_s_with_a_scene_name_of_245_characters_writes_a_file_that_loads",
            "test_hostile_commands::test_a_screenshot_that_cannot_be_written_goes_to_the_next_folder",
            "test_hostile_commands::test_a_full_disk_while_writing_the_scene_falls_back_and_leaves_no_claim"),
    "I61": ("test_hostile_commands::test_a_save_that_would_not_load_is_not_written",
            "test_hostile_commands::test_a_state_the_toml_writer_refuses_is_a_message_not_a_crash",
            "test_hostile_commands::test_every_saved_scene_loads"),
    "I62": ("test_hostile_commands::test_render_with_a_nan_shader_draws_magenta_and_warns",
            "test_hostile_commands::test_every_writer_survives_a_nan_shader"),
    "I63": ("test_hostile_commands::test_render_with_a_nan_shader_draws_magenta_and_warns",),
    "I64": ("test_hostile_commands::test_compare_reports_nan_pixels_as_a_finding",),
    "I65": ("test_hostile_commands::test_the_default_gallery_is_not_the_committed_one",),
    "I66": ("test_hostile_commands::test_a_gallery_refused_halfway_replaces_none_of_the_pictures",),
    "I67": ("test_hostile_commands::test_a_sweep_that_would_be_labelled_but_not_drawn_is_refused",
            "test_hostile_commands::test_two_sweeps_are_refused_exactly_when_their_keys_overlap"),
    "I68": ("test_hostile_commands::test_a_sweep_that_would_be_labelled_but_not_drawn_is_refused",
            "test_hostile_commands::test_the_grid_api_refuses_the_same_sweeps"),
    "I69": ("test_hostile_commands::test_a_key_path_of_12000_parts_is_refused_at_once",),
    "I70": ("test_hostile_commands::test_switching_a_primitive_or_a_light_type_carries_only_the_new_types_keys",),
    "I71": ("test_hostile_commands::test_the_api_checks_its_arguments",),
    "I72": ("test_hostile_commands::test_a_resize_over_the_memory_budget_is_refused_in_the_widget",
            "test_hostile_commands::test_a_viewer_larger_than_the_budget_is_refused_when_made"),
    "I73": ("test_hostile_commands::test_a_bad_event_is_dropped_and_counted",
            "test_hostile_commands::test_a_wheel_of_1e9_is_clamped_to_ten_notches"),
    "I74": ("test_hostile_commands::test_a_gif_frame_longer_than_655_seconds_is_refused_before_drawing",),
    "I75": ("test_hostile_commands::test_an_error_scale_of_1e_300_and_a_scene_without_objects",),
    "I76": ("test_hostile_commands::test_a_shader_file_over_1_mib_is_refused_unread",),
    "I77": ("test_hostile_commands::test_a_damaged_binary_stl_says_what_is_wrong",),
    "I78": ("test_hostile_commands::test_ctrl_c_while_the_entry_point_imports_is_one_line",),
}
"""The rows of docs/errors.md these tests run, as `HOSTILE_ROWS` in test_hostile_limits.py."""
SCENE = ROOT / "scenes" / "default.toml"
SMALL = "32x24"
PROPERTY = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


def nan_shaders(folder: Path) -> Path:
    """A copy of shaders/ whose Phong fragment shader adds 0/0 to every pixel (what student code does)."""
    shutil.copytree(ROOT / "shaders", folder)
    frag = folder / "phong.frag"
    text = frag.read_text()
    old = "frag_color = vec4(shade(v_eye, N, safe_normalize(-v_eye)), 1.0);"
    assert old in text
    frag.write_text(text.replace(old, "frag_color = vec4(shade(v_eye, N, safe_normalize(-v_eye)) + vec3(0.0 / 0.0), "
                                      "1.0);"))
    return folder


# --- 1. Ctrl+S and P never end the window ------------------------------------------------------------------------

class FakeView:
    """What saving reads of the window, without a window: the session, the scene path, a frame."""

    def __init__(self, scene_path: Path, out_dir: Path):
        from shading_lab.window.session import Session

        self.scene_path, self.out_dir, self.triangles, self._fps = scene_path, out_dir, 0, 0.0
        self.echoed: list[tuple[str, str, str]] = []
        self.session = Session(load_scene(scene_path))

    @property
    def session(self):
        return self._session

    @session.setter
    def session(self, session) -> None:
        """The session's notices are recorded as the window's terminal gets them (kind, screen line, printed)."""
        self._session = session
        session.notices.echo = lambda n, detail: self.echoed.append((n.kind, n.text, detail or n.text))

    @property
    def notice(self) -> str:
        """What the terminal got for the last notice."""
        return self.echoed[-1][2] if self.echoed else ""

    def framebuffer_size(self) -> tuple[int, int]:
        return (32, 24)

    def read_screen(self, size: tuple[int, int]) -> np.ndarray:
        return np.full((size[1], size[0], 3), 77, np.uint8)


class SavingView(FakeView):
    """`FakeView` with the window's `Saver` (Ctrl+S at the frame's size, P of the frame), made from the session it
    holds when a key is pressed."""

    def _saver(self):
        from shading_lab.window.reloading import Reporter
        from shading_lab.window.saving import Saver

        return Saver(self.session, self.scene_path, self.out_dir, Reporter(self.session), lambda: ["view", "0 fps"])

    def save_scene(self) -> None:
        self._saver().save_scene(self.framebuffer_size())

    def _save_screenshot(self, size: tuple[int, int]) -> None:
        self._saver().save_screenshot(self.read_screen(size))


def _view(scene_path: Path, out_dir: Path):
    return SavingView(scene_path, out_dir)


def _refuse_writes_in(monkeypatch, *folders: Path, code: int = errno.EROFS) -> None:
    """Make exclusive creates in `folders` fail as on a read-only file system (the tests may run as root)."""
    import shading_lab.window.screenshot as screenshot

    real = os.open
    blocked = [str(f.resolve()) for f in folders]

    def fake(path, flags, *args, **kwargs):
        if flags & os.O_CREAT and str(Path(path).resolve().parent) in blocked:
            raise OSError(code, os.strerror(code), str(path))
        return real(path, flags, *args, **kwargs)

    monkeypatch.setattr(screenshot.os, "open", fake)


@pytest.fixture
def places(tmp_path: Path, monkeypatch):
    scene_dir, cwd, data = tmp_path / "scenes", tmp_path / "cwd", tmp_path / "data"
    scene_dir.mkdir()
    cwd.mkdir()
    shutil.copy(SCENE, scene_dir / "demo.toml")
    monkeypatch.chdir(cwd)
    monkeypatch.setenv("XDG_DATA_HOME", str(data))
    return scene_dir, cwd, data / "shading-lab"


def test_ctrl_s_into_a_read_only_folder_saves_in_the_current_folder_and_says_so(places, monkeypatch, capsys):
    """Cause 1: the edit is kept (saved in the current folder), the window is told why, nothing raises."""
    scene_dir, cwd, data = places
    _refuse_writes_in(monkeypatch, scene_dir)
    view = _view(scene_dir / "demo.toml", cwd)
    view.session.set_value("objects[0].material.shininess", 7.0)
    view.save_scene()
    saved = sorted(cwd.glob("demo-edited-*.toml"))
    assert len(saved) == 1 and load_scene(saved[0]).objects[0].material.shininess == 7.0
    assert str(saved[0]) in view.notice and str(scene_dir) in view.notice and "Read-only" in view.notice
    kind, line, _ = view.echoed[-1]
    assert kind == "refused" and line == f"saved {saved[0]} instead: {scene_dir} cannot take it"
    _refuse_writes_in(monkeypatch, scene_dir, cwd)
    view.save_scene()
    assert len(list(data.glob("demo-edited-*.toml"))) == 1 and str(data) in view.notice
    _refuse_writes_in(monkeypatch, scene_dir, cwd, data)
    view.save_scene()
    assert "was not saved" in view.notice and "stays open" in view.notice
    assert not list(scene_dir.glob("*-edited-*"))


def test_ctrl_s_with_a_scene_name_of_245_characters_writes_a_file_that_loads(places):
    """Cause 1: NAME-edited-N.toml longer than a file name may be: NAME is shortened, the file still loads."""
    scene_dir, cwd, _ = places
    long = scene_dir / ("s" * 240 + ".toml")
    shutil.copy(SCENE, long)
    view = _view(long, cwd)
    view.save_scene()
    view.save_scene()
    saved = sorted(scene_dir.glob("s*-edited-*.toml"))
    assert len(saved) == 2 and all(len(os.fsencode(p.name)) <= 255 for p in saved)
    assert [load_scene(p).render.size for p in saved] == [(32, 24)] * 2


@pytest.mark.parametrize("code", [errno.EROFS, errno.ENOSPC, errno.ENAMETOOLONG])
def test_a_screenshot_that_cannot_be_written_goes_to_the_next_folder(places, monkeypatch, code):
    """Cause 1, P: a read-only folder, a full disk, a name too long; the frame lands in the current folder."""
    scene_dir, cwd, _ = places
    shots = scene_dir / "shots"
    shots.mkdir()
    _refuse_writes_in(monkeypatch, shots, code=code)
    view = _view(scene_dir / "demo.toml", shots)
    view._save_screenshot((32, 24))
    written = list(cwd.glob("shading-lab-*.png"))
    assert len(written) == 1 and np.asarray(Image.open(written[0]))[0, 0].tolist() == [77, 77, 77]
    assert os.strerror(code) in view.notice and str(written[0]) in view.notice


def test_a_full_disk_while_writing_the_scene_falls_back_and_leaves_no_claim(places, monkeypatch):
    """Cause 1: the write itself fails (ENOSPC at fsync); the claimed name is removed, the next folder used."""
    import shading_lab.atomic_io as atomic_io

    scene_dir, cwd, _ = places
    real, calls = os.fsync, []

    def full(fd):
        calls.append(fd)
        if len(calls) == 1:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(fd)

    monkeypatch.setattr(atomic_io.os, "fsync", full)
    view = _view(scene_dir / "demo.toml", cwd)
    view.save_scene()
    assert not list(scene_dir.glob("demo-edited-*")) and not list(scene_dir.glob(".*tmp"))
    assert len(list(cwd.glob("demo-edited-*.toml"))) == 1 and "No space left" in view.notice


# --- 2. NaN and Inf: one rule, every writer ----------------------------------------------------------------------

PIXEL = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=32), st.sampled_from([0.0, 1.0, -0.0]))
IMAGES = hnp.arrays(np.float32, hnp.array_shapes(min_dims=3, max_dims=3, min_side=1, max_side=6).map(
    lambda s: (s[0], s[1], 3)), elements=PIXEL)


@PROPERTY
@given(IMAGES, st.sampled_from([None, 2.2, 1.0]))
def test_every_pixel_value_reaches_every_writer_and_non_finite_ones_are_magenta(tmp_path, radiance, gamma):
    """Cause 2 (property): any float32 values, NaN and Inf included, go through to_8bit, the PNG writer, the NPY
    writer, the labelled sheet and the notebook's PNG without an error; a pixel with a non-finite channel is
    exactly nonfinite.MARK, every other pixel is round(clamp(R)^(1/gamma)·255), and the count is right."""
    from shading_lab.display import Radiance
    from shading_lab.image import labelled_row, save_npy, save_png, to_8bit

    bad = ~np.isfinite(radiance).all(axis=-1)
    with np.errstate(all="ignore"):
        rgb8 = to_8bit(radiance, gamma)
    assert (rgb8[bad] == nonfinite.MARK).all()
    with np.errstate(all="ignore"):
        x = np.clip(radiance[~bad], 0, 1)
        x = x if gamma is None else x ** (1.0 / gamma)
    assert np.array_equal(rgb8[~bad], np.round(x * 255).astype(np.uint8))
    assert nonfinite.count(radiance) == int(bad.sum())
    assert (nonfinite.finding(radiance) is None) == (not bad.any())
    png = save_png(tmp_path / "x.png", rgb8)
    assert np.array_equal(np.asarray(Image.open(png)), rgb8)
    npy = save_npy(tmp_path / "x.npy", radiance)
    assert np.array_equal(np.load(npy), radiance, equal_nan=True)
    labelled_row([rgb8, rgb8], ["a", "b"])
    with np.errstate(all="ignore"):
        shown = np.asarray(Image.open(io.BytesIO(Radiance(radiance, gamma)._repr_png_())))
    assert np.array_equal(shown, rgb8)


def test_notebook_division_by_a_render_shows_a_picture(egl_renderer):
    """Cause 2: x = render(s); x /= render(s) gives 0/0 off the surface; the notebook still shows the PNG."""
    from shading_lab.display import Radiance

    scene = load_scene(SCENE).with_render(size=(16, 12), background=(0.0, 0.0, 0.0))
    x = Radiance(egl_renderer.render(scene), None)
    with np.errstate(all="ignore"):
        x /= Radiance(egl_renderer.render(scene), None)
    assert not np.isfinite(x).all()
    shown = np.asarray(Image.open(io.BytesIO(x._repr_png_())))
    assert (shown[~np.isfinite(np.asarray(x)).all(axis=-1)] == nonfinite.MARK).all()


@pytest.fixture(scope="module")
def nan_dir(tmp_path_factory) -> Path:
    return nan_shaders(tmp_path_factory.mktemp("nan") / "shaders")


def test_render_with_a_nan_shader_draws_magenta_and_warns(nan_dir, tmp_path, capsys):
    """Cause 2: render -o x.png marks the NaN pixels and says how many; -o x.npy keeps them and says so."""
    png, npy = tmp_path / "x.png", tmp_path / "x.npy"
    nan = ["--mode", "phong", "--size", SMALL, "--shaders", str(nan_dir)]
    assert main(["render", str(SCENE), *nan, "-o", str(png)]) == 0
    err = capsys.readouterr().err
    assert "are NaN or Inf (drawn magenta)" in err and "edited shader" in err
    assert (np.asarray(Image.open(png)) == nonfinite.MARK).all(axis=-1).any()
    assert main(["render", str(SCENE), *nan, "-o", str(npy)]) == 0
    err = capsys.readouterr().err
    assert f"are NaN in the phong image (kept as they are in {npy}" in err
    assert np.isnan(np.load(npy)).any()


def test_compare_reports_nan_pixels_as_a_finding(nan_dir, tmp_path, capsys):
    """Cause 2: compare --shaders with a NaN shader is a failed comparison that names the NaN pixels."""
    code = main(["compare", str(SCENE), "--mode", "phong", "--size", SMALL, "--shaders", str(nan_dir),
                 "--out", str(tmp_path / "c")])
    out = capsys.readouterr().out
    assert code == 1 and "pixels are NaN in the GPU image (drawn magenta; the first at x" in out
    assert (np.asarray(Image.open(tmp_path / "c" / "phong" / "gpu.png")) == nonfinite.MARK).all(axis=-1).any()


@pytest.mark.parametrize("command", [
    ["profile", "--row", "12", "-o", "p.png"], ["grid", "--vary", "objects[0].material.shininess=5,50", "-o", "g.png"],
    ["grid", "--vary", "objects[0].material.shininess=5,50", "-o", "g.npy"],
    ["turntable", "--frames", "2", "-o", "t.png"], ["render", "--error", "reference", "-o", "e.png"]])
def test_every_writer_survives_a_nan_shader(nan_dir, tmp_path, capsys, command):
    """Cause 2: profile, grid (PNG and NPY), turntable and the error view write their files and warn."""
    name, rest = command[0], command[1:]
    rest = [str(tmp_path / a) if "." in a and not a[0].isdigit() and "=" not in a else a for a in rest]
    assert main([name, str(SCENE), "--mode", "phong", "--size", SMALL, "--shaders", str(nan_dir), *rest]) == 0
    assert "NaN" in capsys.readouterr().err


def test_the_lab_s_own_shaders_give_no_nan_warning(tmp_path, capsys):
    assert main(["render", str(SCENE), "--mode", "all", "--size", SMALL, "-o", str(tmp_path / "x.npy")]) == 0
    assert "NaN" not in capsys.readouterr().err


# --- 3. nothing replaced or made before a refusal ----------------------------------------------------------------

def test_a_gallery_refused_halfway_replaces_none_of_the_pictures(tmp_path, monkeypatch):
    """Cause 3: the third figure fails; every picture already in OUTDIR stays as it was, no staging is left."""
    import shading_lab.commands.gallery as gallery
    from shading_lab.figures.gallery import figures

    names = [f.name for f in figures()][:4]
    for name in names:
        (tmp_path / f"{name}.png").write_bytes(b"committed " + name.encode())
    real, calls = gallery._run_one, []

    def third_fails(argv, shaders=None):
        calls.append(argv)
        if len(calls) == 3:
            raise LabError("planted refusal")
        real(argv, shaders)

    monkeypatch.setattr(gallery, "_run_one", third_fails)
    assert main(["gallery", str(tmp_path), "--only", ",".join(names), "--size", "16x12"]) == 2
    assert len(calls) == 3
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(f"{n}.png" for n in names)
    assert all((tmp_path / f"{n}.png").read_bytes() == b"committed " + n.encode() for n in names)


def test_the_default_gallery_is_not_the_committed_one(tmp_path, monkeypatch, capsys):
    """Cause 3: without OUTDIR the gallery goes to gallery-out/; --docs with --size is refused."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "docs" / "gallery").mkdir(parents=True)
    assert main(["gallery", "--only", "dark-side", "--size", "16x12"]) == 0
    assert (tmp_path / "gallery-out" / "dark-side.png").is_file()
    assert not list((tmp_path / "docs" / "gallery").iterdir())
    assert main(["gallery", "--docs", "--size", "16x12", "--only", "dark-side"]) == 2
    assert "--docs redraws the committed pictures" in capsys.readouterr().err
    assert not list((tmp_path / "docs" / "gallery").iterdir())


def test_profile_leaves_its_csv_when_the_plot_fails(tmp_path, monkeypatch):
    """Cause 3: the plot is drawn before the CSV is written, so a failing plot replaces nothing."""
    import shading_lab.figures.profile as profile

    csv = tmp_path / "p.csv"
    csv.write_text("mine\n")

    def fails(*args, **kwargs):
        raise LabError("planted plot failure")

    monkeypatch.setattr(profile, "profile_png", fails)
    assert main(["profile", str(SCENE), "--row", "3", "--size", SMALL, "-o", str(tmp_path / "p.png")]) == 2
    assert csv.read_text() == "mine\n" and not (tmp_path / "p.png").exists()


@pytest.mark.parametrize("case", ["no shaders", "missing mesh"])
def test_compare_refused_makes_no_output_folder(tmp_path, monkeypatch, case):
    """Cause 3: `compare --shaders nosuch` and a scene whose mesh is missing leave no compare-out/SCENE/."""
    monkeypatch.chdir(tmp_path)
    if case == "no shaders":
        argv = [str(SCENE), "--shaders", "nosuch"]
    else:
        (tmp_path / "bad.toml").write_text('[[objects]]\nmesh = "nope.obj"\n')
        argv = ["bad.toml"]
    assert main(["compare", *argv, "--size", "16x12"]) == 2
    assert not (tmp_path / "compare-out").exists()


# --- 5 and 11. the notebook Viewer: budget on resize, every event checked at the boundary ---------------------------

@pytest.fixture
def viewer():
    pytest.importorskip("jupyter_rfb")
    from shading_lab.notebook.viewer import Viewer

    v = Viewer(SCENE, size=(48, 36))
    yield v
    v.close()


def test_a_resize_over_the_memory_budget_is_refused_in_the_widget(viewer, monkeypatch):
    """Cause 5: a resize to 12,000 x 12,000 under a 64 MiB limit keeps the old size and says why in the widget."""
    monkeypatch.setenv("SHADING_LAB_MEMORY_LIMIT", "64M")
    viewer.handle_event({"type": "resize", "width": 12000, "height": 12000, "pwidth": 12000, "pheight": 12000})
    assert viewer.size == (48, 36)
    assert "the notebook viewer at 12000x12000 would need about" in viewer.controls.message.value
    assert "keeps 48x36" in viewer.controls.message.value
    assert viewer.get_frame().shape == (36, 48, 3)
    viewer.handle_event({"type": "resize", "width": 64, "height": 48})
    assert viewer.size == (64, 48) and viewer.get_frame().shape == (48, 64, 3)


def test_a_viewer_larger_than_the_budget_is_refused_when_made(monkeypatch):
    pytest.importorskip("jupyter_rfb")
    from shading_lab.errors import BudgetError
    from shading_lab.notebook.viewer import Viewer

    monkeypatch.setenv("SHADING_LAB_MEMORY_LIMIT", "64M")
    with pytest.raises(BudgetError, match="the notebook viewer at 8000x8000"):
        Viewer(SCENE, size=(8000, 8000))


BAD_EVENTS = [
    {"type": "resize"}, {"type": "resize", "width": "wide", "height": 10}, {"type": "resize", "width": 10,
                                                                          "height": math.nan},
    {"type": "resize", "width": 0, "height": 10}, {"type": "resize", "width": 1e30, "height": 10},
    {"type": "key_down", "key": None}, {"type": "key_down"}, {"type": "pointer_down", "x": math.nan, "y": 1,
                                                              "button": 1},
    {"type": "pointer_move", "x": math.inf, "y": 0}, {"type": "wheel", "dy": "up"}, {"type": "nothing"}, "resize",
    None, {"type": "pointer_down", "x": 1, "y": 1, "button": 1, "modifiers": 5},
]


@pytest.mark.parametrize("event", BAD_EVENTS, ids=range(len(BAD_EVENTS)))
def test_a_bad_event_is_dropped_and_counted(viewer, event):
    """Cause 11: each bad field drops the event (counted, with its reason) and the widget keeps working."""
    camera = viewer.session.camera
    viewer.handle_event(event)
    assert viewer.dropped_events == 1 and viewer.last_dropped.startswith("a browser event was dropped: ")
    assert viewer.session.camera == camera and viewer.size == (48, 36)
    viewer.handle_event({"type": "pointer_down", "x": 10, "y": 10, "button": 1, "modifiers": ()})
    viewer.handle_event({"type": "pointer_move", "x": 30, "y": 20, "button": 1, "modifiers": ()})
    assert viewer.session.camera != camera and viewer.get_frame().shape == (36, 48, 3)


def test_a_wheel_of_1e9_is_clamped_to_ten_notches(viewer):
    """Cause 11: dy = 1e9 no longer overflows the zoom's power; it moves as ten notches do."""
    from shading_lab.window import camera as moves

    expected = moves.zoom(viewer.session.camera, -10)
    viewer.handle_event({"type": "wheel", "x": 1, "y": 1, "dy": 1e9, "modifiers": ()})
    assert viewer.session.camera == expected and viewer.dropped_events == 0


FIELD = st.one_of(st.none(), st.booleans(), st.integers(-10**20, 10**20), st.floats(allow_nan=True),
                  st.text(max_size=4), st.lists(st.text(max_size=3), max_size=2))
EVENT = st.fixed_dictionaries({"type": st.sampled_from(["resize", "pointer_down", "pointer_move", "pointer_up",
                                                        "wheel", "key_down", "other"])},
                              optional={k: FIELD for k in ("x", "y", "dx", "dy", "width", "height", "pwidth",
                                                           "pheight", "button", "key", "modifiers")})


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(EVENT, min_size=1, max_size=6))
def test_no_event_dict_breaks_the_viewer(viewer, events):
    """Cause 11 (property): any sequence of event dicts leaves a finite camera, a size within the limits and a
    widget that still draws; each event is either used or counted as dropped."""
    before = viewer.dropped_events
    for event in events:
        viewer.handle_event(event)
    camera = viewer.session.camera
    assert all(math.isfinite(v) for v in (*camera.position, *camera.target))
    assert viewer.dropped_events - before <= len(events)
    w, h = viewer.size
    assert 1 <= w <= 16384 and 1 <= h <= 16384 and math.isfinite(viewer._css_height)
    viewer.handle_event({"type": "resize", "width": 48, "height": 36})
    viewer.session.reset_camera()
    assert viewer.get_frame().shape == (36, 48, 3)


# --- 6. sweeps draw what they label ------------------------------------------------------------------------------

def _grid_cli(tmp_path, *args: str) -> int:
    return main(["grid", str(SCENE), "--size", "16x12", *args, "-o", str(tmp_path / "g.png")])


@pytest.mark.parametrize("args, expect", [
    (["--vary", "objects[0].material.shininess=1,2", "--vary", "objects[00].material.shininess=3,4"],
     "name the same key, objects[0].material.shininess"),
    (["--vary", "objects[0].material={shininess=1},{shininess=2}", "--vary", "objects[0].material.shininess=3,4"],
     "overlap (one key holds the other)"),
    (["--vary", "render.mode=flat,phong", "--mode", "gouraud"], "but --mode sets render.mode for every panel"),
    (["--vary", "render.specular=phong,blinn", "--specular", "blinn"], "but --specular sets render.specular"),
    (["--vary", "render=[], []", "--mode", "phong"], "but --mode sets render.mode"),
])
def test_a_sweep_that_would_be_labelled_but_not_drawn_is_refused(tmp_path, capsys, args, expect):
    """Cause 6: key paths compared as the loader spells them; a sweep an option overrides is refused."""
    assert _grid_cli(tmp_path, *args) == 2
    assert expect in " ".join(capsys.readouterr().err.split())
    assert not (tmp_path / "g.png").exists()


def test_the_grid_api_refuses_the_same_sweeps():
    import shading_lab

    with pytest.raises(LabError, match=r"grid\(mode='gouraud'\) sets render.mode"):
        shading_lab.grid(SCENE, {"render.mode": ["flat", "phong"]}, mode="gouraud", size=(16, 12))
    with pytest.raises(LabError, match="name the same key"):
        shading_lab.grid(SCENE, {"lights[0].color": [[1, 1, 1]], "lights[000].color": [[1, 0, 0]]}, size=(16, 12))


PATH_PART = st.one_of(st.sampled_from(["objects", "lights", "material", "shininess", "render", "mode", "kd"]),
                      st.integers(0, 3).map(lambda i: f"[{'0' * (i % 2)}{i}]"))


@PROPERTY
@given(st.lists(PATH_PART, min_size=1, max_size=5), st.lists(PATH_PART, min_size=1, max_size=5))
def test_two_sweeps_are_refused_exactly_when_their_keys_overlap(a, b):
    """Cause 6 (property): for any two key paths, build_grid refuses them as one axis pair exactly when the
    loader's spellings are equal or one holds the other; otherwise the loader alone decides."""
    from shading_lab.errors import SceneError
    from shading_lab.figures.grid import Sweep, build_grid
    from shading_lab.scene.edit import parse_path, show_path

    def spelt(parts):
        return "".join(p if p.startswith("[") else ("." + p if i else p) for i, p in enumerate(parts))

    pa, pb = spelt(a), spelt(b)
    try:
        na, nb = show_path(parse_path(pa, "x")), show_path(parse_path(pb, "x"))
    except SceneError:
        return
    overlap = na == nb or nb.startswith((na + ".", na + "[")) or na.startswith((nb + ".", nb + "["))
    scene = load_scene(SCENE)
    try:
        build_grid(scene, [Sweep(pa, (1,), ("1",)), Sweep(pb, (2,), ("2",))], [None])
    except SceneError:
        assert not overlap, "an overlapping pair reached the loader"
    except LabError as exc:
        assert overlap == ("same key" in str(exc) or "overlap" in str(exc)), str(exc)
    else:
        assert not overlap


SWEEP_VALUE = st.one_of(st.integers(-10**20, 10**20), st.floats(allow_nan=True), st.text(max_size=8), st.none(),
                        st.lists(st.floats(-2, 2), max_size=4), st.just(np.float32(3)), st.just(np.arange(3)))


@PROPERTY
@given(st.sampled_from(["objects[0].material.shininess", "render.mode", "lights[0].color", "camera.fov_y",
                        "objects[00].material.kd", "render.terms", "nosuch.key"]),
       st.one_of(st.lists(SWEEP_VALUE, max_size=4), SWEEP_VALUE, st.dictionaries(st.text(max_size=3), SWEEP_VALUE)))
def test_any_sweep_from_python_builds_or_is_refused_in_words(path, values):
    """Cause 6 and 10 (property): whatever a notebook passes as a sweep, the grid's cells are built (each cell's
    label has its value; a swept mode is the mode drawn) or a LabError says why; no TypeError, no JSON error."""
    from shading_lab.figures.grid import api_sweeps, build_grid

    try:
        grid = build_grid(load_scene(SCENE), api_sweeps({path: values}), [None])
    except LabError as exc:
        assert str(exc)
        return
    assert len(grid.cells[0]) == len(grid.columns.values) == len(grid.columns.texts)
    if path == "render.mode":
        assert [c.scene.render.mode for c in grid.cells[0]] == list(grid.columns.values)


# --- 7-10. --set and the API ---------------------------------------------------------------------------------------

def test_switching_a_primitive_or_a_light_type_carries_only_the_new_types_keys():
    """Cause 7: primitive=cube on an icosphere, type=point on a directional light; a refusal names what was written."""
    from shading_lab.commands.common import apply_sets
    from shading_lab.errors import SceneError

    scene = load_scene(SCENE)
    assert scene.objects[0].primitive == "icosphere" and scene.lights[0].type == "directional"
    cube = apply_sets(scene, ["objects[0].primitive=cube"])
    assert cube.objects[0].primitive == "cube" and dict(cube.objects[0].params) == {"size": 2.0}
    torus = apply_sets(scene, ["objects[0].primitive=torus", "objects[0].major_segments=12"])
    assert dict(torus.objects[0].params)["major_segments"] == 12
    assert apply_sets(scene, ["lights[0].type=spot"]).lights[0].type == "spot"
    assert cube.objects[0].material == scene.objects[0].material
    with pytest.raises(SceneError, match=r"key 'objects\[0\]\.radius' = 2 is not a key of an object with primitive"):
        apply_sets(scene, ["objects[0].primitive=cube", "objects[0].radius=2"])
    with pytest.raises(SceneError, match=r"--set objects\[0\]\.primitive=cub.*did you mean 'cube'"):
        apply_sets(scene, ["objects[0].primitive=cub"])


def test_a_bare_word_over_100_characters_is_a_string():
    """Cause 8: a long mesh path without quotes is read as the quoted one is (the string cap: 4096)."""
    from shading_lab.commands.common import parse_set
    from shading_lab.errors import SceneError

    word = "meshes/" + "m" * 150 + ".obj"
    assert parse_set(f"objects[0].mesh={word}") == parse_set(f"objects[0].mesh='{word}'") == ("objects[0].mesh", word)
    with pytest.raises(SceneError, match="MAX_STRING_CHARS"):
        parse_set("objects[0].mesh=" + "m" * 5000)
    with pytest.raises(SceneError, match="MAX_VALUE_CHARS"):
        parse_set("objects[0].material.shininess=" + "7" * 200)


def test_a_key_path_of_12000_parts_is_refused_at_once():
    """Cause 9: the file's cap of 16 parts, by a count; the message is short."""
    import time

    from shading_lab.commands.common import apply_sets
    from shading_lab.errors import SceneError

    scene = load_scene(SCENE)
    start = time.perf_counter()
    with pytest.raises(SceneError, match="has 12,000 parts.*at most 16 were expected") as info:
        apply_sets(scene, [".".join(["a"] * 12000) + "=1"])
    assert time.perf_counter() - start < 1.0 and len(str(info.value)) < 600
    apply_sets(scene, ["objects[0].material.shininess=3"])
    with pytest.raises(SceneError, match="has 17 parts"):
        apply_sets(scene, [".".join(["a"] * 17) + "=1"])


SET_VALUE = st.one_of(st.integers(), st.floats(allow_nan=True), st.text(max_size=30), st.booleans(),
                      st.text(alphabet="abcxyz/._-", min_size=90, max_size=200))
SET_PATH = st.lists(PATH_PART, min_size=1, max_size=20).map(
    lambda parts: "".join(p if p.startswith("[") else ("." + p if i else p) for i, p in enumerate(parts)))


@PROPERTY
@given(SET_PATH, SET_VALUE)
def test_any_set_path_and_value_is_applied_or_refused_in_one_paragraph(path, value):
    """Causes 7-9 (property): any --set PATH=VALUE gives a scene or a LabError, never another exception, and a
    refusal is one short paragraph."""
    from shading_lab.commands.common import apply_sets

    text = value if isinstance(value, str) else str(value).lower()
    try:
        apply_sets(load_scene(SCENE), [f"{path}={text}"])
    except LabError as exc:
        assert "\n" not in str(exc) and len(str(exc)) < 2000, str(exc)


@pytest.mark.parametrize("call, expect", [
    (lambda sl: sl.grid(SCENE, {"objects[0].material.shininess": [1, 2]}, size="64x48"), r"size='64x48'"),
    (lambda sl: sl.grid(5, {"objects[0].material.shininess": [1, 2]}), "takes a Scene or the path"),
    (lambda sl: sl.grid(SCENE, ["objects[0].material.shininess"]), "a dict of one or two key paths"),
    (lambda sl: sl.grid(SCENE, {"objects[0].material.shininess": 5}), "has the value 5; a list of values"),
    (lambda sl: sl.grid(SCENE, {5: [1]}), "the key 5 is not a key path"),
    (lambda sl: sl.load_scene(SCENE).with_values({5: 1}), "a key path is a string"),
    (lambda sl: sl.load_scene(SCENE).with_values([("a", 1)]), "a dict of key path -> value"),
    (lambda sl: sl.render(SCENE, mode="", size=(8, 8)), r"render\(mode=''\): '' is not a shading mode"),
    (lambda sl: sl.render(SCENE, mode=["phong", "phong"], size=(8, 8)), "'phong' is named more than once"),
])
def test_the_api_checks_its_arguments(call, expect):
    """Cause 10: each wrong argument is an ArgumentError naming it, not a TypeError or AttributeError."""
    import shading_lab
    from shading_lab.errors import ArgumentError

    with pytest.raises(ArgumentError, match=expect):
        call(shading_lab)


def test_grid_takes_numpy_values():
    """Cause 10: np.arange values are drawn and labelled as the numbers they are."""
    import shading_lab

    picture = shading_lab.grid(SCENE, {"objects[0].material.shininess": np.arange(1, 3)}, size=(16, 12))
    assert picture.shape[0] > 12 and picture.dtype == np.uint8


# --- 12. Ctrl+S never writes a file that fails to load --------------------------------------------------------------

def test_p_doubled_16_times_from_1e12_saves_a_file_that_loads(places):
    """Cause 12: p = 1e12 and ] sixteen times: the shown and saved p stop at the loader's 1e15."""
    scene_dir, cwd, _ = places
    text = (scene_dir / "demo.toml").read_text()
    (scene_dir / "demo.toml").write_text(text.replace("shininess = ", "shininess = 1e12 #", 1))
    view = _view(scene_dir / "demo.toml", cwd)
    assert view.session.file_scene.objects[0].material.shininess == 1e12
    for _ in range(16):
        view.session.do("double_p")
    view.save_scene()
    saved = sorted(scene_dir.glob("demo-edited-*.toml"))
    assert len(saved) == 1, view.notice
    assert load_scene(saved[0]).objects[0].material.shininess == 1e15


def test_a_save_that_would_not_load_is_not_written(places, monkeypatch):
    """Cause 12, the safety net: with the keys' clamp planted away, p · 2^16 passes 1e15; Ctrl+S says why and
    writes nothing, and the window keeps the edits."""
    import shading_lab.window.state as state

    monkeypatch.setattr(state, "scaled_p", lambda p, scale: p * scale)
    scene_dir, cwd, _ = places
    view = _view(scene_dir / "demo.toml", cwd)
    view.session.set_value("objects[0].material.shininess", 1e12)
    for _ in range(16):
        view.session.do("double_p")
    view.save_scene()
    assert "the scene was not saved: the file would not load again" in view.notice
    assert "1e+15" in view.notice and "stays open with every edit" in view.notice
    assert not list(scene_dir.glob("demo-edited-*")) and not list(cwd.iterdir())


def test_a_state_the_toml_writer_refuses_is_a_message_not_a_crash(places):
    """Cause 1/12: a camera that became NaN (no key does it; a bug or a plugin might) is refused in words."""
    from dataclasses import replace

    scene_dir, cwd, _ = places
    view = _view(scene_dir / "demo.toml", cwd)
    view.session.edited = replace(view.session.edited, camera=replace(view.session.camera,
                                                                        position=(math.nan, 0.0, 4.0)))
    view.save_scene()
    assert view.notice.startswith("shading-lab: view: the scene was not saved")
    assert not list(scene_dir.glob("demo-edited-*"))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.sampled_from(["double_p", "halve_p", "toggle_ambient", "toggle_diffuse", "toggle_specular",
                                 "next_light", "reset_camera"]), max_size=40),
       st.sampled_from([0.0, 1e-30, 1.0, 1e12, 1e15]))
@example(["double_p"], 1e15)
@example(["halve_p"] * 40, 1e-30)
def test_every_saved_scene_loads(tmp_path_factory, actions, p):
    """Cause 12 (property): whatever keys were pressed, Ctrl+S writes a file, and every file it writes loads."""
    from shading_lab.window.session import Session

    folder = tmp_path_factory.mktemp("saves")
    scene_path = folder / "demo.toml"
    scene_path.write_text(SCENE.read_text())
    view = _view(scene_path, folder)
    view.session = Session(load_scene(scene_path).with_values({"objects[0].material.shininess": p}))
    known = set(view.session.actions())
    for action in actions:
        if action in known:
            view.session.do(action)
    view.save_scene()
    saved = list(folder.glob("demo-edited-*.toml"))
    assert len(saved) == 1, view.notice
    load_scene(saved[0])


# --- 13-17. smaller ones -------------------------------------------------------------------------------------------

def test_a_gif_frame_longer_than_655_seconds_is_refused_before_drawing(tmp_path, monkeypatch, capsys):
    """Cause 13: GIF stores a frame's duration in 16 bits of 1/100 s; --fps 0.001 is refused before any frame."""
    import shading_lab.figures.turntable as turntable

    drawn = []
    monkeypatch.setattr(turntable, "prepare", lambda *a, **k: drawn.append(1))
    out = tmp_path / "t.gif"
    assert main(["turntable", str(SCENE), "--frames", "2", "--size", "8x8", "--fps", "0.001", "-o", str(out)]) == 2
    assert "a GIF frame lasts at most 655.35 s" in " ".join(capsys.readouterr().err.split())
    assert not drawn and not out.exists()
    monkeypatch.undo()
    assert main(["turntable", str(SCENE), "--frames", "2", "--size", "8x8", "--fps", "0.0016", "-o", str(out)]) == 0
    assert main(["turntable", str(SCENE), "--frames", "2", "--size", "8x8", "--fps", "0.001",
                 "-o", str(tmp_path / "t.webp")]) == 0


def test_an_error_scale_of_1e_300_and_a_scene_without_objects(tmp_path, capsys):
    """Cause 14: 0/1e-300 in float32 was 0/0 (IndexError); no surface prints 'no surface', not 'RMSE nan'."""
    out = tmp_path / "e.png"
    assert main(["render", str(SCENE), "--size", "16x12", "--error", "truth", "--error-scale", "1e-300",
                 "-o", str(out)]) == 0
    assert "RMSE" in capsys.readouterr().out
    assert main(["render", str(SCENE), "--size", "16x12", "--error", "truth", "--set", "objects=[]",
                 "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "no surface" in printed and "nan" not in printed.lower()


def test_profile_of_one_pixel_prints_no_matplotlib_warning(tmp_path):
    """Cause 15: a 1x1 profile set the x range (0, 0), which matplotlib warns about."""
    import subprocess
    import sys

    result = subprocess.run([sys.executable, "-m", "shading_lab.cli", "profile", str(SCENE), "--row", "0", "--size",
                             "1x1", "-o", str(tmp_path / "p.png")], capture_output=True, text=True, timeout=120,
                            env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert result.returncode == 0 and result.stderr == "", result.stderr


def test_a_shader_file_over_1_mib_is_refused_unread(tmp_path, capsys):
    """Cause 16: shader files get a size cap as meshes do, checked before reading."""
    from shading_lab.shader_source import MAX_SHADER_BYTES

    shaders = tmp_path / "shaders"
    shutil.copytree(ROOT / "shaders", shaders)
    with (shaders / "lighting.glsl").open("a") as f:
        f.write("// padding\n" * (MAX_SHADER_BYTES // 11 + 1))
    out = tmp_path / "x.png"
    assert main(["render", str(SCENE), "--size", "8x8", "--shaders", str(shaders), "-o", str(out)]) == 2
    err = " ".join(capsys.readouterr().err.split())
    assert "lighting.glsl: is 1,05" in err and "more than the 1 MiB a shader file may have" in err
    assert not out.exists()


def _stl(stated: int, triangles: int, extra: bytes = b"") -> bytes:
    import struct

    one = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0)
    return b"\0" * 80 + struct.pack("<I", stated) + one * triangles + extra


@pytest.mark.parametrize("data, expect", [
    (_stl(1_000_000, 1), "its header says 1,000,000 triangles, the file holds 1 (134 bytes"),
    (_stl(2, 2)[:-7], "its header says 2 triangles, the file holds 1 and 43 bytes more"),
    (b"\0" * 40, "is 40 bytes, shorter than the 84-byte header of a binary STL"),
])
def test_a_damaged_binary_stl_says_what_is_wrong(tmp_path, data, expect):
    """Cause 17: the triangle count of the header against the file's size, in the message."""
    from shading_lab.errors import MeshError
    from shading_lab.meshes.files import read_mesh_file

    path = tmp_path / "m.stl"
    path.write_bytes(data)
    with pytest.raises(MeshError, match=re.escape(expect)):
        read_mesh_file(path)
    path.write_bytes(_stl(1, 1))
    assert len(read_mesh_file(path).faces) == 1
    path.write_bytes(b"solid x".ljust(80) + _stl(1, 1)[80:])
    assert len(read_mesh_file(path).faces) == 1


INTERRUPT_STARTUP = """\
import os, signal, sys, time

class Interrupt:
    def find_spec(self, name, path=None, target=None):
        if name == sys.argv[1]:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.2)
        return None

sys.meta_path.insert(0, Interrupt())
from shading_lab.cli import main
sys.exit(main(sys.argv[2:]))
"""


@pytest.mark.parametrize("module", ["argparse", "shading_lab.errors"])
def test_ctrl_c_while_the_entry_point_imports_is_one_line(tmp_path, module):
    """Cause 17: SIGINT while `shading_lab.cli` itself is imported (before `main` runs) is the one line, status
    130, no traceback."""
    import subprocess
    import sys

    result = subprocess.run([sys.executable, "-c", INTERRUPT_STARTUP, module, "render", str(SCENE), "-o", "x.png"],
                            cwd=tmp_path, capture_output=True, text=True, timeout=60,
                            env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert result.returncode == 130 and "Traceback" not in result.stderr, result.stderr
    assert result.stderr.strip() == "shading-lab: interrupted; no output was left half-written."
    assert not (tmp_path / "x.png").exists()


def test_the_notebook_viewer_draws_an_edited_shaders_nan_magenta(nan_dir):
    """Cause 2 in the notebook: with edited shaders the viewer draws into float32, so NaN shows magenta."""
    pytest.importorskip("jupyter_rfb")
    from shading_lab.notebook.viewer import Viewer

    v = Viewer(SCENE, size=(32, 24), mode="phong", shader_dir=nan_dir)
    try:
        assert (v.get_frame() == nonfinite.MARK).all(axis=-1).any()
    finally:
        v.close()
