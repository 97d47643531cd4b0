"""On-screen messages: what the window tells the user (a shader error with file:line, a reload, a save and its file,
a refused value, a note), shown over the scene for a few seconds and echoed to the terminal (the notebook's Viewer
shows them on its message line).

Every source calls `Session.notify(text, kind, detail)`, which lands in `Notices.add`: `text` is the one line drawn
on screen, `detail` what the terminal gets instead of `ECHO_PREFIX + text`, e.g. the whole compiler log. No glfw, no
ImGui:
the window's `gui.py` draws `shown()`, and redraws when `due()` says the set on screen changed (a notice came or
went).
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

SECONDS = {"info": 4.0, "saved": 6.0, "refused": 6.0, "error": 8.0}
"""How long each kind stays on screen; `error` and `refused` go to stderr, the others to stdout."""
KINDS = tuple(SECONDS)
TO_STDERR = frozenset({"refused", "error"})
ECHO_PREFIX = "shading-lab: view: "
SHOWN_AT_ONCE = 4
"""The newest this many notices are drawn; older ones wait their turn out."""
KEPT = 32

_LOCATION = re.compile(r"^(?P<path>[^\s:][^:]*):(?P<line>\d+)(?:\(\d+\))?: error: (?P<message>.*)$", re.MULTILINE)


@dataclass(frozen=True)
class Notice:
    text: str
    kind: str
    until: float


class Notices:
    """The session's recent notices; `echo(notice, detail)` (the window's terminal printer, the notebook's message
    line) gets each one as it comes."""

    def __init__(self, clock: Callable[[], float] = time.monotonic):
        self.clock = clock
        self.echo: Callable[[Notice, str | None], None] | None = None
        self._notices: list[Notice] = []
        self._pinned: dict[str, Notice] = {}
        self._drawn: tuple[Notice, ...] = ()

    def add(self, text: str, kind: str = "info", detail: str | None = None, pin: str | None = None) -> Notice:
        """A notice for its kind's seconds; with `pin`, one that stays (replacing the last one pinned under that
        key) until `unpin(pin)`: a shader or scene error, while the file stays broken."""
        if kind not in SECONDS:
            raise ValueError(f"notice kind {kind!r} is not one of {', '.join(KINDS)}")
        notice = Notice(" ".join(text.split()), kind, math.inf if pin else self.clock() + SECONDS[kind])
        if pin:
            self._pinned[pin] = notice
        else:
            self._notices = [*self._notices[-(KEPT - 1):], notice]
        if self.echo is not None:
            self.echo(notice, detail)
        return notice

    def unpin(self, key: str) -> None:
        self._pinned.pop(key, None)

    def live(self) -> tuple[Notice, ...]:
        """The pinned notices, then the newest timed ones still due, SHOWN_AT_ONCE in all."""
        now = self.clock()
        pinned = tuple(self._pinned.values())[:SHOWN_AT_ONCE]
        timed = tuple(n for n in self._notices if n.until > now)
        return pinned + timed[max(0, len(timed) - (SHOWN_AT_ONCE - len(pinned))):] if len(pinned) < SHOWN_AT_ONCE \
            else pinned

    def shown(self) -> tuple[Notice, ...]:
        """The notices to draw now, oldest first (and remembered as drawn, for `due`)."""
        self._drawn = self.live()
        return self._drawn

    def due(self) -> bool:
        """Whether the notices on screen are not those that should be: one came or one ran out."""
        return self.live() != self._drawn


def terminal_text(notice: Notice, detail: str | None) -> str:
    """What the window prints for a notice: its detail, or its line after ECHO_PREFIX."""
    return detail if detail is not None else ECHO_PREFIX + notice.text


def shader_error_line(log: str) -> str:
    """A compiler log's first error as one line, `shaders/lighting.glsl:108: `x' undeclared` (the file with its
    folder), or the log's first line when no location is found."""
    match = _LOCATION.search(log)
    if match is None:
        return log.strip().splitlines()[0] if log.strip() else "shader error"
    path = Path(match["path"])
    short = f"{path.parent.name}/{path.name}" if path.parent.name else path.name
    return f"shader error at {short}:{match['line']}: {match['message'].strip()}"
