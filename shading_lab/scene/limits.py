"""The bounds a scene's numbers must respect, each with the reason for its value."""

from __future__ import annotations

MAX_MAGNITUDE = 1e15
"""No number in a scene may be larger in magnitude: squared distances stay finite in float32 (< 3.4e38)."""
MIN_MAGNITUDE = 1e-30
"""Numbers smaller in magnitude are read as 0: float32 cannot use them, and their squares would underflow."""
MIN_POSITIVE = 1e-15
"""The smallest value of a quantity that must be positive (near, far, gamma, sizes, radii, |scale|)."""
MAX_TRIANGLES = 2_000_000
"""The most triangles one primitive may be tessellated into."""
MAX_SCENE_TRIANGLES = 4_000_000
"""The most triangles a scene may draw, summed over its objects (an object drawn twice counts twice), primitives
and mesh files alike: building a mesh peaks near 400 bytes per triangle, so two of the largest primitives."""
MAX_OBJECTS = 10_000
"""The most objects a scene may hold: each is a draw call and a mesh the caches must keep for one command."""
MAX_DEPTH_RATIO = 1e6
"""far/near beyond this draws a warning: a 24-bit depth buffer can no longer separate close surfaces."""
DEPTH_BUFFER_BITS = 24
"""The depth buffer's precision (moderngl's depth renderbuffer, 24-bit unsigned normalized)."""
MIN_DEPTH_STEPS = 16
"""Depth steps (2^-24 each) the viewed point must keep below the cleared depth 1.0. A surface at distance d
has window depth 1 - (near/d)(far - d)/(far - near); with near/d below 2^-24 it rounds to 1.0, fails the LESS
test and vanishes (`near = 1e-8` drew an empty image). 16 steps leave room for float32's rounding of z/w
(about one step) and keep 8 for surfaces at twice the distance."""
MAX_VIEW_NEAR_RATIO = 2 ** DEPTH_BUFFER_BITS // MIN_DEPTH_STEPS
"""|target - position| / near (the target's distance capped at far) beyond this is refused: 2^20 = 1,048,576."""
MAX_NESTING = 64
"""Arrays and inline tables nested deeper than this are refused before the TOML parser recurses."""
MAX_SCENE_BYTES = 1 << 20
"""The largest scene file (1 MiB): scenes are a few KB, and a thousand objects take about 100 KB."""
MAX_MESH_BYTES = 256 << 20
"""The largest mesh file, and the largest file a mesh pulls in (a glTF buffer): 256 MiB, about 2 million
triangles in binary form (MAX_TRIANGLES), a quarter of that as OBJ text; trimesh needs several times the
file's size in memory while it reads."""
MAX_KEY_PARTS = 16
"""The most parts of one dotted key or table header (a scene needs 3: `objects.material.kd`); tomllib's
memory grows with the square of the parts (40,000 parts took 2.7 GB)."""
MAX_STRING_CHARS = 4096
"""The longest string (a mesh path is the longest a scene needs: PATH_MAX is 4096 bytes)."""
MAX_ARRAY_ITEMS = 4096
"""The most items of one array (a vector has 3; an inline array of objects may have some thousands)."""
MAX_VALUE_CHARS = 100
"""The longest number, boolean or date as written: a float needs 17 significant digits; Python refuses to
read integers of more than 4300 digits, and nothing in a scene may pass 1e15."""
MAX_TESSELLATION = 4096
"""The most segments, rings or subdivisions along one direction of a primitive."""
MAX_ICO_SUBDIVISIONS = 8
"""20·4⁸ = 1.3 million triangles; one more level would pass MAX_TRIANGLES."""
MAX_SIZE = 16384
"""The largest image side; the renderer also checks the GL implementation's own limits."""
