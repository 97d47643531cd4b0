"""Atomic outputs: a failure or Ctrl-C while writing never leaves a partial file and
never destroys the previous one; screenshots never overwrite.

Failures are injected inside the write (after part of the data is on disk), at the rename, and by
sending SIGINT to a `shading-lab render` process, both at a moment it is known to be mid-write and at
spread-out moments of a real run. docs/errors.md row I01 is `test_sigint_mid_write_keeps_the_previous_file`.
"""

from __future__ import annotations

import errno
import io
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from shading_lab import atomic_io
from shading_lab.errors import LabError
from shading_lab.atomic_io import atomic_write, atomic_write_new, save_text
from shading_lab.image import save_npy, save_png
from support.writes import PAUSE_MID_WRITE, SCENE, interruptible, leftovers, previous_png, wait_for_marker

ROOT = Path(__file__).resolve().parent.parent
PREVIOUS = b"previous contents\n"


def half_then(exc: BaseException):
    """A write callback that puts half its data on disk, then fails with `exc`."""

    def write(fh: io.BufferedWriter) -> None:
        fh.write(b"x" * 5000)
        fh.flush()
        os.fsync(fh.fileno())
        raise exc

    return write


@pytest.mark.parametrize("exc", [RuntimeError("a bug in the writer"), KeyboardInterrupt()], ids=["bug", "ctrl-c"])
def test_failure_mid_write_keeps_the_previous_file_and_leaves_no_temporary(tmp_path: Path, exc: BaseException):
    target = tmp_path / "out.png"
    target.write_bytes(PREVIOUS)
    seen_partial = []

    def write(fh):
        fh.write(b"x" * 5000)
        fh.flush()
        seen_partial.extend(p.stat().st_size for p in tmp_path.iterdir() if p.name.endswith(".tmp"))
        raise exc

    with pytest.raises(type(exc)):
        atomic_write(target, write)
    assert seen_partial == [5000], "the data was not being written to a temporary file beside the target"
    assert target.read_bytes() == PREVIOUS
    assert leftovers(tmp_path) == []


def test_disk_full_mid_write_is_a_lab_error_and_keeps_the_previous_file(tmp_path: Path):
    target = tmp_path / "out.npy"
    target.write_bytes(PREVIOUS)
    with pytest.raises(LabError, match="out.npy: writing failed \\(No space left on device\\); the previous file"):
        atomic_write(target, half_then(OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))))
    assert target.read_bytes() == PREVIOUS
    assert leftovers(tmp_path) == []


