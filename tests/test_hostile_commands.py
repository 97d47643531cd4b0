"""The newer commands and APIs under hostile input (issue 23): no lost edits, no NaN crash, no file replaced or
made before a refusal, budgets that hold, sweeps that draw what they label, `--set` and API arguments checked.

Each test names the cause of issue 23 it covers (1-17). The property tests (hypothesis) cover each class:
pixel values through every writer, `--set` paths and values, `grid` sweeps and `Viewer.handle_event` dicts.
"""

from __future__ import annotations

import errno
import io
import math
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from PIL import Image

from shading_lab import nonfinite
from shading_lab.cli import main
from shading_lab.errors import LabError
from shading_lab.scene import load_scene

ROOT = Path(__file__).resolve().parent.parent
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
    """What `Saving` reads of the window, without a window: the session, the scene path, a frame."""

    def __init__(self, scene_path: Path, out_dir: Path):
        from shading_lab.window.session import Session

        self.session = Session(load_scene(scene_path))
        self.scene_path, self.out_dir, self.triangles, self._fps = scene_path, out_dir, 0, 0.0

    def framebuffer_size(self) -> tuple[int, int]:
        return (32, 24)

    def read_screen(self, size: tuple[int, int]) -> np.ndarray:
        return np.full((size[1], size[0], 3), 77, np.uint8)


def _view(scene_path: Path, out_dir: Path):
    from shading_lab.window.saving import Saving

    return type("View", (FakeView, Saving), {})(scene_path, out_dir)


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
    assert view.notice in capsys.readouterr().err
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
    import shading_lab.image as image

    scene_dir, cwd, _ = places
    real, calls = os.fsync, []

    def full(fd):
        calls.append(fd)
        if len(calls) == 1:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(fd)

    monkeypatch.setattr(image.os, "fsync", full)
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
    assert main(["render", str(SCENE), "--mode", "phong", "--size", SMALL, "--shaders", str(nan_dir), "-o", str(png)]) == 0
    err = capsys.readouterr().err
    assert "are NaN or Inf (drawn magenta)" in err and "edited shader" in err
    assert (np.asarray(Image.open(png)) == nonfinite.MARK).all(axis=-1).any()
    assert main(["render", str(SCENE), "--mode", "phong", "--size", SMALL, "--shaders", str(nan_dir), "-o", str(npy)]) == 0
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
    ["turntable", "--frames", "2", "-o", "t.png"]])
def test_every_writer_survives_a_nan_shader(nan_dir, tmp_path, capsys, command):
    """Cause 2: profile, grid (PNG and NPY) and turntable write their files and warn."""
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
