"""The programs of one context are built once, in one place (`GpuResources.programs`): however many drawers ask
for a program, GL compiles it once (counted at `moderngl.Context.program` itself); a program that does not build
is compiled once however often it is asked for; a program evicted from the cache is released with the vertex
arrays the mesh buffers bound to it, and one that a drawer holds is not; and after a shader file changed, the new
text's program is drawn while the last good renderer keeps its own."""

from __future__ import annotations

import shutil
from dataclasses import replace
from pathlib import Path

import moderngl
import numpy as np
import pytest

from shading_lab import modes
from shading_lab.errors import ShaderError
from shading_lab.features import features_of
from shading_lab.gpu.renderer import Renderer
from shading_lab.gpu.resources import GpuResources
from shading_lab.paths import SHADER_DIR
from shading_lab.scene import parse_scene
from shading_lab.shader_source import program_sources, stage_sources

ROOT = Path(__file__).resolve().parents[1]
EDITED_LINE = "float n_dot_l = dot(N, L);"
"""A line of shaders/lighting.glsl that every lit program runs."""


def _scene():
    return parse_scene({"render": {"size": [24, 16]}, "lights": [{"type": "point", "position": [2, 2, 2]}],
                        "objects": [{"primitive": "uv_sphere", "segments": 8, "rings": 5}]},
                       Path(__file__).parent / "gpu_programs.toml")


def _texts(stages: dict) -> tuple[str, ...]:
    """The texts of a program's stages, by stage ({"vertex_shader": text} or {"vertex": StageSource})."""
    return tuple(getattr(stages[s], "text", stages[s]) for s in sorted(stages))


@pytest.fixture
def builds(monkeypatch) -> list[tuple[str, ...]]:
    """The stages' text of every program GL is asked to compile (a failed one included)."""
    calls: list[tuple[str, ...]] = []
    real = moderngl.Context.program

    def program(self, *args, **kwargs):
        calls.append(_texts(kwargs))
        return real(self, *args, **kwargs)

    monkeypatch.setattr(moderngl.Context, "program", program)
    return calls


@pytest.fixture
def shaders(tmp_path: Path) -> Path:
    folder = tmp_path / "shaders"
    shutil.copytree(ROOT / "shaders", folder)
    return folder


@pytest.fixture
def resources(egl_renderer):
    egl_renderer.make_current()
    res = GpuResources(egl_renderer.ctx)
    yield res
    res.release()


def test_a_program_is_built_once_however_many_drawers_use_it(egl_renderer, resources, builds) -> None:
    """The comparison view with wireframe and normals, drawn by two renderers, two overlay sets and two gamma
    passes of one context: each distinct program text is compiled once, and no more on the next frames."""
    from shading_lab.gpu.target import RenderTarget
    from shading_lab.window.draw import Drawers, draw_view
    from shading_lab.window.gamma import GammaPass
    from shading_lab.window.overlays import PROGRAMS, Overlay
    from shading_lab.window.state import ViewState

    scene = _scene()
    features = features_of(scene)
    named = lambda sources: _texts({f"{stage}_shader": src for stage, src in sources.items()})
    texts = {named(program_sources(m, features)) for m in modes.names()}
    texts |= {named(stage_sources(files)) for files in PROGRAMS.values()}
    texts.add(named(stage_sources({"vertex": "overlay_gamma.vert", "fragment": "overlay_gamma.frag"})))

    drawers = Drawers(Renderer(ctx=egl_renderer.ctx, resources=resources), SHADER_DIR)
    target = RenderTarget(egl_renderer.ctx, (48, 32), "rgba8")
    second = Renderer(ctx=egl_renderer.ctx, resources=resources)
    overlay, gamma = Overlay(resources, SHADER_DIR), GammaPass(resources, SHADER_DIR)
    try:
        assert drawers.build_overlays() is None
        state = replace(ViewState.of(scene), compare=True, wireframe=True, normals=True)
        gamma_scene = scene.with_render(gamma=2.2)
        for _ in range(3):
            draw_view(drawers, scene, state, target)
            draw_view(drawers, gamma_scene, state, target)
            for m in modes.names():
                second.render(scene, mode=m)
        assert sorted(builds) == sorted(texts), "a program was built twice, or one not in use"
        for name in PROGRAMS:
            assert overlay.programs[name].glo == drawers.overlay.programs[name].glo
        assert gamma.program.glo == drawers.gamma.program.glo
        assert second.program("phong", features).glo == drawers.renderer.program("phong", features).glo
        assert len(resources.programs) == len(texts) == resources.programs.builds
    finally:
        overlay.release()
        gamma.release()
        second.release()
        target.release()
        drawers.release()


def test_a_broken_program_is_compiled_once_however_often_it_is_asked_for(egl_renderer, resources, shaders,
                                                                         builds) -> None:
    """Every frame of a window asks again; two renderers of the folder (a reload) and the exact surfaces of a
    broken exact.frag too: GL compiles each broken text once (moderngl leaks what a failed build compiled)."""
    from shading_lab.errorview.exact import ExactSurfaces

    lighting = shaders / "lighting.glsl"
    good = lighting.read_text()
    lighting.write_text(good.replace(EDITED_LINE, "float n_dot_l = dot(N, L)"))
    scene = _scene()
    features = features_of(scene)
    first = Renderer(ctx=egl_renderer.ctx, shader_dir=shaders, resources=resources)
    surfaces = ExactSurfaces(first, shaders)
    target = resources.ctx.simple_framebuffer((24, 16))
    try:
        messages = set()
        for _ in range(5):
            for renderer in (first, Renderer(ctx=egl_renderer.ctx, shader_dir=shaders, resources=resources)):
                with pytest.raises(ShaderError, match=r"lighting\.glsl:\d+") as exc:
                    renderer.program("phong", features)
                messages.add(str(exc.value))
        assert len(messages) == 1 and len(builds) == 1, f"{len(builds)} builds of one broken program"
        lighting.write_text(good)
        with pytest.raises(ShaderError):
            first.program("phong", features)
        assert len(builds) == 1
        first.forget_failures()
        assert first.program("phong", features) is not None and len(builds) == 2, "the fixed file was not tried"

        exact = shaders / "exact.frag"
        exact.write_text(exact.read_text() + "\nbroken\n")
        from shading_lab.draw_list import prepare

        draw_list = prepare(scene, mode="phong")
        for _ in range(5):
            with pytest.raises(ShaderError, match=r"exact\.frag:\d+"):
                surfaces.draw(draw_list, target)
        assert len(builds) == 3, f"{len(builds) - 2} builds of one broken exact-surface program"
    finally:
        target.release()
        surfaces.release()
        first.release()


