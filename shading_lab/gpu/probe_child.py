"""The crash probe's child (`python -m shading_lab.gpu.probe_child BACKEND`, started by `crash_probe.crash_in_child`):
a context and one triangle, so a driver that crashes kills only this process."""

from __future__ import annotations

import sys

_VERTEX = "#version 330 core\nin vec2 in_position;\nvoid main() { gl_Position = vec4(in_position, 0.0, 1.0); }\n"
_FRAGMENT = "#version 330 core\nout vec4 color;\nvoid main() { color = vec4(1.0); }\n"
_TRIANGLE = (-1.0, -1.0, 3.0, -1.0, -1.0, 3.0)
_PROBE_SIZE = (4, 4)


def probe(backend: str) -> int:
    """The child's work, as the renderer does it: a context, a program, one triangle drawn into a float32 target
    with depth, read back. Any exception is the caller's to report (it tries again in-process): only the driver's
    own exit or a signal ends this process abnormally."""
    try:
        import struct

        import moderngl

        from .context import open_context

        ctx = open_context(backend)
        program = ctx.program(vertex_shader=_VERTEX, fragment_shader=_FRAGMENT)
        fbo = ctx.framebuffer([ctx.renderbuffer(_PROBE_SIZE, components=4, dtype="f4")],
                              ctx.depth_renderbuffer(_PROBE_SIZE))
        fbo.use()
        ctx.enable(moderngl.DEPTH_TEST)
        vbo = ctx.buffer(struct.pack(f"{len(_TRIANGLE)}f", *_TRIANGLE))
        ctx.vertex_array(program, [(vbo, "2f", "in_position")]).render()
        fbo.read()
        ctx.release()
    except Exception:
        pass
    return 0


if __name__ == "__main__":
    sys.exit(probe(sys.argv[1]))
