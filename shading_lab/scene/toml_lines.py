"""Messages about TOML text: the line of each key (from prescan.scan), values shown as TOML writes them, and
tomllib's syntax errors in the loader's form."""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

from .prescan import scan


def key_lines(text: str) -> dict[str, int]:
    """Map each table header and top-level dotted key path ('objects[1].material.ka') to its first line."""
    return scan(text).lines


def show_value(value: Any, depth: int = 0) -> str:
    """A value as TOML writes it (shortened), so the message shows what the user typed."""
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif isinstance(value, str):
        if value.isprintable() and '"' not in value and "\\" not in value:
            text = f'"{value}"'  # what json.dumps writes for it, without importing json for every object's origin
        else:
            import json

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
        shown = [f"{_show_key(k)} = {show_value(v, depth + 1)}" for k, v in items[:8]] if isinstance(value, dict) \
            else [show_value(v, depth + 1) for v in items[:8]]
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
    return text if re.fullmatch(r"[A-Za-z0-9_-]+", text) else show_value(text, 3)


def toml_syntax_error(path: Path, text: str, message: str) -> str:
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

