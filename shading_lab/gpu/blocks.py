"""Packing of the uniform blocks whose std140 layout `shader_abi.py` declares, and the one way the lab writes a
per-draw buffer."""

from __future__ import annotations

import functools

import moderngl
import numpy as np

from ..draw_list import DrawItem, EyeLight, DrawList
from ..shader_abi import CAMERA, DIRECTIONAL_LIGHT, LIGHTS_HEADER, OBJECT, POINT_LIGHT, SPOT_LIGHT, layout


def write_fresh(buffer: moderngl.Buffer, data: bytes) -> None:
    """Write `data` into new storage for `buffer` (glBufferData, then the bytes): a draw still queued keeps the old
    contents, and the write does not wait for it. Overwriting storage a queued draw reads makes llvmpipe finish
    every queued draw first, so a frame of several passes would run one pass at a time with Python in between."""
    buffer.orphan(max(len(data), buffer.size))
    buffer.write(data)


def pack_block(members: tuple[tuple[str, str], ...], values: dict[str, np.ndarray | float]) -> bytes:
    offsets, size = layout(members)
    buf = np.zeros(size // 4, np.float32)
    for name, kind in members:
        at = offsets[name] // 4
        v = np.asarray(values[name], np.float64)
        if kind == "mat4":
            buf[at:at + 16] = v.T.reshape(-1)
        elif kind == "vec4":
            flat = v.reshape(-1)
            buf[at:at + len(flat)] = flat
        else:
            buf[at] = float(v)
    return buf.tobytes()


def pack_camera(projection: np.ndarray) -> bytes:
    return pack_block(CAMERA, {"projection": projection})


_MATRICES_BYTES = layout(OBJECT)[0]["material_ka"]
"""The Object block's two matrices come first; the material after them changes with the scene, not the camera."""


@functools.lru_cache(maxsize=256)
def _material_bytes(m) -> bytes:
    return pack_block(OBJECT, {"modelview": np.eye(4), "normal_matrix": np.eye(4), "material_ka": m.ka,
                               "material_kd": m.kd, "material_ks": m.ks, "shininess": m.shininess})[_MATRICES_BYTES:]


def pack_object(item: DrawItem) -> bytes:
    """The Object block: model-view and normal matrices (column-major), then the material (packed once per
    material: a frame in which only the camera moved packs the two matrices only)."""
    head = np.zeros((2, 4, 4), np.float32)
    head[0] = item.modelview.T
    head[1, :3, :3] = item.normal_matrix.T
    head[1, 3, 3] = 1.0
    return head.tobytes() + _material_bytes(item.material)


def _light_values(light: EyeLight) -> dict[str, np.ndarray]:
    return {"to_light": light.to_light, "color": light.color, "position": light.position,
            "attenuation": light.attenuation, "axis": light.axis,
            "cone": np.array([light.cos_cutoff, light.exponent, light.cutoff])}


def pack_lights(draw_list: DrawList) -> bytes:
    """The Lights block: ambient, then the arrays of each light type in the scene's order."""
    parts = [pack_block(LIGHTS_HEADER, {"ambient_light": draw_list.ambient})]
    for kind, members in (("directional", DIRECTIONAL_LIGHT), ("point", POINT_LIGHT), ("spot", SPOT_LIGHT)):
        parts += [pack_block(members, _light_values(l)) for l in draw_list.lights if l.type == kind]
    return b"".join(parts)
