"""The scene as plain, frozen data: render settings, camera, lights, materials and objects.

The defaults written here are the defaults of the scene file format: `schema.py` reads them from these
fields, and a test checks that docs/scenes.md shows the same.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable, Mapping

from ..modes import names as mode_names

RGB = tuple[float, float, float]
Vec3 = tuple[float, float, float]

MODES: tuple[str, ...] = mode_names()
"""The registered shading modes at import (shading_lab/modes.py is the one list; validation asks it afresh)."""
SPECULAR_MODELS: tuple[str, ...] = ("phong", "blinn")
LIGHT_TYPES: tuple[str, ...] = ("directional", "point", "spot")
TERMS: tuple[str, ...] = ("ambient", "diffuse", "specular")
NORMAL_METHODS: tuple[str, ...] = ("face", "average", "area", "angle", "file")
CULL_MODES: tuple[str, ...] = ("auto", "back", "none")


def parse_modes(modes: str | list[str] | tuple[str, ...], every: tuple[str, ...] | None = None,
                known: tuple[str, ...] | None = None) -> list[str]:
    """'all' -> `every` (the four modes); 'gouraud,phong' or ['gouraud', 'phong'] -> those, in that order.

    Raises ValueError with a sentence naming the unknown mode (and the closest known one).
    """
    import difflib

    every = every or mode_names()
    known = known or mode_names()
    if isinstance(modes, str):
        modes = [m.strip() for m in modes.split(",")]
    chosen: list[str] = []
    for m in modes:
        if m == "all":
            chosen += every
        elif m in known:
            chosen.append(m)
        else:
            close = difflib.get_close_matches(str(m), list(known), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ValueError(f"{str(m)!r} is not a shading mode{hint}; one of {', '.join(known)}, a comma-separated "
                             "list of them (gouraud,phong) or 'all' was expected")
    twice = sorted({m for m in chosen if chosen.count(m) > 1})
    if twice:
        raise ValueError(f"{', '.join(map(repr, twice))} {'is' if len(twice) == 1 else 'are'} named more than once "
                         "(directly or through 'all'); each mode once was expected")
    if not chosen:
        raise ValueError(f"no mode was given; one of {', '.join(known)}, a comma-separated list of them or 'all' "
                         "was expected")
    return chosen


@dataclass(frozen=True)
class RenderSettings:
    """How to turn the scene into an image: size, background, shading mode and model variants."""

    size: tuple[int, int] = (640, 480)
    background: RGB = (0.0, 0.0, 0.0)
    mode: str = "phong"
    specular: str = "phong"
    gamma: float | None = None
    terms: tuple[str, ...] = TERMS
    two_sided: bool = False
    cull: str = "auto"


@dataclass(frozen=True)
class Camera:
    """A perspective camera with the gluLookAt / gluPerspective conventions (fov_y in degrees)."""

    position: Vec3 = (0.0, 0.0, 4.0)
    target: Vec3 = (0.0, 0.0, 0.0)
    up: Vec3 = (0.0, 1.0, 0.0)
    fov_y: float = 45.0
    near: float = 0.1
    far: float = 100.0


@dataclass(frozen=True)
class Light:
    """A directional, point or spot light; `color` is the light's intensity I per RGB channel."""

    type: str
    color: RGB = (1.0, 1.0, 1.0)
    direction: Vec3 = (0.0, 0.0, -1.0)
    position: Vec3 = (0.0, 0.0, 0.0)
    attenuation: Vec3 = (1.0, 0.0, 0.0)
    cutoff: float = 30.0
    exponent: float = 0.0


@dataclass(frozen=True)
class Material:
    """The model's coefficients: ka, kd, ks per RGB channel and the Phong exponent p."""

    ka: RGB = (0.1, 0.1, 0.1)
    kd: RGB = (0.7, 0.7, 0.7)
    ks: RGB = (0.3, 0.3, 0.3)
    shininess: float = 32.0


@dataclass(frozen=True)
class SceneObject:
    """A mesh file or a primitive, placed by translate · rotate(XYZ, degrees) · scale."""

    mesh: Path | None = None
    primitive: str | None = None
    params: tuple[tuple[str, Any], ...] = ()
    translate: Vec3 = (0.0, 0.0, 0.0)
    rotate: Vec3 = (0.0, 0.0, 0.0)
    scale: Vec3 = (1.0, 1.0, 1.0)
    normals: str = "average"
    material: Material = field(default_factory=Material)
    name: str = ""
    origin: str = field(default="", compare=False, repr=False)
    """Where the object was written (file, line, key), prefixed to mesh errors found later."""

    @property
    def source_key(self) -> tuple:
        """What identifies this object's triangles and normals (not its placement or material)."""
        return (str(self.mesh) if self.mesh else None, self.primitive, self.params, self.normals)


@dataclass(frozen=True)
class Scene:
    """Everything needed to render one image."""

    render: RenderSettings = field(default_factory=RenderSettings)
    camera: Camera = field(default_factory=Camera)
    ambient: RGB = (0.2, 0.2, 0.2)
    lights: tuple[Light, ...] = ()
    objects: tuple[SceneObject, ...] = ()
    path: Path | None = None
    text: str = field(default="", compare=False, repr=False)
    """The scene file's text, so later messages (`with_values`) can still name the lines of untouched keys."""

    def with_render(self, **changes: Any) -> "Scene":
        """A copy with some render settings replaced (command-line overrides, window toggles); not validated."""
        return replace(self, render=replace(self.render, **changes))

    def with_values(self, values: Mapping[str, Any], origin: Mapping[str, str] | str = "with_values") -> "Scene":
        """A copy with the values at dotted key paths changed, validated by the loader's own rules.

        `scene.with_values({"objects[0].material.shininess": 10, "lights[1].position": [1, 2, 3]})`.
        Values are what TOML would give (numbers, strings, lists, tables). A wrong key, a value out of
        range or an index past the end raises `SceneError` with the loader's message; `origin` says where
        each value came from in that message (a name for all of them, or one per path).
        """
        if _EDITOR is None:
            raise RuntimeError("shading_lab.scene.edit registers the editor; it was not imported")
        return _EDITOR(self, values, origin)


Editor = Callable[[Scene, Mapping[str, Any], "Mapping[str, str] | str"], Scene]
_EDITOR: Editor | None = None


def register_editor(editor: Editor) -> None:
    """Make `Scene.with_values` call `editor` (`scene.edit.with_values`, which registers itself; the package's
    __init__ imports it, so every import of a scene module does). The data class cannot import the editor: it
    validates with the loader that builds scenes (edit -> validate -> model)."""
    global _EDITOR
    _EDITOR = editor
