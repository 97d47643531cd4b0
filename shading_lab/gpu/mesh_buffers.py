"""Meshes on the GPU: one interleaved position+normal buffer and one index buffer per mesh, kept in a
bounded least-recently-used cache, with the vertex arrays that bind them to programs."""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Hashable, Iterator

import moderngl
import numpy as np

from ..meshes import Mesh

MAX_MESHES = 16


@dataclass
class GpuMesh:
    """A mesh's buffers and its vertex arrays, keyed by whatever the user binds them to (a program)."""

    vbo: moderngl.Buffer
    ibo: moderngl.Buffer
    vaos: dict[Hashable, moderngl.VertexArray] = field(default_factory=dict)

    def release(self) -> None:
        for vao in self.vaos.values():
            vao.release()
        self.vaos.clear()
        self.vbo.release()
        self.ibo.release()


class MeshBuffers:
    """Upload each mesh once; the oldest beyond `capacity` are released (a long session stays flat)."""

    def __init__(self, ctx: moderngl.Context, capacity: int = MAX_MESHES):
        self.ctx, self.capacity = ctx, capacity
        self._entries: OrderedDict[int, tuple[Mesh, GpuMesh]] = OrderedDict()

    def get(self, mesh: Mesh) -> GpuMesh:
        """The mesh's buffers, uploaded on first use. Keyed by identity, and the mesh is kept referenced,
        so a recycled id() cannot hand out another mesh's buffers."""
        entry = self._entries.get(id(mesh))
        if entry is not None and entry[0] is mesh:
            self._entries.move_to_end(id(mesh))
            return entry[1]
        data = np.hstack([mesh.vertices, mesh.normals]).astype("f4")
        gm = GpuMesh(self.ctx.buffer(data.tobytes()), self.ctx.buffer(mesh.faces.astype("i4").tobytes()))
        self._entries[id(mesh)] = (mesh, gm)
        while len(self._entries) > self.capacity:
            _, (_, old) = self._entries.popitem(last=False)
            old.release()
        return gm

    def drop_vaos(self, key: Hashable) -> None:
        """Release the vertex arrays bound under `key` (a program about to be released)."""
        for _, gm in self._entries.values():
            vao = gm.vaos.pop(key, None)
            if vao is not None:
                vao.release()

    def __iter__(self) -> Iterator[GpuMesh]:
        return (gm for _, gm in self._entries.values())

    def __len__(self) -> int:
        return len(self._entries)

    def release(self) -> None:
        for gm in self:
            gm.release()
        self._entries.clear()
