"""The view layer without a display: render targets read back with row 0 at the top, one
set of GPU resources per context (a mesh uploaded once, whoever draws it), mesh buffers that never evict what
the frame draws, uniform blocks written only when their bytes change, and the layout's arithmetic (the free
area, the grid tiling it, markers clipped to their own quadrant)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from shading_lab.scene import parse_scene
from shading_lab.window.hud import Marker
from shading_lab.window.layout import clip_marker, clip_segment, panel_left, to_window_rect
from shading_lab.window.panels import free_area, panels


def _scene(count: int, size=(24, 16)):
    """`count` distinct meshes (spheres of distinct tessellations), one point light."""
    objects = [{"primitive": "uv_sphere", "segments": 6 + i, "rings": 4, "translate": [i * 0.1, 0, 0]}
               for i in range(count)]
    return parse_scene({"render": {"size": list(size)}, "lights": [{"type": "point", "position": [2, 2, 2]}],
                        "objects": objects}, Path(__file__).parent / "view_layer.toml")


def test_a_target_reads_back_row_0_at_the_top_in_both_formats(egl_renderer) -> None:
    from shading_lab.gpu.target import RenderTarget

    egl_renderer.make_current()
    for dtype in ("rgba8", "float32"):
        t = RenderTarget(egl_renderer.ctx, (5, 4), dtype)
        try:
            t.clear((0.0, 0.0, 1.0))
            t.clear((1.0, 0.0, 0.0), area=(0, 3, 5, 1))  # GL's top row (y up)
            rgb = t.read_rgb8() if dtype == "rgba8" else t.read_rgb8(gamma=None)
            assert rgb.shape == (4, 5, 3) and rgb.dtype == np.uint8
            assert (rgb[0] == (255, 0, 0)).all() and (rgb[1:] == (0, 0, 255)).all(), dtype
            radiance = t.read_radiance()
            assert radiance.dtype == np.float32 and np.allclose(radiance[0], (1, 0, 0))
            part = t.read_rgb8(area=(1, 3, 2, 1))
            assert part.shape == (1, 2, 3) and (part == (255, 0, 0)).all()
        finally:
            t.release()


def test_a_target_with_several_attachments_and_a_shared_depth(egl_renderer) -> None:
    """The error view's targets: a second colour attachment of 2 float32 components read back on its own, a
    framebuffer over one attachment clearing only it, another target's depth shared (a clear through the one
    clears the other's), a depth texture, and an uploaded picture that comes back row 0 at the top."""
    from shading_lab.gpu.target import ImageTexture, RenderTarget

    egl_renderer.make_current()
    ctx = egl_renderer.ctx
    mode = RenderTarget(ctx, (6, 4), "float32", texture=True, depth="texture")
    both = RenderTarget(ctx, (6, 4), "rgba8", texture=True, extra=[("float32", 2)])
    first, second = both.share([0], depth=False), both.share([1], depth=False)
    cover = both.share(depth=mode)
    picture = ImageTexture(ctx, (3, 2), image=np.array([[[255, 0, 0]] * 3, [[0, 0, 255]] * 3], np.uint8))
    copy = RenderTarget(ctx, (3, 2), "rgba8", texture=True)
    try:
        assert len(both.colours) == 2 and cover.depth is mode.depth and first.depth is None
        both.clear((0.25, 0.5, 0.75))
        second.clear((-1.0, 2.5, 0.0), area=(0, 3, 6, 1))
        floats = both.read_floats(attachment=1)
        assert floats.shape == (4, 6, 4) and np.allclose(floats[0, :, :2], (-1.0, 2.5))
        assert np.allclose(floats[1:, :, :2], (0.25, 0.5))
        assert (both.read_rgb8() == np.round(np.array([0.25, 0.5, 0.75]) * 255)).all(), "the second clear spread"
        first.clear((1.0, 1.0, 1.0), area=(0, 0, 1, 1))
        assert (both.read_rgb8()[-1, 0] == 255).all() and np.allclose(both.read_floats(attachment=1)[-1, 0, :2],
                                                                      (0.25, 0.5))
        mode.use().clear(0.0, 0.0, 0.0, 0.0, depth=0.25)
        cover.clear(None, area=(0, 0, 6, 2))  # depth 1 in GL's bottom two rows, through the shared attachment
        depth = np.frombuffer(mode.depth.read(), np.float32).reshape(4, 6)
        assert (depth[:2] == 1.0).all() and np.allclose(depth[2:], 0.25)
        assert (mode.read_rgb8() == 0).all() and (both.read_rgb8()[-1, 0] == 255).all(), "a depth clear kept colour"
        ctx.copy_framebuffer(copy.fbo, ctx.framebuffer([picture.texture]))
        assert (copy.read_rgb8()[0] == (255, 0, 0)).all() and (copy.read_rgb8()[1] == (0, 0, 255)).all()
        with pytest.raises(ValueError):
            picture.write(np.zeros((3, 2, 3), np.uint8))
    finally:
        for t in (first, second, cover, both, mode, copy, picture):
            t.release()


