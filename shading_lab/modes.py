"""The shading modes, one registry entry each: everything the lab knows about a mode lives in its `Mode`.

A mode decides where the illumination model is evaluated (per face, per vertex, per pixel), never
what it computes. Its entry names the GLSL files of its program, the vertex layout they read, whether
the program lights anything, the point where the NumPy reference evaluates the model, the normals
the window's overlay shows, its key and the words the CLI, the window and the plots use. Every
module reads the entry through `mode()` and `names()` at call time, so adding a mode is one entry
here plus its GLSL files (docs/architecture.md, "Adding a mode").

Nothing heavy is imported (no NumPy, no GL): the scene loader and argparse read this module too.
"""

from __future__ import annotations

from dataclasses import dataclass, field

POSITION = "position"
"""Vertex layout: positions only (an unlit mode reads nothing else)."""
POSITION_NORMAL = "position+normal"
"""Vertex layout: position and the mesh's vertex normal, bound where the program declares `in_normal` (the lab's
flat program does not: it computes its face normal, but a shader folder's flat.vert may read the vertex normal,
as exercise 06 offers it)."""
LAYOUTS: tuple[str, ...] = (POSITION, POSITION_NORMAL)

EVALUATION_POINTS: tuple[str, ...] = ("object", "face", "vertex", "pixel")
"""Where the NumPy reference evaluates a mode: once per object (an unlit constant), at each face's
centroid with its face normal, at each vertex then interpolated, or at each pixel."""
OVERLAY_NORMALS: tuple[str, ...] = ("face", "vertex")


@dataclass(frozen=True)
class Mode:
    """One shading mode and everything that depends on which mode it is."""

    name: str
    term: str
    """How prose names it: 'flat', 'Gouraud' (the label is this, capitalized)."""
    key: str
    """The window's key for it, as glfw names it without `KEY_` ("1")."""
    description: str
    """What it does, in one line, for the key table."""
    stages: dict[str, str] = field(hash=False)
    """GLSL stage ("vertex", "geometry", "fragment") → file name in the shader folder."""
    layout: str
    """POSITION or POSITION_NORMAL: the attributes its vertex stage reads."""
    lit: bool
    """False: the program uses only the ambient term (no lights, no diffuse, no specular)."""
    evaluated_at: str | None
    """One of EVALUATION_POINTS for the NumPy reference, or None: the reference (and `compare`) cannot do it."""
    overlay_normals: str
    """Which normals the window's N overlay draws: "face" or "vertex"."""
    marker: str = "o"
    """matplotlib marker of its curve in the error-vs-time plot."""
    color: str = "#444444"
    """matplotlib colour of its curve in the error-vs-time plot."""

    def __post_init__(self) -> None:
        if self.layout not in LAYOUTS:
            raise ValueError(f"mode {self.name!r}: layout {self.layout!r} is not one of {LAYOUTS}")
        if self.evaluated_at is not None and self.evaluated_at not in EVALUATION_POINTS:
            raise ValueError(f"mode {self.name!r}: evaluated_at {self.evaluated_at!r} is not one of "
                             f"{EVALUATION_POINTS} or None")
        if self.overlay_normals not in OVERLAY_NORMALS:
            raise ValueError(f"mode {self.name!r}: overlay_normals {self.overlay_normals!r} is not one of "
                             f"{OVERLAY_NORMALS}")
        if "vertex" not in self.stages or "fragment" not in self.stages:
            raise ValueError(f"mode {self.name!r}: a program needs a vertex and a fragment stage, not {self.stages}")

    @property
    def label(self) -> str:
        """Panel caption: 'Flat', 'Gouraud'."""
        return self.term[:1].upper() + self.term[1:]

    @property
    def key_help(self) -> str:
        return f"{self.term} mode: {self.description}"


REGISTRY: tuple[Mode, ...] = (
    Mode("ambient", "ambient", "1", "ka·Ia only",
         {"vertex": "ambient.vert", "fragment": "ambient.frag"},
         layout=POSITION, lit=False, evaluated_at="object", overlay_normals="vertex", marker="D", color="#666666"),
    Mode("flat", "flat", "2", "lit once per triangle, at its centroid, with its face normal",
         {"vertex": "flat.vert", "geometry": "flat.geom", "fragment": "flat.frag"},
         layout=POSITION_NORMAL, lit=True, evaluated_at="face", overlay_normals="face", marker="s", color="#d95f02"),
    Mode("gouraud", "Gouraud", "3", "lit per vertex, colours interpolated",
         {"vertex": "gouraud.vert", "fragment": "gouraud.frag"},
         layout=POSITION_NORMAL, lit=True, evaluated_at="vertex", overlay_normals="vertex", marker="^",
         color="#1b9e77"),
    Mode("phong", "Phong", "4", "normals interpolated, lit per pixel",
         {"vertex": "phong.vert", "fragment": "phong.frag"},
         layout=POSITION_NORMAL, lit=True, evaluated_at="pixel", overlay_normals="vertex", marker="o",
         color="#7570b3"),
)
"""The modes in the order the lab shows them (CLI `--mode all`, the window's Tab and comparison grid)."""


def names() -> tuple[str, ...]:
    """Every mode's name, in registry order."""
    return tuple(m.name for m in REGISTRY)


def mode(name: str) -> Mode:
    """The entry of a mode; an unknown name is a programming error (user input is checked by argparse or
    the scene loader before it gets here)."""
    for m in REGISTRY:
        if m.name == name:
            return m
    raise ValueError(f"unknown mode {name!r}; known: {', '.join(names())}")


def lit_names() -> tuple[str, ...]:
    """The modes that evaluate the illumination model (what the error-vs-time sweep compares)."""
    return tuple(m.name for m in REGISTRY if m.lit)


def reference_names() -> tuple[str, ...]:
    """The modes the NumPy reference (and so `compare`) can render."""
    return tuple(m.name for m in REGISTRY if m.evaluated_at is not None)


def stage_files() -> frozenset[str]:
    """Every GLSL file some mode's program is made of: what a shader folder must hold."""
    return frozenset(f for m in REGISTRY for f in m.stages.values())
