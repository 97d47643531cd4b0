"""`turntable`: frame k is `render` with the camera turned by k·degrees/N about `up`; one
context for all frames; exact colours in PNG and WebP; an interrupted run leaves no file."""

from __future__ import annotations

import io
import math
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from shading_lab.cli import main
from shading_lab.errors import LabError
from shading_lab.progress import TerminalProgress
from support.writes import PAUSE_MID_WRITE, interruptible, leftovers, previous_png, wait_for_marker

POSITION, TARGET, UP = (1.5, 1.2, 3.5), (0.3, -0.2, 0.1), (0.2, 1.0, -0.1)
SCENE = """\
[render]
size = [{w}, {h}]
background = [0.05, 0.05, 0.08]
[camera]
position = [{p[0]!r}, {p[1]!r}, {p[2]!r}]
target = [{t[0]!r}, {t[1]!r}, {t[2]!r}]
up = [{u[0]!r}, {u[1]!r}, {u[2]!r}]
[[lights]]
type = "point"
position = [2.0, 3.0, 2.0]
[[objects]]
primitive = "cube"
rotate = [10.0, 25.0, 0.0]
[objects.material]
kd = [0.8, 0.3, 0.2]
[[objects]]
primitive = "icosphere"
subdivisions = 1
radius = 0.5
translate = [1.2, 0.0, 0.0]
"""


def _scene(path: Path, position=POSITION, w: int = 64, h: int = 48) -> Path:
    path.write_text(SCENE.format(w=w, h=h, p=position, t=TARGET, u=UP))
    return path


def rodrigues(v: np.ndarray, axis: np.ndarray, degrees: float) -> np.ndarray:
    """v turned by `degrees` about the unit `axis`, right-handed: v cos + (k × v) sin + k (k·v)(1 − cos)."""
    k = axis / np.linalg.norm(axis)
    a = math.radians(degrees)
    return v * math.cos(a) + np.cross(k, v) * math.sin(a) + k * np.dot(k, v) * (1.0 - math.cos(a))


def _frame(path: Path, k: int) -> np.ndarray:
    image = Image.open(path)
    image.seek(k)
    return np.asarray(image.convert("RGB"))


