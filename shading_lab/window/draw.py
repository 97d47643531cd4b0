"""Drawing a view: `draw_view` draws a session's state (the single view or the comparison grid, the overlays, the
gamma pass, the error view's maps) into a `RenderTarget`, within the area a front end leaves it. The glfw window
and the notebook viewer both draw through it, into their canvas (`canvas.py`), and add only what is theirs: the
ImGui layer, the widget.

`Drawers` holds what draws on one context, around the one `GpuResources` (meshes, blocks) they share. The
window's labels and markers are ImGui's (`gui.py`); their geometry comes from `layout`, which is this
module's too.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from ..errors import ShaderError
from ..draw_list import DrawItem, DrawList, moved, pixel_rectangle, prepare, same_but_camera
from ..meshes import model_matrix
from ..gpu.renderer import Renderer
from ..gpu.target import RenderTarget
from ..paths import SHADER_DIR
from ..scene import Scene
from . import damage
from .error_layer import ErrorLayer
from .gamma import GammaPass
from .overlays import Overlay
from .panels import Viewport, panels
from .state import ViewState


class Drawers:
    """The renderer, overlays, gamma pass and error view of one context, all on the renderer's `GpuResources`.

    `build_overlays()` compiles the overlay and gamma programs (a window does it at start and on each shader
    reload; the notebook when W or N is first asked for); a failure leaves the last good ones and is returned."""

    def __init__(self, renderer: Renderer, shader_dir: Path, wake: Callable[[], None] = lambda: None):
        self.renderer = renderer
        self.resources = renderer.hand_over_resources()
        self.shader_dir = shader_dir
        self.edited = Path(shader_dir).resolve() != SHADER_DIR.resolve()
        """Shaders other than the lab's own (a folder of edits, or a live reload): the scene then goes through the
        float32 radiance pass, which draws a NaN or Inf pixel in `nonfinite.MARK` as every writer does."""
        self.overlay: Overlay | None = None
        self.gamma: GammaPass | None = None
        self.errors = ErrorLayer(self.resources, wake)
        self._prepared: dict[tuple[str, tuple[int, int]], tuple[Scene, DrawList, tuple]] = {}

    def draw_list(self, scene: Scene, mode: str, size: tuple[int, int]) -> DrawList:
        """`prepare(scene, mode=mode, size=size)`, or, when only the camera changed since the last draw list of
        this mode and size, that draw list moved to the new camera (`draw_list.moved`): what does not depend on the
        camera (meshes, model matrices, materials, features) is kept."""
        key = (mode, tuple(size))
        hit = self._prepared.get(key)
        if hit is not None and hit[0] is scene:
            return hit[1]
        if hit is not None and same_but_camera(hit[0], scene):
            draw_list = moved(hit[1], scene, hit[2])
            models = hit[2]
        else:
            draw_list = prepare(scene, mode=mode, size=size)
            models = tuple(model_matrix(item.obj) for item in draw_list.items)
            if len(self._prepared) >= 8:
                self._prepared.clear()
        self._prepared[key] = (scene, draw_list, models)
        return draw_list

    @property
    def ctx(self):
        return self.renderer.ctx

    def replace_renderer(self, fresh: Renderer) -> None:
        """Shaders reloaded: `fresh` (on the same context and resources) takes the old renderer's place."""
        if fresh.resources is not self.renderer.resources:
            raise ValueError("a reloaded renderer must share its predecessor's GpuResources")
        self.renderer.release()
        self.renderer = fresh

    def build_overlays(self) -> ShaderError | None:
        """(Re)build the overlay programs and the gamma pass from `shader_dir`: all of them, or none."""
        try:
            overlay = Overlay(self.resources, self.shader_dir)
        except ShaderError as exc:
            return exc
        try:
            gamma = GammaPass(self.resources, self.shader_dir)
        except ShaderError as exc:
            overlay.release()
            return exc
        self._release_overlays()
        self.overlay, self.gamma = overlay, gamma
        return None

    def _release_overlays(self) -> None:
        for part in (self.overlay, self.gamma):
            if part is not None:
                part.release()
        self.overlay = self.gamma = None

    def release(self) -> None:
        """Everything, the renderer (and the context, if it made it) last."""
        self._release_overlays()
        self.errors.release()
        self.resources.release()
        self.renderer.release()


MAX_BOXED_OBJECTS = 64
"""Beyond this many objects a panel's box is not worked out (its whole viewport stands for it)."""
EXACT_BOX_VERTICES = 4096
"""A mesh with at most this many vertices is boxed by projecting them all (tens of microseconds a frame); a larger
one by the corners of its box, a looser bound."""


