"""What the benchmarks share: the load average as they quote it, the real window under its own Xvfb (the tests'
tests/support/xvfb.py), and the frame rate of that window drawing frames back to back (imported by the
bench_*.py scripts beside it)."""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Callable, Iterator

TESTS = Path(__file__).resolve().parents[1] / "tests"


def load_text() -> str:
    """The 1, 5 and 15 minute load averages and the CPU count: the machine is shared, so quote it with a figure."""
    return f"{' '.join(f'{x:.2f}' for x in os.getloadavg())} on {os.cpu_count()} CPUs"


@contextlib.contextmanager
def window(scene: Path, size: tuple[int, int], display: str | None = None) -> Iterator:
    """A `View` of `scene` at `size` (vsync off, screenshots into a temporary folder) on `display`, or on an Xvfb
    of its own that is stopped afterwards."""
    if str(TESTS) not in sys.path:
        sys.path.append(str(TESTS))
    from support.xvfb import start_xvfb, stop_xvfb

    xvfb = None
    if display:
        os.environ["DISPLAY"] = display
    else:
        xvfb, os.environ["DISPLAY"] = start_xvfb(size)
    os.environ.pop("WAYLAND_DISPLAY", None)
    try:
        from shading_lab.paths import SHADER_DIR
        from shading_lab.window.app import View

        with tempfile.TemporaryDirectory() as tmp:
            view = View(scene, size=size, shader_dir=SHADER_DIR, out_dir=Path(tmp), vsync=False)
            gui = view.gui
            try:
                yield view
            finally:
                view.gui = gui
                view.close()
    finally:
        if xvfb is not None:
            stop_xvfb(xvfb)


def frame_rates(view, frames: int, repeats: int, before: Callable[[], None] = lambda: None) -> list[float]:
    """Frames per second of each repeat of `frames` frames drawn back to back and ended by glFinish, after ten
    untimed frames (programs compile); `before` runs ahead of every frame (an orbit step, say)."""
    for _ in range(10):
        before()
        view.draw()
    view.ctx.finish()
    rates = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(frames):
            before()
            view.draw()
        view.ctx.finish()
        rates.append(frames / (time.perf_counter() - start))
    return rates
