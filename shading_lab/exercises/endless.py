"""Loops a student's GLSL can never leave: refused before anything is compiled.

A GPU hangs on `while (true) {}` until the driver resets it; llvmpipe instead stops every loop after 65,535
iterations and goes on, so on this machine such a submission would be graded on what comes out (often full
marks for a check: the loop changed nothing). Neither is a grade for the code, so a loop whose condition is
the constant true (`while (true)`, `while (1)`, `for (...; ; ...)`, `do ... while (true)`) and whose body
holds no `break`, `return` or `discard` is refused. A loop that ends only by chance (a condition that never
turns false) cannot be told from one that ends, and is left to the grading child's time limit.
"""

from __future__ import annotations

import re

_COMMENT = re.compile(r"//[^\n]*|/\*.*?(\*/|\Z)", re.S)
_ALWAYS = r"\s*(?:true|1u?|!\s*false)?\s*"
_HEAD = re.compile(rf"\b(?:while\s*\(({_ALWAYS})\)|for\s*\([^;()]*;({_ALWAYS});)")
_EXIT = re.compile(r"\b(?:break|return|discard)\b")


def _blank_comments(text: str) -> str:
    """`text` with each comment replaced by spaces (its newlines kept), so offsets and line numbers stay."""
    return _COMMENT.sub(lambda m: re.sub(r"[^\n]", " ", m.group(0)), text)


def _closing(text: str, start: int, opening: str, closing: str) -> int:
    """The index of the bracket that closes the one at `start` (or the end of the text)."""
    depth = 0
    for i in range(start, len(text)):
        if text[i] == opening:
            depth += 1
        elif text[i] == closing:
            depth -= 1
            if depth == 0:
                return i
    return len(text)


def _opening(text: str, end: int) -> int:
    """The index of the `{` that the `}` at `end` closes (or 0)."""
    depth = 0
    for i in range(end, -1, -1):
        if text[i] == "}":
            depth += 1
        elif text[i] == "{":
            depth -= 1
            if depth == 0:
                return i
    return 0


def _body(code: str, head: re.Match) -> str:
    """The statement a loop header governs: its block, its one statement, or for `do { } while (true);` the
    block before the `while`."""
    if head.group(0).startswith("for"):
        after = _closing(code, code.index("(", head.start()), "(", ")") + 1
    else:
        after = head.end()
    rest = code[after:].lstrip()
    start = len(code) - len(rest)
    if rest.startswith(";") and not head.group(0).startswith("for"):
        before = code[:head.start()].rstrip()
        if before.endswith("}"):
            return code[_opening(code, len(before) - 1):len(before)]
        return ""
    if rest.startswith("{"):
        return code[start:_closing(code, start, "{", "}") + 1]
    end = code.find(";", start)
    return code[start:end + 1 if end >= 0 else len(code)]


def endless_loop(text: str) -> int | None:
    """The 1-based line of the first loop in GLSL `text` that can never end, or None."""
    code = _blank_comments(text)
    for head in _HEAD.finditer(code):
        if not _EXIT.search(_body(code, head)):
            return code.count("\n", 0, head.start()) + 1
    return None
