"""Outputs never destroy what they were not asked to write.

The output is never one of the command's inputs; a special file (device, FIFO) is refused rather than
replaced, a symlink is written through; a replaced file keeps its mode and owner; SIGTERM and SIGHUP
leave no temporary file, as Ctrl-C does; a legal long output name stays usable.
"""

from __future__ import annotations

import os
import signal
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from shading_lab.errors import LabError
NAME_MAX = 255
from shading_lab.atomic_io import save_text
from shading_lab.image import save_npy, save_png
from support.writes import PAUSE_MID_WRITE, SCENE, interruptible, leftovers, previous_png, wait_for_marker

OUTPUT_ROWS = {
    "O01": ("test_outputs::test_render_refuses_to_overwrite_its_own_scene",
            "test_outputs::test_render_refuses_a_hard_link_to_its_scene"),
    "O02": ("test_outputs::test_a_fifo_as_output_is_refused_and_stays_a_fifo",
            "test_outputs::test_a_character_device_as_output_is_refused_and_kept"),
    "O03": ("test_outputs::test_termination_mid_write_keeps_the_previous_file_and_leaves_no_temporary",),
    "O04": ("test_cli_process::test_a_name_too_long_for_the_file_system_is_a_paragraph",),
    "O05": ("test_cli_process::test_a_study_folder_that_is_a_file_is_a_paragraph",
            "test_cli_process::test_a_compare_folder_below_a_file_is_a_paragraph"),
    "O06": ("test_cli_process::test_a_full_standard_output_is_a_paragraph",),
    "O07": ("test_cli_process::test_a_closed_pipe_is_a_quiet_exit",),
    "O08": ("test_cli_process::test_a_name_the_terminal_cannot_encode_is_printed_escaped",),
    "I02": ("test_cli_process::test_ctrl_c_while_the_command_is_imported_is_one_line",),
}
"""docs/errors.md's output rows and the tests here that run them (test_cli_errors checks the ids match)."""

PIXELS = np.arange(4 * 4 * 3, dtype=np.uint8).reshape(4, 4, 3)


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    """The command line, with stderr's paragraph unwrapped (messages are filled to 100 columns)."""
    result = subprocess.run([sys.executable, "-m", "shading_lab.cli", *args], cwd=cwd, capture_output=True,
                            text=True, timeout=120)
    result.stderr = " ".join(result.stderr.split())
    return result


def _scene(folder: Path, name: str = "scene.toml") -> Path:
    path = folder / name
    path.write_text(SCENE.format(w=32, h=24))
    return path


# -- the output is the input ----------------------------------------------------------------------


def test_render_refuses_to_overwrite_its_own_scene(tmp_path: Path):
    scene = _scene(tmp_path, "scene.png")
    before = scene.read_bytes()
    result = _cli("render", str(scene), "-o", str(scene), cwd=tmp_path)
    assert result.returncode == 2, result.stderr
    assert "is also an input of this command" in result.stderr and "Traceback" not in result.stderr
    assert scene.read_bytes() == before


def test_render_refuses_a_hard_link_to_its_scene(tmp_path: Path):
    scene = _scene(tmp_path)
    os.link(scene, tmp_path / "out.png")
    before = scene.read_bytes()
    result = _cli("render", str(scene), "-o", "out.png", cwd=tmp_path)
    assert result.returncode == 2 and "is also an input" in result.stderr, result.stderr
    assert scene.read_bytes() == before


