"""Every key of a scene file, once: its type and range (the check that enforces it), its default and a line of doc.

The validator checks values with these kinds, the did-you-mean lists and "the keys of [render] are"
come from these names, and tests/test_scene_docs.py checks docs/scenes.md against them (every key
documented with its default and range, no key documented that is not here). Rules that tie several
keys together (far beyond near, a light's type deciding its keys, a torus tube thinner than its ring)
are written in validate.py.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import partial
from typing import Any, Callable

from . import checks
from ..modes import names as mode_names
from .limits import MAX_ICO_SUBDIVISIONS, MAX_SIZE, MAX_TESSELLATION
from .model import (CULL_MODES, LIGHT_TYPES, MODES, NORMAL_METHODS, SPECULAR_MODELS, TERMS, Camera, Light, Material,
                    RenderSettings, Scene, SceneObject)


@dataclass(frozen=True, eq=False)
class Kind:
    """A type and range: `check(ctx, key, value)` returns the value to store or raises the loader's message.

    `doc` holds the words docs/scenes.md must write in the key's type column. A kind without a check
    is validated by its table's own rule in validate.py.
    """

    doc: tuple[str, ...]
    check: Callable[..., Any] | None = None


def choice(values: tuple[str, ...], current: Callable[[], tuple[str, ...]] | None = None) -> Kind:
    """One of `values`; with `current`, the choices are asked afresh at each check (the mode registry)."""
    return Kind(tuple(f'"{v}"' for v in values),
                lambda ctx, key, value: checks.check_choice(ctx, key, value, current() if current else values))


def integer(lo: int, hi: int) -> Kind:
    return Kind((f"{lo}…{hi}",), lambda ctx, key, value: checks.check_integer(ctx, key, value, lo, hi))


def between(lo: float, hi: float, strict: bool, what: str) -> Kind:
    doc = f"strictly between {lo:g} and {hi:g}" if strict else f"{lo:g}…{hi:g}"
    return Kind((doc,), partial(checks.check_between, lo=lo, hi=hi, strict=strict, what=what))


NUMBER = Kind(("number",), checks.check_number)
POSITIVE = Kind(("positive",), checks.check_positive)
NONNEGATIVE = Kind(("0 or more",), checks.check_nonnegative)
VECTOR = Kind(("vector",), checks.check_vec3)
ANGLES = Kind(("three angles",), checks.check_angles)
DIRECTION = Kind(("non-zero vector",), checks.check_direction)
COLOUR = Kind(("colour",), checks.check_color)
BOOL = Kind(("true", "false"), checks.check_bool)
STRING = Kind(("string",), checks.check_string)
SIZE = Kind((f"integers 1…{MAX_SIZE}",), checks.check_size)
TERM_LIST = Kind(tuple(f'"{t}"' for t in TERMS), checks.check_terms)
ATTENUATION = Kind(("each 0 or more", "not all 0"), checks.check_attenuation)
SCALE = Kind(("no factor 0",), checks.check_scale)
PLANE_SIZE = Kind(("positive", "[width, depth]"), checks.check_plane_size)
MESH = Kind(("string",))
TABLE = Kind(("table",))

REQUIRED = object()
"""The default of a key that must be written (a light's type)."""
FROM_MODEL = object()
"""A key whose default is its table dataclass's field default."""


@dataclass(frozen=True, eq=False)
class Key:
    """One key of a table: its name, kind, a line of doc, and (where the table's dataclass has none) a default."""

    name: str
    kind: Kind
    doc: str
    default: Any = FROM_MODEL
    doc_default: str | None = None
    """How docs/scenes.md writes a default that is not a TOML value ("none", "all three", "—")."""
    types: tuple[str, ...] = ()
    """For lights: the light types that have this key."""


@dataclass(frozen=True, eq=False)
class Table:
    """A table of the scene file and the dataclass whose field defaults are its keys' defaults.

    Tables, keys and kinds are this module's constants and compare by identity (`eq=False`)."""

    name: str
    written: str
    keys: tuple[Key, ...]
    model: type | None = None

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(k.name for k in self.keys)

    def key(self, name: str) -> Key:
        return next(k for k in self.keys if k.name == name)

    def default(self, name: str) -> Any:
        """The key's default: its own, else its dataclass field's; `dataclasses.MISSING` where there is none."""
        key = self.key(name)
        if key.default is not FROM_MODEL or self.model is None:
            return key.default
        return field_default(self.model, name)


def field_default(model: type, name: str) -> Any:
    """The default of a dataclass field (calling its factory), or `dataclasses.MISSING`."""
    found = {f.name: f for f in dataclasses.fields(model)}.get(name)
    if found is None:
        return dataclasses.MISSING
    return found.default_factory() if found.default_factory is not dataclasses.MISSING else found.default


RENDER = Table("render", "[render]", (
    Key("size", SIZE, "image size in pixels"),
    Key("background", COLOUR, "the clear colour behind the objects"),
    Key("mode", choice(MODES, mode_names), "where the illumination model is evaluated"),
    Key("specular", choice(SPECULAR_MODELS), "the specular term: reflection vector (phong) or half vector (blinn)"),
    Key("gamma", POSITIVE, "PNG encoding exponent; left out for classic OpenGL output", doc_default="none"),
    Key("terms", TERM_LIST, "which terms of the model are computed", doc_default="all three"),
    Key("two_sided", BOOL, "shade back faces with the normal flipped"),
    Key("cull", choice(CULL_MODES), "back-face culling"),
), RenderSettings)

CAMERA = Table("camera", "[camera]", (
    Key("position", VECTOR, "the eye point"),
    Key("target", VECTOR, "the point looked at"),
    Key("up", VECTOR, "which way is up"),
    Key("fov_y", between(0, 180, True, "a vertical field of view in degrees"), "vertical field of view in degrees"),
    Key("near", POSITIVE, "distance to the near clipping plane"),
    Key("far", POSITIVE, "distance to the far clipping plane, beyond near"),
), Camera)

AMBIENT = Table("ambient", "[ambient]", (
    Key("color", COLOUR, "Ia, the ambient light", default=field_default(Scene, "ambient")),
))

_POINT = ("point", "spot")
LIGHTS = Table("lights", "[[lights]]", (
    Key("type", choice(LIGHT_TYPES), "directional, point or spot", default=REQUIRED, doc_default="(required)",
        types=LIGHT_TYPES),
    Key("color", COLOUR, "intensity I per channel", types=LIGHT_TYPES),
    Key("direction", DIRECTION, "the direction the light travels (a spot's axis)", types=("directional", "spot")),
    Key("position", VECTOR, "where the light is", types=_POINT),
    Key("attenuation", ATTENUATION, "[kc, kl, kq] of 1/(kc + kl·d + kq·d²)", types=_POINT),
    Key("cutoff", between(0, 90, False, "a cone half-angle in degrees"), "the cone's half-angle in degrees",
        types=("spot",)),
    Key("exponent", NONNEGATIVE, "fall-off towards the cone's edge", types=("spot",)),
), Light)

MATERIAL = Table("material", "[objects.material]", (
    Key("ka", COLOUR, "ambient reflection coefficient"),
    Key("kd", COLOUR, "diffuse reflection coefficient"),
    Key("ks", COLOUR, "specular reflection coefficient"),
    Key("shininess", NONNEGATIVE, "the Phong exponent p"),
), Material)

PRIMITIVE_PARAMS: dict[str, tuple[Key, ...]] = {
    "icosphere": (Key("subdivisions", integer(0, MAX_ICO_SUBDIVISIONS), "splits of each face in four", default=3),
                  Key("radius", POSITIVE, "", default=1.0)),
    "uv_sphere": (Key("segments", integer(3, MAX_TESSELLATION), "divisions around Y", default=32),
                  Key("rings", integer(2, MAX_TESSELLATION), "divisions from pole to pole", default=16),
                  Key("radius", POSITIVE, "", default=1.0)),
    "cube": (Key("size", POSITIVE, "side length", default=2.0),),
    "plane": (Key("size", PLANE_SIZE, "side length, or [width, depth]", default=2.0),
              Key("subdivisions", integer(1, MAX_TESSELLATION), "quads along each side", default=1)),
    "torus": (Key("major_radius", POSITIVE, "radius of the ring", default=1.0),
              Key("minor_radius", POSITIVE, "radius of the tube, less than major_radius", default=0.35),
              Key("major_segments", integer(3, MAX_TESSELLATION), "divisions around the ring", default=48),
              Key("minor_segments", integer(3, MAX_TESSELLATION), "divisions around the tube", default=24)),
    "teapot": (Key("subdivisions", integer(2, MAX_TESSELLATION), "segments along each patch edge", default=8),),
}
PRIMITIVES: dict[str, dict[str, Any]] = {prim: {k.name: k.default for k in keys}
                                         for prim, keys in PRIMITIVE_PARAMS.items()}
PARAM_KEYS: tuple[str, ...] = tuple(dict.fromkeys(k for params in PRIMITIVES.values() for k in params))

OBJECTS = Table("objects", "[[objects]]", (
    Key("mesh", MESH, "a mesh file, relative to the scene file", doc_default="—"),
    Key("primitive", choice(tuple(PRIMITIVES)), "a built-in shape", doc_default="—"),
    Key("translate", VECTOR, "translation"),
    Key("rotate", ANGLES, "rotations about X, Y, Z in degrees"),
    Key("scale", SCALE, "per-axis scale", doc_default="1"),
    Key("normals", choice(NORMAL_METHODS), "which vertex normals Gouraud and Phong use"),
    Key("name", STRING, "a label for messages and the window"),
    Key("material", TABLE, "the [objects.material] table", doc_default="(below)"),
), SceneObject)

TABLES: tuple[Table, ...] = (RENDER, CAMERA, AMBIENT, LIGHTS, OBJECTS)
"""The top level of a scene file, in the order the docs describe it ([objects.material] lies in [[objects]])."""
TOP_KEYS: tuple[str, ...] = tuple(t.name for t in TABLES)


def light_keys(kind: str) -> tuple[str, ...]:
    """The keys a light of this type may have."""
    return tuple(k.name for k in LIGHTS.keys if kind in k.types)


HOMES: dict[str, tuple[str, ...]] = {
    RENDER.written: RENDER.names, CAMERA.written: CAMERA.names, AMBIENT.written: AMBIENT.names,
    LIGHTS.written: LIGHTS.names, OBJECTS.written: OBJECTS.names + PARAM_KEYS, MATERIAL.written: MATERIAL.names,
}
"""Which table each key belongs in, for "'fov_y' belongs in [camera]"."""
