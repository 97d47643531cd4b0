"""What Python and the shaders agree on, declared once: the std140 members of every uniform block in shaders/ and
the binding point of each block.

Every member is a vec4, a mat4 or a trailing float, so std140 places them at multiples of 16 bytes;
`layout()` computes the offsets from the declarations and tests compare them with what GL reports.
Plain Python (no NumPy, no GL), so the scene loader bounds the light count from the same numbers the renderer
packs, and the GPU code, the error view and the window all take their binding points from `BINDINGS`.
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
SURFACE = (("eye_to_object", "mat4"), ("inverse_projection", "mat4"), ("viewport", "vec4"), ("shape", "vec4"),
           ("limits", "vec4"))
"""exact.frag's Surface block: one exact surface's transforms, the viewport, its shape and its bounds."""
ERROR_VIEW = (("settings", "vec4"), ("background_color", "vec4"), ("mode_only_color", "vec4"),
              ("target_only_color", "vec4"))
"""error_pixel.glsl's ErrorView block: the colour scale's top, 1/gamma, the sentinel, the tile; the flat colours."""
PANEL = (("pixels_to_clip", "mat4"),)
"""panel.vert's Panel block: window pixels to clip space, for Dear ImGui's draw lists."""
PLACEMENT = (("texels", "vec4"),)
"""panel_image.frag's Placement block: the texel at the viewport's corner and the viewport's size."""

BINDINGS: dict[str, int] = {"Camera": 0, "Object": 1, "Lights": 2, "Surface": 3, "ErrorView": 4, "Panel": 5,
                            "Placement": 6}
"""The uniform-buffer binding point of each block, by the block's name in GLSL: one number per block, so that two
programs drawn in one frame never read each other's buffers."""
CAMERA_BINDING = BINDINGS["Camera"]
OBJECT_BINDING = BINDINGS["Object"]
LIGHTS_BINDING = BINDINGS["Lights"]
SURFACE_BINDING = BINDINGS["Surface"]
ERROR_VIEW_BINDING = BINDINGS["ErrorView"]
PANEL_BINDING = BINDINGS["Panel"]
PLACEMENT_BINDING = BINDINGS["Placement"]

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