def _radiance_pass(drawers: Drawers, scene: Scene, target: RenderTarget) -> bool:
    """Whether `draw_view` draws the scene into a float32 radiance target first (a gamma, or edited shaders)."""
    return (scene.render.gamma is not None or drawers.edited) and target.dtype == "rgba8" and drawers.gamma is not None


def objects_box(drawers: Drawers, scene: Scene, state: ViewState, target: RenderTarget,
                area: Viewport | None = None) -> Viewport | None:
    """The box (framebuffer pixels, GL's y up) holding every pixel `draw_view` can draw over the background into
    `target` in `area` for this state: each object's vertices (or, for a large mesh, its box's corners) projected,
    with a pixel of margin, inside its panel.
    None when no object is drawn. The whole area where that cannot be told from the CPU: the error view, the
    overlays, a radiance pass (a gamma, or edited shaders, whose vertex stage may move vertices anywhere), an
    object reaching the camera's plane, more than `MAX_BOXED_OBJECTS` objects."""
    layout = panels(target.size, state.compare, state.mode, area)
    whole = area or (0, 0, *target.size)
    if state.error is not None or state.wireframe or state.normals or _radiance_pass(drawers, scene, target):
        return whole
    boxes = []
    for mode, viewport in layout:
        draw_list = drawers.draw_list(scene, mode, viewport[2:])
        if len(draw_list.items) > MAX_BOXED_OBJECTS:
            return whole
        for item in draw_list.items:
            box = _item_box(draw_list, item, viewport)
            if box is None:
                continue
            if box == viewport:
                return whole
            boxes.append(box)
    return damage.union(*boxes)


def _item_box(draw_list: DrawList, item: DrawItem, viewport: Viewport) -> Viewport | None:
    mesh = item.mesh
    if len(mesh.vertices) == 0:
        return None
    points = mesh.vertices if len(mesh.vertices) <= EXACT_BOX_VERTICES else mesh.box_corners
    rect = pixel_rectangle(draw_list, item, points)
    if rect is None:
        return viewport
    return damage.intersection((viewport[0] + rect[0], viewport[1] + rect[1], rect[2], rect[3]), viewport)


@dataclass(frozen=True)
class Drawn:
    """What `draw_view` drew: the panels (mode, GL viewport) and the triangles of one of them."""

    panels: list[tuple[str, Viewport]]
    triangles: int
    draw_lists: tuple[DrawList, ...] = ()


def draw_view(drawers: Drawers, scene: Scene, state: ViewState, target: RenderTarget,
              area: Viewport | None = None, keep_outside: bool = False, clear_box: Viewport | None = None) -> Drawn:
    """Draw `scene` (already `session.shown(state)`) as `state` shows it into `target`, its panels tiling `area`
    (a GL viewport; default all of the target); the rest of the target is the background, or, with
    `keep_outside`, as it was (a screen that keeps the panel there; the error view clears all of it). With
    `keep_outside` and a `clear_box`, the background's colour is drawn only in that box (the part of the area the
    last frame drew over it, `damage.KeptDamage`), and the depth everywhere.

    A scene with a gamma drawn into an 8-bit target goes through the gamma pass (float32 radiance, then
    clamp^(1/gamma) on the GPU); into a float32 target it stays radiance, for the caller to read back
    (`read_rgb8(gamma)` applies it as the PNG writer does). Raises `ShaderError` when a program does not build,
    `LabError` when a mesh no longer reads."""
    layout = panels(target.size, state.compare, state.mode, area)
    drawers.resources.begin_frame()
    if state.error is not None:
        errors = drawers.errors
        errors.draw(drawers.renderer, scene, state.error, layout, target.fbo, target.size)
        return Drawn(layout, errors.triangles)
    gamma = scene.render.gamma
    radiance = target
    if _radiance_pass(drawers, scene, target):
        radiance = drawers.gamma.radiance_target(target.size)
    if keep_outside and radiance is target and clear_box is not None:
        radiance.clear(None)
        if clear_box[2] > 0 and clear_box[3] > 0:
            radiance.clear(scene.render.background, clear_box, depth=False)
    else:
        radiance.clear(scene.render.background, area if keep_outside and radiance is target else None)
    overlay = drawers.overlay if state.wireframe or state.normals else None
    draw_lists = []
    for mode, viewport in layout:
        draw_list = drawers.draw_list(scene, mode, viewport[2:])
        drawers.renderer.draw(draw_list, fbo=radiance.fbo, viewport=viewport, clear=False)
        if overlay is not None:
            overlay.draw(draw_list, radiance.fbo, viewport, state.wireframe, state.normals)
        draw_lists.append(draw_list)
    if radiance is not target:
        drawers.gamma.present(target, 1.0 if gamma is None else gamma, area if keep_outside else None)
    triangles = sum(item.mesh.triangle_count for item in draw_lists[-1].items) if draw_lists else 0
    return Drawn(layout, triangles, tuple(draw_lists))
