"""The study's progress bar, shown only on a terminal and only once a run has taken more than a second."""

from __future__ import annotations

import sys
import time
from typing import TextIO

from ..progress import Progress

DELAY_SECONDS = 1.0


class TerminalProgress:
    """Counts steps like `Progress`; draws nothing when the stream is not a terminal or before `delay` passes."""

    def __init__(self, total: int, label: str = "", stream: TextIO | None = None, delay: float = DELAY_SECONDS):
        self.bar = Progress(total, label, stream if stream is not None else sys.stderr)
        self.delay = delay
        self.done = 0

    def step(self, what: str = "") -> None:
        self.done += 1
        if self.bar.tty and time.perf_counter() - self.bar.start > self.delay:
            self.bar.done = self.done - 1
            self.bar.step(what)