def test_render_to_a_different_file_still_works(tmp_path: Path):
    scene = _scene(tmp_path)
    result = _cli("render", str(scene), "-o", "out.png", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert Image.open(tmp_path / "out.png").size == (32, 24)


# -- special files as output -----------------------------------------------------------------------


def test_a_fifo_as_output_is_refused_and_stays_a_fifo(tmp_path: Path):
    fifo = tmp_path / "out.png"
    os.mkfifo(fifo)
    with pytest.raises(LabError, match="is a FIFO \\(named pipe\\), not a regular file"):
        save_png(fifo, PIXELS)
    assert stat.S_ISFIFO(fifo.lstat().st_mode)
    result = _cli("render", str(_scene(tmp_path)), "-o", str(fifo), cwd=tmp_path)
    assert result.returncode == 2 and "is a FIFO" in result.stderr, result.stderr
    assert stat.S_ISFIFO(fifo.lstat().st_mode)
    assert leftovers(tmp_path) == []


@pytest.mark.skipif(os.geteuid() != 0, reason="making a device node needs root (CI runs as root)")
def test_a_character_device_as_output_is_refused_and_kept(tmp_path: Path):
    device = tmp_path / "null.npy"
    os.mknod(device, stat.S_IFCHR | 0o666, os.makedev(1, 3))
    with pytest.raises(LabError, match="is a character device, not a regular file"):
        save_npy(device, np.zeros((2, 2, 3), np.float32))
    assert stat.S_ISCHR(device.lstat().st_mode)


def test_a_symlink_is_written_through_and_stays_a_link(tmp_path: Path):
    real = tmp_path / "real.png"
    real.write_bytes(b"old")
    link = tmp_path / "link.png"
    link.symlink_to(real.name)
    assert save_png(link, PIXELS) == link
    assert link.is_symlink() and os.readlink(link) == real.name
    assert np.array_equal(np.asarray(Image.open(real)), PIXELS)
    assert leftovers(tmp_path) == []


# -- permissions and ownership ----------------------------------------------------------------------


def test_a_replaced_file_keeps_its_mode(tmp_path: Path):
    target = tmp_path / "secret.csv"
    target.write_text("old")
    target.chmod(0o600)
    save_text(target, "new")
    assert target.read_text() == "new"
    assert stat.S_IMODE(target.stat().st_mode) == 0o600


@pytest.mark.skipif(os.geteuid() != 0, reason="giving a file to another owner needs root (CI runs as root)")
def test_a_replaced_file_keeps_its_owner_where_permitted(tmp_path: Path):
    target = tmp_path / "theirs.png"
    target.write_bytes(b"old")
    os.chown(target, 4321, 4322)
    save_png(target, PIXELS)
    info = target.stat()
    assert (info.st_uid, info.st_gid) == (4321, 4322)


# -- long names -----------------------------------------------------------------------------------------


@pytest.mark.parametrize("letter", ["a", "é"], ids=["ascii", "two-byte"])
def test_the_longest_legal_name_stays_usable(tmp_path: Path, letter: str):
    stem = letter * ((NAME_MAX - len(".png")) // len(letter.encode()))
    target = tmp_path / f"{stem}.png"
    assert len(os.fsencode(target.name)) <= NAME_MAX
    save_png(target, PIXELS)
    assert np.array_equal(np.asarray(Image.open(target)), PIXELS)
    assert leftovers(tmp_path) == []


# -- SIGTERM and SIGHUP ------------------------------------------------------------------------------


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP], ids=["SIGTERM", "SIGHUP"])
def test_termination_mid_write_keeps_the_previous_file_and_leaves_no_temporary(tmp_path: Path, signum: int):
    scene = _scene(tmp_path)
    out = tmp_path / "out.png"
    previous = previous_png(out)
    marker = tmp_path / "marker"
    proc = subprocess.Popen([sys.executable, "-c", PAUSE_MID_WRITE, str(marker), "render", str(scene), "-o", str(out)],
                            preexec_fn=interruptible, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        wait_for_marker(proc, marker)
        assert len(leftovers(tmp_path)) == 1, "no half-written temporary file to protect"
        proc.send_signal(signum)
        _, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    name = signal.Signals(signum).name
    assert proc.returncode == 128 + signum, stderr
    assert stderr.strip() == f"shading-lab: stopped by {name}; no output was left half-written."
    assert out.read_bytes() == previous
    assert leftovers(tmp_path) == []
