"""Scenes as plain data: camera, lights, materials, objects and render settings, loaded from TOML.

Nothing here knows about OpenGL or rendering. Loading validates every key and value and raises
`SceneError` with one paragraph naming the file, the key (and line), the value as written and what
was expected; nothing in a scene file is ever executed or evaluated.

    model.py       the frozen dataclasses (their defaults are the file format's)
    schema.py      every key once: kind (type and range), default, doc
    checks.py      checks of single values, with the loader's messages
    validate.py    parse_scene: tables and the rules that tie keys together
    load.py        load_scene: read, tomllib, validate
    edit.py        Scene.with_values: change values by key path, validated again
    toml_lines.py  the line of each key, values shown as TOML writes them
    context.py     where a value came from, errors and SceneWarnings that name it
    limits.py      the numeric bounds and why
"""

from __future__ import annotations

from .checks import MESH_FORMATS
from .edit import with_values
from ..shader_abi import LIGHT_BLOCK_BYTES, MAX_UNIFORM_BLOCK_BYTES
from .limits import (MAX_DEPTH_RATIO, MAX_ICO_SUBDIVISIONS, MAX_MAGNITUDE, MAX_NESTING, MAX_SIZE, MAX_TESSELLATION,
                     MAX_TRIANGLES, MIN_MAGNITUDE, MIN_POSITIVE)
from .load import load_scene
from .model import (CULL_MODES, LIGHT_TYPES, MODES, NORMAL_METHODS, RGB, SPECULAR_MODELS, TERMS, Camera, Light,
                    Material, RenderSettings, Scene, SceneObject, Vec3, parse_modes)
from .schema import PRIMITIVES
from .validate import parse_scene

__all__ = ["CULL_MODES", "LIGHT_BLOCK_BYTES", "LIGHT_TYPES", "MAX_DEPTH_RATIO", "MAX_ICO_SUBDIVISIONS",
           "MAX_MAGNITUDE", "MAX_NESTING", "MAX_SIZE", "MAX_TESSELLATION", "MAX_TRIANGLES", "MAX_UNIFORM_BLOCK_BYTES",
           "MESH_FORMATS", "MIN_MAGNITUDE", "MIN_POSITIVE", "MODES", "NORMAL_METHODS", "PRIMITIVES", "RGB",
           "SPECULAR_MODELS", "TERMS", "Camera", "Light", "Material", "RenderSettings", "Scene", "SceneObject", "Vec3",
           "load_scene", "parse_modes", "parse_scene", "with_values"]
