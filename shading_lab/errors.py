"""The one error type for user mistakes: caught once by the CLI and printed as a paragraph.

Messages quote what a user's files hold (file names, keys, values), and a crafted file may hold control
characters: an escape sequence can clear a terminal or forge a second "error:" line, a bidi override can
reorder what is shown. Every message and warning is therefore made printable when it is created
(`printable`): such characters are shown as Python writes them in a string (`\x1b`, `\n`, `\u202e`).
"""

from __future__ import annotations

import textwrap


def _escaped(char: str) -> str:
    code = ord(char)
    if char in "\n\r\t":
        return repr(char)[1:-1]
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}" if code < 0x10000 else f"\\U{code:08x}"


def printable(text: str, keep: str = "") -> str:
    """`text` with every character Python does not call printable (controls, format and bidi characters, line
    and paragraph separators, surrogates, unassigned code points) escaped, except those in `keep`."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() or c in keep else _escaped(c) for c in text)


def format_error(exc: BaseException) -> str:
    """One paragraph; multi-line messages (compiler logs) keep their lines after the first."""
    text = str(exc).strip()
    head, _, rest = text.partition("\n")
    para = textwrap.fill("shading-lab: error: " + " ".join(head.split()), width=100, break_on_hyphens=False,
                         break_long_words=False)
    return para + ("\n" + rest if rest else "")


class LabError(Exception):
    """A mistake in the user's input or environment (scene, mesh, shader, GL stack), with a readable message.

    The message is made `printable` (one line: a newline in it is shown as `\n`); a subclass whose messages
    have several lines by design (compiler logs) sets `multiline`.
    """

    multiline = False

    def __init__(self, *args: object):
        if args and isinstance(args[0], str):
            args = (printable(args[0], "\n\t" if self.multiline else ""), *args[1:])
        super().__init__(*args)


class SceneError(LabError):
    """A scene file that cannot be used as written."""


class MeshError(LabError):
    """A mesh file or primitive that cannot be turned into triangles."""


class ShaderError(LabError):
    """GLSL that does not compile or link, with the message mapped to file:line."""

    multiline = True


class ExerciseError(LabError):
    """An exercise folder, exercise.toml or catalogue.toml that cannot be used as written (a teacher's mistake)."""


class ArgumentError(LabError, ValueError):
    """A Python API argument of the wrong type or out of range (`render(size=(0, 0))`, `specular="nope"`)."""


class BudgetError(LabError):
    """A request that would need more memory or triangles than the lab allows itself (`shading_lab.budget`)."""


class ContextError(LabError):
    """No usable OpenGL 3.3 context (EGL, OSMesa or a window)."""


class ForkError(ContextError):
    """A GL context or driver used in a process forked after the driver had started (it would hang)."""


class LabWarning(UserWarning):
    """Something the user should hear about while the work goes on; the CLI prints it as `shading-lab: PREFIX: …`."""

    prefix = "warning"

    def __init__(self, *args: object):
        if args and isinstance(args[0], str):
            args = (printable(args[0]), *args[1:])
        super().__init__(*args)


class MeshWarning(LabWarning):
    """A mesh that cannot be drawn as asked and is drawn another way (e.g. `normals = "file"` on a file without)."""


class MeshReport(LabWarning):
    """A mesh's hygiene report, told once per mesh when it holds news (what was repaired or looks suspicious)."""

    prefix = "mesh hygiene"


class SceneWarning(LabWarning):
    """A scene that loads but may not show what was meant (a coefficient above 1, no objects, ...).

    The message is one sentence naming the file, line and key ("FILE, line N: key 'K': ...").
    """


class PixelWarning(LabWarning):
    """An image that holds NaN or Inf pixels (an edited shader, a user's arithmetic): `nonfinite.warn`."""
