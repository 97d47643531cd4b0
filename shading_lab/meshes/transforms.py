"""An object's placement as float64 column-vector matrices: model matrix and normal matrix."""

from __future__ import annotations

import math

import numpy as np

from ..scene import SceneObject


def model_matrix(obj: SceneObject) -> np.ndarray:
    """M = T · Rz · Ry · Rx · S: scale, then rotate about X, Y, Z (degrees), then translate."""
    rx, ry, rz = (math.radians(a) for a in obj.rotate)
    cx, sx, cy, sy, cz, sz = math.cos(rx), math.sin(rx), math.cos(ry), math.sin(ry), math.cos(rz), math.sin(rz)
    Rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    Ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    Rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    m = np.eye(4)
    m[:3, :3] = Rz @ Ry @ Rx @ np.diag(obj.scale)
    m[:3, 3] = obj.translate
    return m


def normal_matrix(modelview: np.ndarray) -> np.ndarray:
    """The inverse transpose of the upper 3×3, which keeps normals perpendicular under non-uniform scale."""
    return np.linalg.inv(modelview[:3, :3]).T
