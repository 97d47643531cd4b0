"""The std140 layout of the uniform blocks in shaders/blocks.glsl and shaders/lighting.glsl, declared once.

Every member is a vec4, a mat4 or a trailing float, so std140 places them at multiples of 16 bytes;
`layout()` computes the offsets from the declarations and tests compare them with what GL reports.
Plain Python (no NumPy, no GL), so the scene loader can bound the light count from the same numbers.
"""

from __future__ import annotations

_SIZES = {"float": 4, "vec4": 16, "mat4": 64}
_ALIGN = {"float": 4, "vec4": 16, "mat4": 16}

CAMERA = (("projection", "mat4"),)
OBJECT = (("modelview", "mat4"), ("normal_matrix", "mat4"), ("material_ka", "vec4"),
          ("material_kd", "vec4"), ("material_ks", "vec4"), ("shininess", "float"))
LIGHTS_HEADER = (("ambient_light", "vec4"),)
DIRECTIONAL_LIGHT = (("to_light", "vec4"), ("color", "vec4"))
POINT_LIGHT = (("position", "vec4"), ("color", "vec4"), ("attenuation", "vec4"))
SPOT_LIGHT = (("position", "vec4"), ("color", "vec4"), ("attenuation", "vec4"), ("axis", "vec4"), ("cone", "vec4"))
LIGHT_MEMBERS = {"directional": DIRECTIONAL_LIGHT, "point": POINT_LIGHT, "spot": SPOT_LIGHT}

MAX_UNIFORM_BLOCK_BYTES = 16384
"""The uniform block size every OpenGL 3.3 implementation must support (GL_MAX_UNIFORM_BLOCK_SIZE ≥ 16384)."""


def layout(members: tuple[tuple[str, str], ...]) -> tuple[dict[str, int], int]:
    """std140 offsets of the members and the block size (rounded up to a multiple of 16)."""
    offsets, at = {}, 0
    for name, kind in members:
        at = -(-at // _ALIGN[kind]) * _ALIGN[kind]
        offsets[name] = at
        at += _SIZES[kind]
    return offsets, -(-at // 16) * 16


LIGHTS_HEADER_BYTES = layout(LIGHTS_HEADER)[1]
"""The Lights block's ambient colour, before the arrays of lights."""
LIGHT_BLOCK_BYTES = {kind: layout(members)[1] for kind, members in LIGHT_MEMBERS.items()}
"""std140 size of each light in the shaders' Lights block."""
