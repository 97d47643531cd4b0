"""Meshes on the GPU: one interleaved position+normal buffer and one index buffer per mesh, with the vertex arrays
that bind them to programs, kept up to a bound in bytes.

A mesh used in the current frame (since the last `begin_frame()`) is never released, so a frame of many distinct
meshes uploads each once, however many there are; beyond `max_bytes` the least recently used of the others go,
and so do the buffers of a mesh nothing else holds any more (the geometry cache dropped it).
"""

from __future__ import annotations

import weakref
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Hashable, Iterator

import moderngl
import numpy as np

from ..meshes import Mesh

MAX_MESH_BYTES = 512 * 2**20
"""GPU bytes of mesh buffers kept between frames (a frame keeps all it uses, whatever they add up to)."""


@dataclass(eq=False)
class GpuMesh:
    """A mesh's buffers and its vertex arrays, keyed by whatever the user binds them to (a program); compared by
    identity, as the GL objects it holds are."""

    vbo: moderngl.Buffer
    ibo: moderngl.Buffer
    vaos: dict[Hashable, moderngl.VertexArray] = field(default_factory=dict)
    nbytes: int = 0
    frame: int = 0

    def release(self) -> None:
        for vao in self.vaos.values():
            vao.release()
        self.vaos.clear()
        self.vbo.release()
        self.ibo.release()


class MeshBuffers:
    """Upload each mesh once; between frames, keep at most `max_bytes` (least recently used go first)."""

    def __init__(self, ctx: moderngl.Context, max_bytes: int = MAX_MESH_BYTES):
        self.ctx, self.max_bytes = ctx, max_bytes
        self._entries: OrderedDict[int, tuple[weakref.ref, GpuMesh]] = OrderedDict()
        self.frame = 0
        self.nbytes = 0
        self.uploads = 0
        """Meshes uploaded so far (a test counts re-uploads with it)."""

    def begin_frame(self) -> None:
        """A new frame starts: the meshes of the frames before it may now be released to stay within the bound."""
        self.frame += 1
        self._trim()

    def get(self, mesh: Mesh) -> GpuMesh:
        """The mesh's buffers, uploaded on first use. Keyed by identity (checked through a weak reference, so a
        recycled id() cannot hand out another mesh's buffers)."""
        entry = self._entries.get(id(mesh))
        if entry is not None and entry[0]() is mesh:
            self._entries.move_to_end(id(mesh))
            entry[1].frame = self.frame
            return entry[1]
        if entry is not None:
            self._drop(id(mesh))
        data = np.hstack([mesh.vertices, mesh.normals]).astype("f4")
        faces = mesh.faces.astype("i4")
        gm = GpuMesh(self.ctx.buffer(data.tobytes()), self.ctx.buffer(faces.tobytes()),
                     nbytes=data.nbytes + faces.nbytes, frame=self.frame)
        self._entries[id(mesh)] = (weakref.ref(mesh), gm)
        self.nbytes += gm.nbytes
        self.uploads += 1
        self._trim()
        return gm

    def _drop(self, key: int) -> None:
        _, gm = self._entries.pop(key)
        self.nbytes -= gm.nbytes
        gm.release()

    def _trim(self) -> None:
        for key in [k for k, (ref, _) in self._entries.items() if ref() is None]:
            self._drop(key)
        if self.nbytes <= self.max_bytes:
            return
        for key in [k for k, (_, gm) in self._entries.items() if gm.frame < self.frame]:
            self._drop(key)
            if self.nbytes <= self.max_bytes:
                return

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
        self.nbytes = 0
