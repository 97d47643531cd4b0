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


def _pairs(code: str) -> dict[int, int]:
    """Each bracket's index to its partner's, both ways, for (), {} in one pass (an unmatched one has none)."""
    pairs: dict[int, int] = {}
    stacks: dict[str, list[int]] = {"(": [], "{": []}
    for i, ch in enumerate(code):
        if ch in stacks:
            stacks[ch].append(i)
        elif ch in ")}":
            stack = stacks["(" if ch == ")" else "{"]
            if stack:
                j = stack.pop()
                pairs[i], pairs[j] = j, i
    return pairs


def _statement_end(code: str, start: int, pairs: dict[int, int]) -> int:
    """The end of the statement at `start` (no braces of its own): its `;` outside any bracket, or the end of a
    block that follows an `if (...)` or `else` in it."""
    i = start
    while i < len(code):
        ch = code[i]
        if ch in "({" and i in pairs:
            i = pairs[i]
        elif ch == ";":
            return i + 1
        i += 1
    return len(code)


def _body(code: str, head: re.Match, pairs: dict[int, int]) -> str:
    """The statement a loop header governs: its block, its one statement, or for `do { } while (true);` the
    block before the `while`."""
    opening = code.index("(", head.start())
    after = pairs.get(opening, len(code) - 1) + 1
    start = after
    while start < len(code) and code[start].isspace():
        start += 1
    if code.startswith(";", start) and not head.group(0).startswith("for"):
        end = head.start() - 1
        while end >= 0 and code[end].isspace():
            end -= 1
        return code[pairs[end]:end + 1] if end >= 0 and code[end] == "}" and end in pairs else ""
    if code.startswith("{", start):
        return code[start:pairs.get(start, len(code) - 1) + 1]
    end = _statement_end(code, start, pairs)
    while True:  # `if (a) x; else break;`: the else belongs to the statement
        rest = start = end
        while rest < len(code) and code[rest].isspace():
            rest += 1
        if not re.match(r"else\b", code[rest:rest + 5]):
            return code[after:end]
        end = _statement_end(code, rest + 4, pairs)


def endless_loop(text: str) -> int | None:
    """The 1-based line of the first loop in GLSL `text` that can never end, or None. A name `#define`d to hold
    break, return or discard counts as one of them."""
    code = _blank_comments(text)
    exits = _EXIT
    aliases = re.findall(r"#[ \t]*define[ \t]+(\w+)[^\n]*\b(?:break|return|discard)\b", code)
    if aliases:
        exits = re.compile(r"\b(?:break|return|discard|" + "|".join(map(re.escape, aliases)) + r")\b")
    pairs = _pairs(code)
    for head in _HEAD.finditer(code):
        if not exits.search(_body(code, head, pairs)):
            return code.count("\n", 0, head.start()) + 1
    return None