def test_a_frame_of_many_meshes_uploads_each_once(egl_renderer) -> None:
    """17 and 40 distinct meshes, 10 frames: each mesh uploaded once (a count of 16 uploaded 170 and 400); with a
    bound smaller than one mesh, nothing the frame draws is released during it (one upload a mesh a frame)."""
    from shading_lab.gpu.renderer import Renderer

    egl_renderer.make_current()
    for count in (17, 40):
        scene = _scene(count)
        with Renderer(ctx=egl_renderer.ctx) as r:
            for _ in range(10):
                r.render(scene)
            assert r.resources.meshes.uploads == count
            r.resources.meshes.max_bytes = 1
            before = r.resources.meshes.uploads
            for _ in range(3):
                r.render(scene)
            assert r.resources.meshes.uploads - before == 3 * count


def test_overlays_draw_the_renderers_mesh_buffers(egl_renderer, monkeypatch) -> None:
    """W and N upload nothing: the overlays draw from the buffers the lit program used (one `GpuResources`)."""
    import moderngl

    from shading_lab.gpu.renderer import Renderer
    from shading_lab.gpu.target import RenderTarget
    from shading_lab.paths import SHADER_DIR
    from shading_lab.window.draw import Drawers, draw_view
    from shading_lab.window.state import ViewState

    egl_renderer.make_current()
    scene = _scene(3)
    drawers = Drawers(Renderer(ctx=egl_renderer.ctx), SHADER_DIR)
    target = RenderTarget(egl_renderer.ctx, (24, 16), "rgba8")
    try:
        assert drawers.build_overlays() is None
        state = ViewState.of(scene)
        from dataclasses import replace

        draw_view(drawers, scene, state, target)
        assert drawers.resources.meshes.uploads == 3
        uploads, real = [], moderngl.Context.buffer
        monkeypatch.setattr(moderngl.Context, "buffer",
                            lambda self, data=None, **kw: uploads.append(data) or real(self, data, **kw))
        for s in (replace(state, wireframe=True, normals=True), replace(state, compare=True, wireframe=True)):
            draw_view(drawers, scene, s, target)
        assert drawers.resources.meshes.uploads == 3
        assert not [d for d in uploads if d is not None], "the overlays uploaded meshes of their own"
    finally:
        target.release()
        drawers.release()


def test_a_block_is_written_only_when_its_bytes_change(egl_renderer) -> None:
    from shading_lab.gpu.renderer import Renderer

    egl_renderer.make_current()
    scene = _scene(1)
    with Renderer(ctx=egl_renderer.ctx) as r:
        r.render(scene)
        written = (r.resources.camera.writes, r.resources.lights.writes, r.resources.object.writes)
        r.render(scene)
        assert (r.resources.camera.writes, r.resources.lights.writes, r.resources.object.writes) == written
        r.render(scene, size=(30, 16))
        assert r.resources.camera.writes == written[0] + 1 and r.resources.object.writes == written[2]


def test_the_free_area_is_right_of_the_panel_and_the_grid_tiles_it() -> None:
    assert free_area((800, 600), 0) == (0, 0, 800, 600)
    assert free_area((800, 600), 300) == (300, 0, 500, 600)
    assert free_area((800, 600), 900) == (0, 0, 800, 600)
    assert panel_left((0.0, 0.0, 150.2, 300.0), (2.0, 2.0)) == 301
    assert panel_left(None, (1.0, 1.0)) == 0
    grid = panels((800, 600), True, "phong", (300, 0, 500, 600))
    assert [v for _, v in grid] == [(300, 300, 250, 300), (550, 300, 250, 300), (300, 0, 250, 300),
                                    (550, 0, 250, 300)]
    assert panels((800, 600), False, "flat", (300, 0, 500, 600)) == [("flat", (300, 0, 500, 600))]
    assert to_window_rect((300, 300, 250, 300), 600, (1.0, 1.0)) == (300.0, 0.0, 550.0, 300.0)


