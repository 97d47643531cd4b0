"""What every drawer on one GL context shares: the meshes' buffers, the lab's uniform blocks and the programs.

The `Renderer`, the overlays, the gamma pass, the exact surfaces and the live error view of one context take the
same `GpuResources`, so a mesh is uploaded once however many passes draw it, a program is built once however
many drawers use it (`programs.ProgramCache`), and a block whose bytes did not change since it was last written
(the camera while only the lights move, an object drawn again by an overlay) is not written again.
"""

from __future__ import annotations

from typing import Callable

import moderngl

from ..shader_abi import CAMERA_BINDING, LIGHTS_BINDING, OBJECT_BINDING
from .blocks import write_fresh
from .mesh_buffers import MAX_MESH_BYTES, MeshBuffers
from .programs import ProgramCache


class Block:
    """One uniform buffer at a fixed binding, written only when its bytes change."""

    def __init__(self, ctx: moderngl.Context, reserve: int, binding: int):
        self.buffer = ctx.buffer(reserve=reserve)
        self.binding = binding
        self._bytes: bytes | None = None
        self._source: object = None
        self.writes = 0

    def write(self, data: bytes) -> None:
        """Hold `data` (in fresh storage, `write_fresh`), unless it already does; and bind it."""
        if data != self._bytes:
            write_fresh(self.buffer, data)
            self._bytes = data
            self._source = None
            self.writes += 1
        self.buffer.bind_to_uniform_block(self.binding)

    def write_for(self, source: object, pack: Callable[[object], bytes]) -> None:
        """`write(pack(source))`, skipping the packing when `source` is the very object packed last (a
        projection kept while only the camera moves)."""
        if source is not self._source or self._bytes is None:
            self.write(pack(source))
            self._source = source
        else:
            self.bind()

    def bind(self) -> None:
        self.buffer.bind_to_uniform_block(self.binding)

    def release(self) -> None:
        self.buffer.release()


class GpuResources:
    """Mesh buffers, the Camera, Object and Lights blocks and the programs of one context."""

    def __init__(self, ctx: moderngl.Context, mesh_bytes: int = MAX_MESH_BYTES):
        self.ctx = ctx
        self.meshes = MeshBuffers(ctx, mesh_bytes)
        self.programs = ProgramCache(ctx, self.meshes)
        self.camera = Block(ctx, 64, CAMERA_BINDING)
        self.object = Block(ctx, 256, OBJECT_BINDING)
        self.lights = Block(ctx, 16, LIGHTS_BINDING)
        self.released = False

    def begin_frame(self) -> None:
        """A frame starts: meshes of earlier frames may go, to stay within the bound (`MeshBuffers`)."""
        self.meshes.begin_frame()

    def gl_object_count(self) -> int:
        """GL objects held: three blocks, the programs, two buffers per mesh and its vertex arrays."""
        return 3 + len(self.programs) + sum(2 + len(gm.vaos) for gm in self.meshes)

    def release(self) -> None:
        if self.released:
            return
        self.programs.release()
        self.meshes.release()
        for block in (self.camera, self.object, self.lights):
            block.release()
        self.released = True
