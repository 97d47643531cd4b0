"""A hand-written progress bar on stderr: redrawn in place on a terminal, a line per tenth otherwise."""

from __future__ import annotations

import sys
import time
from typing import TextIO

WIDTH = 28


def _clock(seconds: float) -> str:
    seconds = int(round(seconds))
    return f"{seconds // 60}:{seconds % 60:02d}"


class Progress:
    """Counts finished steps out of `total` and shows the share done, the current step and an estimate left."""

    def __init__(self, total: int, label: str = "", stream: TextIO | None = None):
        self.total = max(1, total)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.done = 0
        self.start = time.perf_counter()
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._last_tenth = -1
        self._width = 0

    def step(self, what: str = "") -> None:
        """Mark one more step finished; `what` names the step just done."""
        self.done = min(self.total, self.done + 1)
        elapsed = time.perf_counter() - self.start
        share = self.done / self.total
        left = elapsed / share - elapsed if share > 0 else 0.0
        filled = int(round(WIDTH * share))
        bar = "#" * filled + "." * (WIDTH - filled)
        line = (f"{self.label} [{bar}] {self.done}/{self.total} {share:4.0%} "
                f"{_clock(elapsed)} elapsed, ~{_clock(left)} left  {what}")
        if self.tty:
            pad = max(0, self._width - len(line))
            self.stream.write("\r" + line + " " * pad)
            self._width = len(line)
            if self.done == self.total:
                self.stream.write("\n")
        else:
            tenth = int(share * 10)
            if tenth != self._last_tenth or self.done == self.total:
                self._last_tenth = tenth
                self.stream.write(line + "\n")
        self.stream.flush()

    def note(self, message: str) -> None:
        """Print a message above the bar without breaking it."""
        if self.tty and self._width:
            self.stream.write("\r" + " " * self._width + "\r")
            self._width = 0
        self.stream.write(message + "\n")
        self.stream.flush()


DELAY_SECONDS = 1.0


class TerminalProgress:
    """The figure commands' bar: counts steps like `Progress`; draws nothing when the stream is not a terminal or before `delay` passes."""

    def __init__(self, total: int, label: str = "", stream: TextIO | None = None, delay: float = DELAY_SECONDS):
        self.bar = Progress(total, label, stream if stream is not None else sys.stderr)
        self.delay = delay
        self.done = 0

    def step(self, what: str = "") -> None:
        self.done += 1
        if self.bar.tty and time.perf_counter() - self.bar.start > self.delay:
            self.bar.done = self.done - 1
            self.bar.step(what)