@pytest.mark.parametrize("suffix", [".png", ".webp"])
def test_frames_0_and_a_quarter_are_render_with_the_camera_turned(tmp_path: Path, capsys, suffix):
    scene = _scene(tmp_path / "scene.toml")
    out = tmp_path / f"turn{suffix}"
    frames, degrees = 8, 300.0
    assert main(["turntable", str(scene), "--frames", str(frames), "--degrees", str(degrees), "-o", str(out)]) == 0
    assert Image.open(out).n_frames == frames
    for k in (0, frames // 4):
        turned = np.array(TARGET) + rodrigues(np.array(POSITION) - np.array(TARGET), np.array(UP), k * degrees / frames)
        expected_png = tmp_path / f"render{k}.png"
        assert main(["render", str(_scene(tmp_path / f"turned{k}.toml", tuple(float(c) for c in turned))), "-o", str(expected_png)]) == 0
        expected = np.asarray(Image.open(expected_png).convert("RGB"))
        assert np.array_equal(_frame(out, k), expected), f"frame {k}"
    assert not np.array_equal(_frame(out, 0), _frame(out, frames // 4)), "the camera moved"


def test_several_modes_side_by_side_from_one_renderer(tmp_path: Path, monkeypatch):
    from shading_lab.gpu import renderer as renderer_module

    made = []
    real_init = renderer_module.Renderer.__init__

    def counting_init(self, *args, **kwargs):
        made.append(1)
        real_init(self, *args, **kwargs)

    monkeypatch.setattr(renderer_module.Renderer, "__init__", counting_init)
    out = tmp_path / "modes.png"
    assert main(["turntable", str(_scene(tmp_path / "s.toml")), "--frames", "4", "--mode", "gouraud,phong",
                 "-o", str(out)]) == 0
    assert made == [1], "one GL context for every frame and mode"
    assert Image.open(out).size[0] == 2 * 64 + 4 and Image.open(out).n_frames == 4


def test_gif_warns_about_its_256_colours(tmp_path: Path, capsys):
    out = tmp_path / "t.gif"
    assert main(["turntable", str(_scene(tmp_path / "s.toml")), "--frames", "2", "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert "warning" in err and "256 colours" in err and ".webp" in err
    assert Image.open(out).format == "GIF"


def test_mp4_without_the_video_extra_names_it_before_drawing(tmp_path: Path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "imageio", None)
    out = tmp_path / "t.mp4"
    assert main(["turntable", str(_scene(tmp_path / "s.toml")), "--frames", "2", "-o", str(out)]) == 2
    err = " ".join(capsys.readouterr().err.replace("-\n", "-").split())
    assert "pip install 'shading-lab[video]'" in err and "Traceback" not in err
    assert not out.exists()


def test_unknown_extension_is_refused(tmp_path: Path, capsys):
    assert main(["turntable", str(_scene(tmp_path / "s.toml")), "--frames", "2", "-o", str(tmp_path / "t.avi")]) == 2
    assert ".webp (lossless WebP)" in capsys.readouterr().err


def test_too_many_frames_for_memory_are_refused_before_drawing():
    from shading_lab.figures.turntable import check_memory

    with pytest.raises(LabError, match="turntable of 100000 frames \\(400000 panels\\) at 1024x768 would need about"):
        check_memory(100000, (1024, 768), 4)


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_shows_only_on_a_terminal_and_after_a_second():
    quiet = io.StringIO()
    bar = TerminalProgress(3, "turntable", quiet, delay=0.0)
    for _ in range(3):
        bar.step()
    assert quiet.getvalue() == ""
    fast = _Terminal()
    bar = TerminalProgress(3, "turntable", fast, delay=60.0)
    for _ in range(3):
        bar.step()
    assert fast.getvalue() == ""
    slow = _Terminal()
    bar = TerminalProgress(4, "turntable", slow, delay=0.0)
    for _ in range(4):
        bar.step("frame")
    assert "4/4 100%" in slow.getvalue() and slow.getvalue().endswith("\n")


PAUSE_MID_RENDER = """\
import sys, time
from pathlib import Path
from shading_lab.gpu import renderer

marker = Path(sys.argv[1])
real_draw = renderer.Renderer.draw
drawn = []


def draw(self, *args, **kwargs):
    drawn.append(1)
    if len(drawn) == 3:
        marker.write_text("drawing")
        time.sleep(60)
    return real_draw(self, *args, **kwargs)


renderer.Renderer.draw = draw
from shading_lab.cli import main
sys.exit(main(sys.argv[2:]))
"""


@pytest.mark.parametrize("moment", ["mid-render", "mid-write"])
def test_ctrl_c_leaves_no_partial_file(tmp_path: Path, moment: str):
    scene = _scene(tmp_path / "scene.toml")
    out = tmp_path / "turn.png"
    previous = previous_png(out) if moment == "mid-write" else None
    marker = tmp_path / "marker"
    script = PAUSE_MID_RENDER if moment == "mid-render" else PAUSE_MID_WRITE
    proc = subprocess.Popen([sys.executable, "-c", script, str(marker), "turntable", str(scene), "--frames", "6",
                             "-o", str(out)], preexec_fn=interruptible, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        wait_for_marker(proc, marker, "the turntable never got there")
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, stderr
    assert "no output was left half-written" in stderr and "wrote" not in stdout
    assert leftovers(tmp_path) == []
    if previous is None:
        assert not out.exists()
    else:
        assert out.read_bytes() == previous


def test_a_special_file_as_output_is_refused_before_drawing(tmp_path: Path, capsys, monkeypatch):
    import os

    from shading_lab.gpu import renderer as renderer_module

    fifo = tmp_path / "pipe.png"
    os.mkfifo(fifo)
    monkeypatch.setattr(renderer_module.Renderer, "__init__", lambda *a, **k: pytest.fail("drew before checking"))
    assert main(["turntable", str(_scene(tmp_path / "s.toml")), "--frames", "2", "-o", str(fifo)]) == 2
    assert "not a regular file" in " ".join(capsys.readouterr().err.split())


@pytest.mark.parametrize("command", [["turntable", "--frames", "2", "-o", "t.png"], ["profile", "--row", "3", "-o", "p.csv"]],
                         ids=["turntable", "profile"])
def test_shaders_dir_is_what_the_figure_commands_compile(tmp_path: Path, capsys, monkeypatch, command):
    import shutil

    from shading_lab.paths import SHADER_DIR

    folder = tmp_path / "edited"
    shutil.copytree(SHADER_DIR, folder)
    (folder / "phong.frag").write_text((folder / "phong.frag").read_text() + "\nthis is not GLSL\n")
    monkeypatch.chdir(tmp_path)
    name, *rest = command
    assert main([name, str(_scene(tmp_path / "s.toml")), "--mode", "phong", "--shaders", str(folder), *rest]) == 2
    err = capsys.readouterr().err
    assert "phong.frag" in err and "edited" in err, err
    assert not (tmp_path / rest[-1]).exists()
