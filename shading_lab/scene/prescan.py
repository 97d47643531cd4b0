"""One linear pass over a scene's TOML text: the bounds checked before `tomllib` parses it, and where keys are.

tomllib is quick on ordinary files but not on hostile ones: the memory of a dotted key grows with the square
of its parts, nesting recurses, a 5000-digit integer stops Python's int(). `scan` reads the text once, token
by token — strings, comments and runs of plain characters are each one regular-expression match, never a
Python loop per character — and stops at the first bound of limits.py that is passed (`Scan.overrun`, with
its line). On the way it records the line of every table header and top-level key (for messages) and the
source text of every value (so that messages show values as written).

Lines are counted as TOML counts them: only `\\n` ends a line (U+2028, U+0085 or a form feed do not), and the
newlines inside multi-line strings count. The scanner never fails: on text tomllib would reject it records
what it could and leaves the syntax error to tomllib.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass, field

from .limits import MAX_ARRAY_ITEMS, MAX_KEY_PARTS, MAX_NESTING, MAX_STRING_CHARS, MAX_VALUE_CHARS

_TOKEN = re.compile(r'''
    (?P<nl>\r?\n)
  | (?P<ws>[ \t]+)
  | (?P<comment>\#[^\n]*)
  | (?P<mlstring>"""[^"\\]*(?:(?:\\.|"(?!""))[^"\\]*)*"""(?:"{1,2}(?!"))?
                |\'\'\'[^']*(?:'(?!'')[^']*)*\'\'\'(?:'{1,2}(?!'))?)
  | (?P<string>"[^"\\\n]*(?:\\[^\n][^"\\\n]*)*"|'[^'\n]*')
  | (?P<punct>[\[\]{}=,.])
  | (?P<bare>[A-Za-z0-9_+:\-]+)
  | (?P<other>.)
''', re.VERBOSE | re.DOTALL)
_ATOM = re.compile(r"[A-Za-z0-9_+:.\-]+")
"""A bare value (number, boolean, date, time) in one piece, dots included."""

_KEY, _VALUE, _AFTER = "key", "value", "after"


@dataclass(eq=False)
class _Frame:
    """An open array or inline table: its key path, where it starts and (arrays) its items so far."""

    bracket: str
    path: str
    start: int
    items: int = 0


@dataclass(eq=False)
class Scan:
    """What one pass found: key path → line, key path → value as written, and the first bound passed."""

    lines: dict[str, int] = field(default_factory=dict)
    written: dict[str, str] = field(default_factory=dict)
    overrun: tuple[int, str] | None = None
    """(line, what was too large and the bound) — the file is refused before tomllib sees it."""


def _key_part(token: str) -> str:
    """A key part as tomllib reads it: quotes removed, escapes of basic strings decoded."""
    if token[0] == "'":
        return token[1:-1]
    if token[0] == '"':
        if "\\" not in token:
            return token[1:-1]
        try:
            return tomllib.loads(f"k = {token}")["k"]
        except tomllib.TOMLDecodeError:
            return token[1:-1]
    return token


def _string_length(token: str) -> int:
    quotes = 3 if token[:3] in ('"""', "'''") else 1
    return len(token) - 2 * quotes


class _Scanner:
    def __init__(self, text: str):
        self.text = text
        self.out = Scan()
        self.line = 1
        self.table = ""
        self.counters: dict[str, int] = {}
        self.stack: list[_Frame] = []
        self.mode = _KEY
        self.line_start = True
        self.parts: list[str] = []
        self.key_line = 1
        self.header: str | None = None
        self.path = ""
        self.take = 0
        """Characters the current token consumed beyond its match (the second '[' of '[[')."""

    def fail(self, what: str) -> None:
        self.out.overrun = (self.line, what)

    def run(self) -> Scan:
        text, pos, n = self.text, 0, len(self.text)
        while pos < n and self.out.overrun is None:
            m = _TOKEN.match(text, pos)
            kind, token = m.lastgroup, m.group()
            if kind == "nl":
                self.newline()
            elif kind == "ws" or kind == "comment":
                pass
            elif self.mode == _KEY:
                self.in_key(kind, token, m.end())
            elif self.mode == _VALUE:
                atom = _ATOM.match(text, pos) if kind in ("bare", "punct") and token not in "[]{}=," else None
                if atom is not None:
                    m = atom
                self.in_value(kind if atom is None else "atom", m.group(), pos)
            else:
                self.after_value(token, m.end())
            if kind == "mlstring":
                self.line += token.count("\n")
            pos, self.take = m.end() + self.take, 0
        return self.out

    def newline(self) -> None:
        self.line += 1
        if self.stack and self.stack[-1].bracket == "[":
            return
        self.stack.clear()
        self.mode, self.line_start, self.parts, self.header = _KEY, True, [], None

    # -- keys and headers

    def in_key(self, kind: str, token: str, end: int) -> None:
        if kind in ("bare", "string"):
            length = _string_length(token) if kind == "string" else len(token)
            if length > MAX_STRING_CHARS:
                return self.fail(f"a key of {length:,} characters; keys of at most {MAX_STRING_CHARS} characters "
                                 "were expected (MAX_STRING_CHARS)")
            if not self.parts:
                self.key_line = self.line
            self.parts.append(_key_part(token))
            if len(self.parts) > MAX_KEY_PARTS:
                return self.fail(f"a dotted key of more than {MAX_KEY_PARTS} parts; a scene's keys have at most 3 "
                                 f"(objects.material.kd), and at most {MAX_KEY_PARTS} were expected (MAX_KEY_PARTS)")
        elif token == "[" and self.line_start and not self.stack and self.header is None:
            self.header = "[[" if self.text.startswith("[", end) else "["
            self.take = len(self.header) - 1
            self.parts = []
        elif token == "]" and self.header is not None:
            self.close_header()
        elif token == "=" and self.header is None:
            self.start_value()
        elif token == "}" and self.stack:
            self.close(end)
        self.line_start = False

    def close_header(self) -> None:
        array = self.header == "[["
        path = ""
        for i, part in enumerate(self.parts):
            path = f"{path}.{part}" if path else part
            if i == len(self.parts) - 1 and array:
                self.counters[path] = self.counters.get(path, -1) + 1
                path = f"{path}[{self.counters[path]}]"
            elif path in self.counters:
                path = f"{path}[{self.counters[path]}]"
        if path:
            self.out.lines.setdefault(path, self.key_line)
        self.table, self.header, self.parts, self.mode = path, None, [], _AFTER

    def start_value(self) -> None:
        key = ".".join(self.parts)
        if self.stack:
            self.path = f"{self.stack[-1].path}.{key}"
        else:
            self.path = f"{self.table}.{key}" if self.table else key
            self.out.lines.setdefault(self.path, self.key_line)
        self.parts, self.mode = [], _VALUE

    # -- values

    def in_value(self, kind: str, token: str, pos: int) -> None:
        if token in ("[", "{"):
            if len(self.stack) >= MAX_NESTING:
                return self.fail(f"arrays or inline tables are nested more than {MAX_NESTING} deep; a scene needs "
                                 "at most two levels")
            self.stack.append(_Frame(token, self.path, pos))
            if token == "[":
                self.path = f"{self.path}[0]"
            else:
                self.mode = _KEY
            return
        if token == "]" and self.stack:
            return self.close(pos + 1)
        if kind in ("string", "mlstring") and _string_length(token) > MAX_STRING_CHARS:
            return self.fail(f"a string of {_string_length(token):,} characters; strings of at most "
                             f"{MAX_STRING_CHARS} characters were expected (MAX_STRING_CHARS)")
        if kind == "atom" and len(token) > MAX_VALUE_CHARS:
            return self.fail(f"a value written with {len(token):,} characters ({token[:20]}...); numbers of at most "
                             f"{MAX_VALUE_CHARS} characters were expected (MAX_VALUE_CHARS; no value in a scene may "
                             "pass 1e15)")
        self.out.written.setdefault(self.path, token)
        self.mode = _AFTER

    def after_value(self, token: str, end: int) -> None:
        if not self.stack:
            return
        frame = self.stack[-1]
        if token == ",":
            if frame.bracket == "[":
                frame.items += 1
                if frame.items >= MAX_ARRAY_ITEMS:
                    return self.fail(f"an array of more than {MAX_ARRAY_ITEMS:,} items; at most {MAX_ARRAY_ITEMS:,} "
                                     "were expected (MAX_ARRAY_ITEMS)")
                self.path, self.mode = f"{frame.path}[{frame.items}]", _VALUE
            else:
                self.parts, self.mode = [], _KEY
        elif token in "]}":
            self.close(end)

    def close(self, end: int) -> None:
        frame = self.stack.pop()
        self.out.written.setdefault(frame.path, self.text[frame.start:end])
        self.path, self.mode = frame.path, _AFTER


def scan(text: str) -> Scan:
    """Lines, values as written and the first bound passed, in one pass over `text` (never raises)."""
    return _Scanner(text).run()
