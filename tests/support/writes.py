"""Writes interrupted on purpose: a child command paused in the middle of writing its output (PAUSE_MID_WRITE,
then SIGINT), what it must leave behind, and a small scene to draw. Shared by the atomic-write, output and
turntable tests."""

from __future__ import annotations

import signal
import subprocess
import time
from pathlib import Path

import numpy as np
from PIL import Image


def leftovers(folder: Path) -> list[str]:
    """Temporary files atomic_write would have left behind."""
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


def interruptible() -> None:
    """Give the child the default SIGINT action: a job started in the background inherits SIGINT ignored,
    and Python then installs no KeyboardInterrupt handler, so Ctrl-C could not be tested."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


SCENE = """\
[render]
size = [{w}, {h}]
[[lights]]
type = "point"
position = [2.0, 2.0, 3.0]
[[objects]]
primitive = "torus"
"""

PAUSE_MID_WRITE = """\
import os, sys, time
from pathlib import Path
import shading_lab.atomic_io as atomic_io

marker = Path(sys.argv[1])
real_fdopen = os.fdopen


class Paused:
    '''The temporary file, which stops after writing half of the first chunk and waits to be interrupted.'''

    def __init__(self, fh):
        self.fh, self.paused = fh, False

    def write(self, data):
        if not self.paused:
            self.paused = True
            self.fh.write(bytes(data)[: len(data) // 2])
            self.fh.flush()
            marker.write_text("writing")
            time.sleep(60)
        return self.fh.write(data)

    def __getattr__(self, name):
        return getattr(self.fh, name)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return self.fh.__exit__(*exc)


def opened(fd, mode):
    '''Only a file beside the marker (the command's output) pauses: the lab's cache (composed GLSL) is written
    elsewhere, and first.'''
    fh = real_fdopen(fd, mode)
    return Paused(fh) if Path(os.readlink(f"/proc/self/fd/{fd}")).parent == marker.parent else fh


atomic_io.os.fdopen = opened
from shading_lab.cli import main
sys.exit(main(sys.argv[2:]))
"""


def wait_for_marker(proc: subprocess.Popen, marker: Path, what: str = "the command never reached the pause") -> None:
    """Wait (at most a minute) until the child has written `marker`, failing at once if it exits first."""
    deadline = time.monotonic() + 60
    while not marker.exists():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, what
        time.sleep(0.02)


def previous_png(path: Path) -> bytes:
    """An 8 x 8 PNG at `path` standing for a previous output; its bytes."""
    Image.fromarray(np.full((8, 8, 3), 77, np.uint8)).save(path)
    return path.read_bytes()