def test_failure_inside_the_png_encoder_keeps_the_previous_file(tmp_path: Path, monkeypatch):
    target = tmp_path / "out.png"
    target.write_bytes(PREVIOUS)
    real_save = Image.Image.save

    def failing_save(self, fp, *args, **kwargs):
        real_save(self, fp, *args, **kwargs)
        fp.truncate(fp.tell() // 2)
        raise OSError(errno.EIO, "simulated I/O error")

    monkeypatch.setattr(Image.Image, "save", failing_save)
    with pytest.raises(LabError, match="simulated I/O error"):
        save_png(target, np.zeros((64, 64, 3), np.uint8))
    assert target.read_bytes() == PREVIOUS
    assert leftovers(tmp_path) == []


def test_failure_at_the_rename_keeps_the_previous_file(tmp_path: Path, monkeypatch):
    target = tmp_path / "out.csv"
    target.write_bytes(PREVIOUS)

    def failing_replace(src, dst):
        raise OSError(errno.EXDEV, os.strerror(errno.EXDEV))

    monkeypatch.setattr(atomic_io.os, "replace", failing_replace)
    with pytest.raises(LabError, match="out.csv: cannot be replaced"):
        save_text(target, "a,b\n1,2\n")
    assert target.read_bytes() == PREVIOUS
    assert leftovers(tmp_path) == []


def test_successful_writes_are_complete_and_replace_the_previous_file(tmp_path: Path):
    png, npy, csv = tmp_path / "a.png", tmp_path / "a.npy", tmp_path / "a.csv"
    for p in (png, npy, csv):
        p.write_bytes(PREVIOUS)
    pixels = np.arange(48 * 32 * 3, dtype=np.uint8).reshape(32, 48, 3)
    save_png(png, pixels)
    save_npy(npy, pixels / 255.0)
    save_text(csv, "a,b\n")
    assert np.array_equal(np.asarray(Image.open(png)), pixels)
    assert np.load(npy).dtype == np.float32 and csv.read_text() == "a,b\n"
    assert leftovers(tmp_path) == []


def test_unusable_targets_are_lab_errors(tmp_path: Path):
    (tmp_path / "a-file").write_text("x")
    with pytest.raises(LabError, match="cannot write here"):
        save_text(tmp_path / "a-file" / "out.csv", "x")
    (tmp_path / "folder.png").mkdir()
    with pytest.raises(LabError, match="is a folder"):
        save_png(tmp_path / "folder.png", np.zeros((2, 2, 3), np.uint8))


def test_new_files_get_the_umask_permissions(tmp_path: Path):
    old = os.umask(0o027)
    try:
        path = save_text(tmp_path / "report.md", "x")
    finally:
        os.umask(old)
    assert path.stat().st_mode & 0o777 == 0o640


def test_screenshots_never_overwrite(tmp_path: Path):
    first = np.zeros((4, 4, 3), np.uint8)
    second = np.full((4, 4, 3), 200, np.uint8)
    a = save_png(tmp_path / "shot.png", first, overwrite=False)
    b = save_png(tmp_path / "shot.png", second, overwrite=False)
    c = atomic_write_new(tmp_path / "shot.png", lambda fh: fh.write(b"third"))
    assert [a.name, b.name, c.name] == ["shot.png", "shot-2.png", "shot-3.png"]
    assert np.array_equal(np.asarray(Image.open(a)), first) and np.array_equal(np.asarray(Image.open(b)), second)
    assert c.read_bytes() == b"third"
    assert leftovers(tmp_path) == []


# --------------------------------------------------------------------------------------------
# Ctrl-C sent to the command line


def test_sigint_mid_write_keeps_the_previous_file(tmp_path: Path):
    """docs/errors.md row I01: Ctrl-C while the PNG is half written: exit 130, one line, old file intact."""
    scene = tmp_path / "scene.toml"
    scene.write_text(SCENE.format(w=64, h=48))
    out = tmp_path / "out.png"
    previous = previous_png(out)
    marker = tmp_path / "marker"
    proc = subprocess.Popen([sys.executable, "-c", PAUSE_MID_WRITE, str(marker), "render", str(scene), "-o", str(out)],
                            preexec_fn=interruptible,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        wait_for_marker(proc, marker)
        partial = [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]
        assert len(partial) == 1 and partial[0].stat().st_size > 0, "no half-written temporary file to protect"
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, stderr
    assert stderr.strip() == "shading-lab: interrupted; no output was left half-written."
    assert "wrote" not in stdout
    assert out.read_bytes() == previous
    assert leftovers(tmp_path) == []


@pytest.mark.slow
def test_sigint_at_any_moment_of_a_real_run_leaves_old_or_complete_output(tmp_path: Path):
    """The real `shading-lab render`, interrupted at moments spread over its whole run."""
    scene = tmp_path / "scene.toml"
    scene.write_text(SCENE.format(w=1024, h=768))
    out = tmp_path / "out.png"
    command = [sys.executable, "-m", "shading_lab.cli", "render", str(scene), "--mode", "all", "-o", str(out)]
    previous = previous_png(out)
    start = time.monotonic()
    full = subprocess.run(command, capture_output=True, text=True, timeout=120)
    duration = time.monotonic() - start
    assert full.returncode == 0, full.stderr
    outcomes = []
    for fraction in (0.1, 0.3, 0.5, 0.7, 0.85, 0.95, 1.05, 1.2, 1.5):
        out.write_bytes(previous)
        proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                preexec_fn=interruptible)
        time.sleep(duration * fraction)
        proc.send_signal(signal.SIGINT)
        _, stderr = proc.communicate(timeout=120)
        data = out.read_bytes()
        if data == previous:
            outcomes.append(f"previous (exit {proc.returncode})")
        else:
            assert Image.open(out).size == (4 * 1024 + 3 * 4, Image.open(out).size[1]), "a partial or foreign file"
            np.asarray(Image.open(out))
            outcomes.append(f"complete (exit {proc.returncode})")
        assert leftovers(tmp_path) == [], (fraction, stderr)
        if proc.returncode == 130:
            assert "no output was left half-written" in stderr
    print(f"\nrun of {duration:.2f} s interrupted at 10%..150%: {outcomes}")
    assert any(o.startswith("previous") for o in outcomes), outcomes
