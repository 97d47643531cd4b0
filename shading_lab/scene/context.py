"""Where a scene value came from (file, line, key, or a `--set` argument) and the messages that name it."""

from __future__ import annotations

import re
import warnings
from pathlib import Path
from typing import Any, Mapping

from ..errors import SceneError, SceneWarning
from .prescan import Scan, scan
from .toml_lines import show_value


def _related(a: str, b: str) -> bool:
    """Whether one key path is the other or lies inside it ('lights[1]' and 'lights[1].position[0]')."""
    short, long = sorted((a, b), key=len)
    return long == short or long.startswith(short) and long[len(short)] in ".["


class Ctx:
    """The file, the text TOML read it from, and the values given elsewhere (`origins`: key path → where)."""

    def __init__(self, path: Path, text: str, origins: Mapping[str, str] | None = None):
        self.path = path
        self.text = text
        self.origins = dict(origins or {})
        self._scan: Scan | None = None

    def _scanned(self) -> Scan:
        if self._scan is None:
            self._scan = scan(self.text)
        return self._scan

    def line_of(self, key: str) -> int | None:
        """The line of `key`, or of the nearest enclosing key or table header the text shows."""
        lines = self._scanned().lines
        k = key
        while k:
            if k in lines:
                return lines[k]
            m = re.match(r"^(.*?)(\[\d+\]|\.[^.\[\]]*)$", k, re.DOTALL)
            if m is None:
                break
            k = m.group(1)
        return None

    def origin_of(self, key: str) -> str | None:
        """Where a value given outside the file came from, if `key` is (inside) one of them."""
        return next((origin for given, origin in self.origins.items() if _related(given, key)), None)

    def where(self, key: str) -> str:
        origin = self.origin_of(key)
        if origin is not None:
            return f"{self.path}, {origin}"
        line = self.line_of(key)
        return f"{self.path}" + (f", line {line}" if line else "")

    def shown(self, key: str, value: Any) -> str:
        """The value of `key` as the file writes it (`1e-31`, not `0.0`) when it is written on one line in the
        file, holds no string (strings are shown in one quoting, escapes visible) and was not given elsewhere;
        else as TOML would write `value`."""
        written = self._scanned().written.get(key) if self.origin_of(key) is None else None
        if written is None or len(written) > 80 or any(c in written for c in "\n\"'"):
            return show_value(value)
        return written

    def fail(self, key: str, value: Any, expected: str) -> SceneError:
        """A value that cannot be used: file, line, key, the value as written, and what was expected."""
        return SceneError(f"{self.where(key)}: key '{key}' is {self.shown(key, value)}, but {expected}.")

    def error(self, key: str, message: str) -> SceneError:
        return SceneError(f"{self.where(key)}: {message}.")

    def warn(self, key: str, message: str) -> None:
        """A `SceneWarning`; when re-validating edited values, only for the keys that were edited."""
        if self.origins and self.origin_of(key) is None:
            return
        warnings.warn(f"{self.where(key)}: key '{key}': {message}.", SceneWarning, stacklevel=2)


def suggest(word: Any, choices: tuple[str, ...] | list[str]) -> str:
    """' (did you mean 'x'?)' for the closest choice, or ''; difflib is imported only when a message needs it."""
    if not isinstance(word, str) or len(word) > 200:
        return ""
    import difflib

    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""
