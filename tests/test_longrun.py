"""Long runs: one Renderer, 1,000 frames over changing scenes, sizes and modes.

Resident memory (from /proc/self/statm) may grow by less than 10 MB over the 700 frames after a warm-up (about
14 kB a frame; it grows by about 4 MB, most of it early, and then holds), and no GL object
may leak. GL objects are counted three ways: the renderer's own `gl_object_count()`; the GL itself,
by asking `glIsBuffer`, `glIsProgram`, ... about every name the driver can have handed out; and
moderngl's own tracking (`gc_mode = "context_gc"` queues every moderngl object that Python drops
without releasing it). The scenes cycle through more programs than `PROGRAMS_KEPT` and more meshes
than `MESH_BYTES` of mesh buffers hold, so both caches evict all the time.
"""

from __future__ import annotations

import ctypes
import gc
import os
import time
from pathlib import Path

import pytest

from shading_lab.gpu.renderer import Renderer
from shading_lab.scene import MODES, Scene, parse_scene

FRAMES = int(os.environ.get("SHADING_LAB_LONGRUN_FRAMES", 1000))
WARM_UP = 300
MAX_GROWTH_MB = 10.0
GL_KINDS = ("Buffer", "VertexArray", "Program", "Shader", "Renderbuffer", "Framebuffer", "Texture")
GL_DELETE_STATUS = 0x8B80
CHECK_EVERY = 250
MESH_BYTES = 64 * 1024
"""The renderer's bound on mesh buffers here: a few of the scenes' meshes, so the bound is what releases them."""
PROGRAMS_KEPT = 16
"""The bound on programs here: fewer than the scenes' 58, so the bound is what releases them."""


def resident_mb() -> float:
    """Resident set size of this process, in MiB (second field of /proc/self/statm, in pages)."""
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


class GLNames:
    """Counts live GL objects of each kind by asking the current EGL context's glIs* functions.

    A program or shader that was deleted while the driver still holds it (the current program, or one
    llvmpipe keeps for its state cache) stays a valid name with GL_DELETE_STATUS set, as the GL spec
    allows; it was released by us, so it is not counted.
    """

    def __init__(self) -> None:
        egl = ctypes.CDLL("libEGL.so.1")
        egl.eglGetProcAddress.restype = ctypes.c_void_p
        egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]

        def gl(name: str, *types):
            address = egl.eglGetProcAddress(name.encode())
            assert address, f"{name} not found"
            return ctypes.CFUNCTYPE(*types)(address)

        self.is_kind = {kind: gl(f"glIs{kind}", ctypes.c_ubyte, ctypes.c_uint) for kind in GL_KINDS}
        getter = (None, ctypes.c_uint, ctypes.c_uint, ctypes.POINTER(ctypes.c_int))
        self.status = {"Program": gl("glGetProgramiv", *getter), "Shader": gl("glGetShaderiv", *getter)}

    def _alive(self, kind: str, name: int) -> bool:
        if not self.is_kind[kind](name):
            return False
        if kind not in self.status:
            return True
        flagged = ctypes.c_int(0)
        self.status[kind](name, GL_DELETE_STATUS, ctypes.byref(flagged))
        return not flagged.value

    def count(self, renderer: Renderer) -> dict[str, int]:
        """Live objects per kind among names 1..bound, bound above every name handed out so far (in the
        renderer's context, made current first, as the renderer itself does: glIs* asks the current one)."""
        ctx = renderer.ctx
        ctx.__enter__()
        probes = [ctx.buffer(reserve=4), ctx.renderbuffer((1, 1))]
        known = [p.glo for p in probes] + [p.glo for p in renderer.resources.programs]
        for p in probes:
            p.release()
        for gm in renderer.resources.meshes:
            known += [gm.vbo.glo, gm.ibo.glo, *(v.glo for v in gm.vaos.values())]
        bound = 2 * max(known) + 1024
        return {kind: sum(1 for name in range(1, bound) if self._alive(kind, name)) for kind in GL_KINDS}


def unreleased(ctx) -> int:
    """moderngl objects that Python collected while they still held a GL object (context_gc mode queues
    every collected object; released ones arrive as InvalidObject), emptying the queue."""
    count = sum(1 for obj in ctx.objects if type(obj).__name__ != "InvalidObject")
    ctx.objects.clear()
    return count


def check_accounting(renderer: Renderer, names: GLNames) -> dict[str, int]:
    """The GL holds exactly the objects the renderer accounts for, and no more than its caches allow."""
    live = names.count(renderer)
    assert sum(v for k, v in live.items() if k != "Shader") == renderer.gl_object_count(), \
        (live, renderer.gl_object_count())
    assert live["Shader"] == 0, f"moderngl deletes shaders once linked, yet some are not flagged: {live}"
    meshes = renderer.resources.meshes
    largest = max((gm.nbytes for gm in meshes), default=0)
    assert meshes.nbytes <= meshes.max_bytes + largest, f"{meshes.nbytes} bytes of meshes kept, beyond the bound"
    assert renderer.gl_object_count() <= PROGRAMS_KEPT + 3 + 3 + len(meshes) * (2 + PROGRAMS_KEPT)
    return live