def test_an_evicted_program_is_released_with_its_vertex_arrays_and_a_held_one_stays(egl_renderer, resources,
                                                                                     builds) -> None:
    from shading_lab.window.overlays import PROGRAMS

    resources.programs.max_programs = 2
    scene = _scene()
    features = features_of(scene)
    renderer = Renderer(ctx=egl_renderer.ctx, resources=resources)
    try:
        held = resources.programs.hold(stage_sources(PROGRAMS["wire"]))
        renderer.render(scene, mode="ambient")
        ambient = renderer.program("ambient", features)
        (mesh,) = list(resources.meshes)
        ambient_vao = mesh.vaos[ambient.glo]
        renderer.render(scene, mode="flat")
        flat = renderer.program("flat", features)
        assert not isinstance(ambient.mglo, moderngl.InvalidObject), "evicted while within the bound"
        renderer.render(scene, mode="gouraud")
        assert isinstance(ambient.mglo, moderngl.InvalidObject), "the least recently used program was kept"
        assert isinstance(ambient_vao.mglo, moderngl.InvalidObject), "its vertex array was kept"
        assert ambient_vao not in mesh.vaos.values()
        assert not isinstance(held.mglo, moderngl.InvalidObject), "a held program was evicted"
        assert len(resources.programs) == 3 and resources.gl_object_count() == 3 + 3 + 2 + len(mesh.vaos)

        again = resources.programs.hold(stage_sources(PROGRAMS["wire"]))
        assert again.glo == held.glo and again is not held
        again.release()
        again.release()
        assert not isinstance(held.mglo, moderngl.InvalidObject), "one hold's release let go of the other's"
        held.release()
        assert len(resources.programs) == 2, "let go of, beyond the bound, nothing was released"
        assert isinstance(flat.mglo, moderngl.InvalidObject), "not the least recently used was released"
        built = len(builds)
        renderer.render(scene, mode="ambient")
        assert len(builds) == built + 1, "an evicted program is built again when asked for"
    finally:
        renderer.release()


def test_after_a_file_changed_the_new_text_is_drawn_and_the_last_good_renderer_keeps_its_own(
        egl_renderer, resources, shaders, builds) -> None:
    """What the window's reload does (a fresh Renderer of the folder on the same resources): the edited file's
    program is built and drawn, the running renderer's is not released under it, a broken edit keeps both, and
    what the edit did not touch (the overlays) is not built again."""
    from shading_lab.window.overlays import Overlay

    scene = _scene()
    features = features_of(scene)
    running = Renderer(ctx=egl_renderer.ctx, shader_dir=shaders, resources=resources)
    overlay = Overlay(resources, shaders)
    try:
        before = running.render(scene, mode="phong").copy()
        old = running.program("phong", features)
        lighting = shaders / "lighting.glsl"
        good = lighting.read_text()
        lighting.write_text(good.replace(EDITED_LINE, "float n_dot_l = 0.5 * dot(N, L);"))
        built = len(builds)
        fresh = Renderer(ctx=egl_renderer.ctx, shader_dir=shaders, resources=resources)
        after = fresh.render(scene, mode="phong")
        assert len(builds) == built + 1
        assert fresh.program("phong", features).glo != old.glo
        assert after.sum() < before.sum() - 1.0, "the reloaded renderer drew the old file's program"
        assert np.array_equal(running.render(scene, mode="phong"), before), "the last good program changed"
        fresh_overlay = Overlay(resources, shaders)
        assert len(builds) == built + 1, "unchanged overlay files were built again"
        fresh_overlay.release()

        lighting.write_text(good.replace(EDITED_LINE, "float n_dot_l = dot(N, L)"))
        broken = Renderer(ctx=egl_renderer.ctx, shader_dir=shaders, resources=resources)
        with pytest.raises(ShaderError):
            broken.program("phong", features)
        broken.release()
        assert np.array_equal(fresh.render(scene, mode="phong"), after), "a failed reload broke the last good"
        lighting.write_text(good)
        restored = Renderer(ctx=egl_renderer.ctx, shader_dir=shaders, resources=resources)
        assert restored.program("phong", features).glo == old.glo, "the first text's program was built again"
        assert np.array_equal(restored.render(scene, mode="phong"), before)
        restored.release()
        fresh.release()
    finally:
        overlay.release()
        running.release()


ADOPTING: set[str] = set()
"""Drawers still building their programs themselves, until they take them from `GpuResources.programs`."""


def test_programs_are_built_in_one_place() -> None:
    """Only gpu/programs.py calls `compile_program` (the renderer re-exports it for those still adopting)."""
    package = ROOT / "shading_lab"
    callers = {str(p.relative_to(package)) for p in package.rglob("*.py") if "compile_program(" in p.read_text()}
    assert callers - ADOPTING == {"gpu/programs.py"}, callers
