"""Reading TOML text without parsing it again: the line of each key, and values shown as TOML writes them.

A line scanner, not a parser: `tomllib` has already accepted the text; this only finds where a key was
written (for messages) and guards the parser against absurd nesting.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any

from .limits import MAX_NESTING

_HEADER = re.compile(r"^\s*(\[\[?)([^\[\]]+?)(\]\]?)\s*(#.*)?$")
_KEY_PART = re.compile(r"""[ \t]*("(?:[^"\\\n]|\\.)*"|'[^'\n]*'|[A-Za-z0-9_\-]+)[ \t]*""")


def _dotted_key(text: str, pos: int = 0) -> tuple[list[str], int] | None:
    """The parts of the dotted TOML key starting at `pos` (quotes removed) and where it ends, or None.

    A loop over single parts rather than one regular expression, so a long line cannot make the
    matcher backtrack for minutes.
    """
    parts = []
    while True:
        m = _KEY_PART.match(text, pos)
        if m is None:
            return None
        part = m.group(1)
        parts.append(part[1:-1] if part[0] in "\"'" else part)
        pos = m.end()
        if pos < len(text) and text[pos] == ".":
            pos += 1
            continue
        return parts, pos


def _split_key(text: str) -> list[str] | None:
    """The parts of a dotted TOML key that is the whole of `text`, or None if it is not one."""
    found = _dotted_key(text)
    return found[0] if found is not None and not text[found[1]:].strip() else None


def _key_lines(text: str) -> dict[str, int]:
    """Map each dotted key path ('objects[1].material.ka') and table header to its first line.

    A line scanner, not a parser: it only has to be right for files tomllib accepted, and it never
    fails on anything else (it then just finds fewer lines).
    """
    lines: dict[str, int] = {}
    counters: dict[str, int] = {}
    current = ""
    open_string: str | None = None
    for number, line in enumerate(text.splitlines(), start=1):
        if open_string is not None:
            if line.count(open_string) % 2 == 1:
                open_string = None
            continue
        header = _HEADER.match(line)
        if header and (header.group(1) == "[[") == (header.group(3) == "]]"):
            parts = _split_key(header.group(2))
            if parts is None:
                continue
            path = ""
            for i, part in enumerate(parts):
                path = f"{path}.{part}" if path else part
                if i == len(parts) - 1 and header.group(1) == "[[":
                    counters[path] = counters.get(path, -1) + 1
                    path = f"{path}[{counters[path]}]"
                elif path in counters:
                    path = f"{path}[{counters[path]}]"
            current = path
            lines.setdefault(path, number)
            continue
        found = _dotted_key(line)
        if found is not None and line.startswith("=", found[1]):
            parts, end = found
            lines.setdefault(".".join([current, *parts]) if current else ".".join(parts), number)
            rest = line[end + 1:]
            for quote in ('"""', "'''"):
                if rest.count(quote) % 2 == 1:
                    open_string = quote
                    break
    return lines


def _show(value: Any, depth: int = 0) -> str:
    """A value as TOML writes it (shortened), so the message shows what the user typed."""
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif isinstance(value, str):
        text = json.dumps(value, ensure_ascii=False)
    elif isinstance(value, int):
        digits = int(abs(value).bit_length() * math.log10(2)) + 1
        text = str(value) if abs(value) < 10**30 else f"{'-' if value < 0 else ''}an integer of about {digits} digits"
    elif isinstance(value, float):
        text = repr(value)
    elif isinstance(value, (dict, list, tuple)):
        if depth > 2:
            return "{...}" if isinstance(value, dict) else "[...]"
        items = list(value.items() if isinstance(value, dict) else value)
        shown = [f"{_show_key(k)} = {_show(v, depth + 1)}" for k, v in items[:8]] if isinstance(value, dict) \
            else [_show(v, depth + 1) for v in items[:8]]
        inner = ", ".join(shown) + (", ..." if len(items) > 8 else "")
        if isinstance(value, dict):
            text = ("a table " if depth == 0 else "") + ("{ " + inner + " }" if items else "{}")
        else:
            text = "[" + inner + "]"
    elif hasattr(value, "isoformat"):
        text = value.isoformat()
    else:
        text = f"a {type(value).__name__}"
    return text if len(text) <= 80 else text[:77] + "..."


def _show_key(key: Any) -> str:
    text = str(key)
    return text if re.fullmatch(r"[A-Za-z0-9_-]+", text) else _show(text, 3)



def _too_deep(text: str) -> int | None:
    """The line where brackets/braces first nest deeper than MAX_NESTING (strings and comments skipped)."""
    depth, line, i, n = 0, 1, 0, len(text)
    quote: str | None = None
    while i < n:
        c = text[i]
        if c == "\n":
            line += 1
        if quote is not None:
            if c == "\\" and quote in ('"', '"""'):
                i += 2
                continue
            if text.startswith(quote, i):
                i += len(quote)
                quote = None
                continue
        elif c == "#":
            end = text.find("\n", i)
            i = n if end < 0 else end
            continue
        elif c in "\"'":
            quote = c * 3 if text.startswith(c * 3, i) else c
            i += len(quote)
            continue
        elif c in "[{":
            depth += 1
            if depth > MAX_NESTING:
                return line
        elif c in "]}":
            depth = max(0, depth - 1)
        i += 1
    return None


def _toml_syntax_error(path: Path, text: str, message: str) -> str:
    """tomllib's message with its position moved to the front, as in every other scene error."""
    m = re.search(r"\s*\(at line (\d+), column (\d+)\)", message)
    if m:
        where, what = f"{path}, line {m.group(1)}", f"{message[:m.start()]} at column {m.group(2)}"
    elif "(at end of document)" in message:
        where, what = f"{path}, line {text.count(chr(10)) + (not text.endswith(chr(10)))}", \
            message.replace(" (at end of document)", " at the end of the file")
    else:
        where, what = str(path), message
    return f"{where}: is not valid TOML ({what}); see docs/scenes.md for the format."