def scene_for(i: int) -> Scene:
    """Frame i's scene: the primitive, its tessellation, normals, light counts and terms all vary with i."""
    primitives = [("icosphere", {"subdivisions": i % 3}), ("uv_sphere", {"segments": 8 + i % 7, "rings": 5}),
                  ("cube", {}), ("torus", {"major_segments": 8 + i % 5, "minor_segments": 6}),
                  ("plane", {"subdivisions": 1 + i % 4}), ("teapot", {"subdivisions": 2})]
    name, params = primitives[i % len(primitives)]
    kinds = ("directional", "point", "spot")[: 1 + i % 3]
    lights = []
    for k in range(1 + i % 7):
        kind = kinds[k % len(kinds)]
        light: dict = {"type": kind, "color": [0.8, 0.8, 0.8]}
        if kind != "directional":
            light["position"] = [1.0, 2.0, 3.0]
            if i % 2:
                light["attenuation"] = [1.0, 0.1, 0.01]
        lights.append(light)
    return parse_scene({
        "render": {"size": [32, 32] if i % 11 else [24, 16], "specular": ("phong", "blinn")[i % 2]},
        "lights": lights,
        "objects": [{"primitive": name, **params, "normals": ("average", "face", "area", "angle")[i % 4],
                     "scale": [1, -1, 1] if i % 5 == 0 else 1, "material": {"ks": [0.3 * (i % 3 != 0)] * 3}}],
    }, Path(__file__).parent / "longrun.toml")


@pytest.mark.slow
def test_a_thousand_frames_keep_memory_flat_and_leak_no_gl_object(monkeypatch):
    import shading_lab.gpu.programs as programs_module

    compiles = []
    real_compile = programs_module.compile_program
    monkeypatch.setattr(programs_module, "compile_program",
                        lambda ctx, sources: compiles.append(1) or real_compile(ctx, sources))
    renderer = Renderer(backend="egl")
    renderer.resources.meshes.max_bytes = MESH_BYTES
    renderer.resources.programs.max_programs = PROGRAMS_KEPT
    try:
        renderer.ctx.gc_mode = "context_gc"
        names = GLNames()
        assert names.count(renderer) == {k: 3 if k == "Buffer" else 0 for k in GL_KINDS}
        start = time.perf_counter()
        rss_warm = None
        checkpoints = []
        dropped = 0
        for i in range(FRAMES):
            image = renderer.render(scene_for(i), mode=MODES[i % len(MODES)])
            assert image.shape[2] == 3
            if i == WARM_UP:
                gc.collect()
                rss_warm = resident_mb()
            if i % CHECK_EVERY == CHECK_EVERY - 1:
                gc.collect()
                dropped += unreleased(renderer.ctx)
                live = check_accounting(renderer, names)
                checkpoints.append((i + 1, resident_mb(), renderer.gl_object_count(), live))
        gc.collect()
        rss_end, elapsed = resident_mb(), time.perf_counter() - start

        growth = rss_end - rss_warm
        print(f"\n{FRAMES} frames in {elapsed:.1f} s, {len(compiles)} program builds; RSS after warm-up "
              f"{rss_warm:.1f} -> {rss_end:.1f} MiB ({growth:+.2f}); moderngl objects dropped without release: "
              f"{dropped}")
        for frame, rss, held, live in checkpoints:
            print(f"  frame {frame}: RSS {rss:.1f} MiB, renderer holds {held}, GL has {live}")
        meshes = renderer.resources.meshes
        assert len(compiles) > 2 * PROGRAMS_KEPT and meshes.uploads > len(meshes) + 100, \
            "the scenes did not overflow both caches, so eviction was not exercised"
        assert growth < MAX_GROWTH_MB, f"resident memory grew {growth:.1f} MB over {FRAMES - WARM_UP} frames"
        assert dropped == 0, f"{dropped} moderngl objects were dropped by Python without release()"
        assert elapsed < 600, f"{FRAMES} frames took {elapsed:.0f} s: a hang guard (15-30 s here)"
    finally:
        renderer.release()


def test_release_returns_every_gl_object():
    """A renderer on a shared context (as the window uses) leaves nothing in the GL after `release()`."""
    from shading_lab.gpu.context import create_context

    ctx, _ = create_context("egl")
    try:
        names = GLNames()
        renderer = Renderer(ctx=ctx)
        for i in range(60):
            renderer.render(scene_for(i), mode=MODES[i % len(MODES)])
        assert sum(check_accounting(renderer, names).values()) > 30
        renderer.release()
        empty = Renderer(ctx=ctx)
        counts = names.count(empty)
        empty.release()
        assert counts == {k: 3 if k == "Buffer" else 0 for k in GL_KINDS}, counts
    finally:
        ctx.release()


if __name__ == "__main__":
    pytest.main([__file__, "-s"])


def test_a_broken_shader_rendered_again_and_again_leaks_at_most_one_program(tmp_path: Path):
    """moderngl 5.13 leaks a program and a shader object each time a stage fails to compile; the renderer
    remembers the failure for the same program (mode and features), so a window redrawing a broken edit does
    not leak per frame. The error stays the same readable ShaderError every time."""
    import shutil

    from shading_lab.errors import ShaderError

    shaders = tmp_path / "shaders"
    shutil.copytree(Path(__file__).resolve().parent.parent / "shaders", shaders)
    lighting = shaders / "lighting.glsl"
    lighting.write_text(lighting.read_text().replace("float n_dot_l = dot(N, L);", "float n_dot_l = dot(N, L)"))
    renderer = Renderer(backend="egl", shader_dir=shaders)
    try:
        names = GLNames()
        messages = set()
        for _ in range(30):
            with pytest.raises(ShaderError) as info:
                renderer.render(scene_for(4), mode="phong")
            messages.add(str(info.value))
        live = names.count(renderer)
        assert len(messages) == 1 and "lighting.glsl:" in messages.pop()
        assert live["Program"] <= 1 and live["Shader"] <= 1, live
    finally:
        renderer.release()