def test_a_marker_is_clipped_to_its_own_quadrant() -> None:
    rect = (100.0, 0.0, 200.0, 100.0)
    assert clip_marker(Marker(0, "point", (250.0, 50.0), None), rect) is None
    assert clip_marker(Marker(0, "point", (150.0, 50.0), None), rect).at == (150.0, 50.0)
    spot = clip_marker(Marker(1, "spot", (150.0, 50.0), ((150.0, 50.0), (150.0, 250.0))), rect)
    assert spot.arrow == ((150.0, 50.0), (150.0, 100.0))
    outside = clip_marker(Marker(2, "spot", (150.0, 150.0), ((150.0, 150.0), (150.0, 50.0))), rect)
    assert outside.at is None and outside.arrow == ((150.0, 100.0), (150.0, 50.0))
    off = Marker(3, "point", None, None, edge=((195.0, 50.0), (1.0, 0.0)))
    assert clip_marker(off, rect) == off, "an off-screen light's edge arrow inside the quadrant is kept"
    assert clip_marker(Marker(3, "point", None, None, edge=((250.0, 50.0), (1.0, 0.0))), rect) is None
    assert clip_segment((0.0, 0.0), (50.0, 50.0), rect) is None
    assert clip_segment((0.0, 50.0), (300.0, 50.0), rect) == ((100.0, 50.0), (200.0, 50.0))


def test_a_draw_list_moved_to_a_new_camera_equals_one_prepared_for_it() -> None:
    """`draw_list.moved` (the window's camera-only path) against `prepare`: matrices, eye-space lights and the
    projection agree, for a scaled and rotated object and a spot light, and a new field of view is projected."""
    from shading_lab.draw_list import moved, prepare, same_but_camera, with_camera
    from shading_lab.meshes import model_matrix
    from shading_lab.scene import Camera

    scene = parse_scene({"render": {"size": [40, 30]}, "lights": [
        {"type": "spot", "position": [1, 2, 3], "direction": [-1, -2, -3]},
        {"type": "directional", "direction": [0.3, -1, 0.2]}],
        "objects": [{"primitive": "cube", "scale": [1, 2, 0.5], "rotate": [10, 20, 30], "translate": [0.5, 0, 0]},
                    {"primitive": "icosphere"}]}, Path(__file__).parent / "moved.toml")
    base = prepare(scene, mode="phong", size=(40, 30))
    models = tuple(model_matrix(item.obj) for item in base.items)
    for camera in (Camera(position=(3.0, 1.0, 2.0), target=(0.1, 0.2, 0.0), up=(0.0, 1.0, 0.2)),
                   Camera(position=(-2.0, 0.5, 4.0), fov_y=25.0, near=0.5, far=50.0)):
        other = with_camera(scene, camera)
        assert same_but_camera(scene, other) and other.camera == camera and other.objects is scene.objects
        got, want = moved(base, other, models), prepare(other, mode="phong", size=(40, 30))
        assert np.allclose(got.view, want.view, atol=1e-12) and np.allclose(got.projection, want.projection)
        for a, b in zip(got.items, want.items):
            assert np.allclose(a.modelview, b.modelview, atol=1e-12)
            assert np.allclose(a.normal_matrix, b.normal_matrix, atol=1e-12)
        for a, b in zip(got.lights, want.lights):
            assert all(np.allclose(getattr(a, f), getattr(b, f)) for f in ("position", "to_light", "axis"))
        assert got.scene.camera == camera and got.features == want.features


def test_edited_shaders_draw_nan_in_the_marked_colour_on_screen(egl_renderer, tmp_path) -> None:
    """The window's display follows the writers' NaN rule: a pixel an edited shader makes NaN is `nonfinite.MARK`
    on the 8-bit screen target, and the lab's own shaders keep the direct path (no radiance pass)."""
    import shutil

    from shading_lab.gpu.renderer import Renderer
    from shading_lab.gpu.target import RenderTarget
    from shading_lab.nonfinite import MARK
    from shading_lab.paths import SHADER_DIR
    from shading_lab.window.draw import Drawers, draw_view
    from shading_lab.window.state import ViewState

    shaders = tmp_path / "shaders"
    shutil.copytree(SHADER_DIR, shaders)
    frag = shaders / "phong.frag"
    frag.write_text(frag.read_text().replace("frag_color = vec4(shade(", "frag_color = vec4(vec3(0.0) / 0.0 + shade("))
    egl_renderer.make_current()
    scene = _scene(1)
    target = RenderTarget(egl_renderer.ctx, (24, 16), "rgba8")
    for folder, edited in ((SHADER_DIR, False), (shaders, True)):
        drawers = Drawers(Renderer(ctx=egl_renderer.ctx, shader_dir=folder), folder)
        try:
            assert drawers.edited is edited and drawers.build_overlays() is None
            draw_view(drawers, scene, ViewState.of(scene), target)
            image = target.read_rgb8()
            covered = (image != np.array(scene.render.background) * 255).any(axis=-1)
            marked = (image == MARK).all(axis=-1)
            assert covered.any()
            assert marked[covered].all() if edited else not marked.any()
        finally:
            drawers.release()
    target.release()
