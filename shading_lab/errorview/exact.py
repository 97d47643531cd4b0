"""The exact surfaces on the GPU: shaders/exact.frag ray-casts each object's exact surface in a polygon around it.

The float32 twin of `truth.py` (which stays the float64 check): same rays (pixel centres, the plane z = −1 in eye
space), same roots (first visible hit between near and far, back faces culled as the mesh is), same `shade()`.
Each object is one draw of a polygon around the outline of its bounding sphere (`proxy_polygon`; the whole
viewport when the sphere reaches the near plane), scissored to its projected bounding box; where two boxes
overlap, the objects' draws write their depth (WRITE_DEPTH), so they occlude each other as meshes do (elsewhere
no depth is written: a depth written by the shader makes llvmpipe test depth late, for every pixel).
The program is composed like the modes' programs (`shader_source.compose`, the scene's feature defines) and built
in the context's `ProgramCache`, beside the renderer's. `draw(..., error_map=True)` draws the ERROR_MAP variant
for the live view: each pixel measured in place against the mode's image (error_pixel.glsl).
"""

from __future__ import annotations

import dataclasses
from collections import OrderedDict
from pathlib import Path

import moderngl
import numpy as np

from ..draw_list import DrawItem, DrawList
from ..errors import LabError
from ..features import Features
from ..gpu.blocks import pack_block, pack_camera, pack_lights, pack_object, write_fresh
from ..gpu.renderer import Renderer
from ..gpu.target import TargetSlot
from ..paths import SHADER_DIR
from ..shader_abi import SURFACE, SURFACE_BINDING
from ..shader_source import StageSource, mode_features, stage_sources
from ..truth import SURFACES, check_supported
from .pixel import bind_error_pixel

SURFACE_KINDS: dict[str, int] = {"sphere": 0, "torus": 1, "plane": 2, "box": 3}
"""The kind numbers of shaders/exact.frag (SPHERE, TORUS, PLANE, BOX)."""
STAGES = {"vertex": "exact_proxy.vert", "fragment": "exact.frag"}
MAX_PROGRAMS = 64
"""Exact-surface programs held: one per feature set, surface kind, map or image, and depth written or not (the
comparison view of a scene with all four kinds needs 16 map programs at once)."""
BOUND_MARGIN = 1e-3
"""Relative slack on an object's bounding sphere when scissoring: far above float32 rounding of the ray cast."""
PROXY_SIDES = 16
"""Sides of the polygon the rays are cast in around a bounding sphere's outline (area 1.3 % above the outline's)."""
PROXY_PIXELS = 1.5
"""How far, in pixels, the polygon's corners are pushed out beyond the outline, so rounding cannot cut a pixel."""
FULL_SCREEN = np.array([[-1.0, -1.0], [3.0, -1.0], [-1.0, 3.0]], np.float32)
"""A triangle over the whole viewport, in normalized device coordinates."""


def exact_sources(features: Features, surface: str, shader_dir: Path = SHADER_DIR, error_map: bool = False,
                  write_depth: bool = True) -> dict[str, StageSource]:
    """The GLSL of the exact-surface program for a feature set and one kind of surface, as compiled; with
    `error_map` the variant that writes the error map, with `write_depth` the one that writes its depth.

    SURFACE_KIND, ERROR_MAP and WRITE_DEPTH are defined beside the feature defines (right after #version,
    before the first #line, so compiler messages still map to file:line); they are no features, so `compose`
    is not asked to check them."""
    defines = features.defines()
    extra = "".join([f"#define SURFACE_KIND {SURFACE_KINDS[surface]}\n", "#define ERROR_MAP\n" * error_map,
                     "#define WRITE_DEPTH\n" * write_depth])
    out = {}
    for stage, source in stage_sources(dict(STAGES), shader_dir, defines).items():
        version, rest = source.text.split("\n", 1)
        out[stage] = StageSource(stage, f"{version}\n{extra}{rest}", source.files)
    return out


def screen_rectangle(draw_list: DrawList, item: DrawItem, viewport: tuple[int, int, int, int],
                     sphere: tuple[np.ndarray, float] | None = None) -> tuple[int, int, int, int]:
    """A pixel rectangle (x, y, w, h) inside `viewport` that holds every pixel the object's exact surface can cover:
    the projection of an eye-space box around its bounding sphere (the whole viewport when that reaches the near
    plane). The object's polygon is scissored to it, and the live view's passes keep to the union of them.
    `sphere`: the object's `bounding_sphere`, where the caller has it."""
    centre, reach = sphere or bounding_sphere(item)
    if centre[2] + reach >= -draw_list.scene.camera.near:
        return viewport
    corners = np.array([[centre[0] + sx * reach, centre[1] + sy * reach, centre[2] + sz * reach, 1.0]
                        for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    clip = corners @ draw_list.projection.T
    ndc = clip[:, :2] / clip[:, 3:4]
    x, y, w, h = viewport
    lo = np.floor((ndc.min(axis=0) + 1.0) / 2.0 * (w, h)).astype(int) - 1
    hi = np.ceil((ndc.max(axis=0) + 1.0) / 2.0 * (w, h)).astype(int) + 1
    lo, hi = np.clip(lo, 0, (w, h)), np.clip(hi, 0, (w, h))
    return (x + int(lo[0]), y + int(lo[1]), int(hi[0] - lo[0]), int(hi[1] - lo[1]))


def bounding_sphere(item: DrawItem) -> tuple[np.ndarray, float]:
    """Eye-space centre and radius of a sphere holding the object's exact surface and its mesh (whose vertices
    lie on the surface), with `BOUND_MARGIN` of slack."""
    shape = surface_shape(item)
    kind = SURFACES[item.obj.primitive]
    radius = {"sphere": shape[1], "torus": shape[1] + shape[2], "plane": float(np.hypot(shape[1], shape[2])) / 2.0,
              "box": shape[1] * np.sqrt(3.0)}[kind]
    reach = radius * float(np.linalg.norm(item.modelview[:3, :3], 2)) * (1.0 + BOUND_MARGIN)
    return item.modelview[:3, 3], reach


def proxy_polygon(draw_list: DrawList, item: DrawItem, viewport: tuple[int, int, int, int],
                  sphere: tuple[np.ndarray, float] | None = None) -> np.ndarray:
    """float32 (N, 2): the corners, in normalized device coordinates of `viewport`, of a convex polygon (a fan)
    holding every pixel the object's surface can cover: `PROXY_SIDES` sides tangent to the circle along which the
    eye's cone touches the bounding sphere (a polygon tangent to that circle projects to one tangent to the
    sphere's outline on screen), corners pushed out by `PROXY_PIXELS`; the full-screen triangle when the sphere
    or the polygon reaches the near plane."""
    centre, reach = sphere or bounding_sphere(item)
    near = draw_list.scene.camera.near
    if centre[2] + reach >= -near:
        return FULL_SCREEN
    distance2 = float(centre @ centre)
    axis = centre / np.sqrt(distance2)
    ring_centre = centre * (1.0 - reach * reach / distance2)
    ring_radius = reach * np.sqrt(distance2 - reach * reach) / np.sqrt(distance2) / np.cos(np.pi / PROXY_SIDES)
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    angles = 2.0 * np.pi * np.arange(PROXY_SIDES) / PROXY_SIDES
    ring = ring_centre + ring_radius * (np.cos(angles)[:, None] * u + np.sin(angles)[:, None] * v)
    if ring[:, 2].max() >= -near:
        return FULL_SCREEN
    clip = np.concatenate([ring, np.ones((PROXY_SIDES, 1))], axis=1) @ draw_list.projection.T
    ndc = clip[:, :2] / clip[:, 3:4]
    per_pixel = 2.0 / np.array(viewport[2:], float)
    outward = (ndc - ndc.mean(axis=0)) / per_pixel
    outward /= np.maximum(np.linalg.norm(outward, axis=1, keepdims=True), 1e-12)
    return (ndc + outward * PROXY_PIXELS * per_pixel).astype(np.float32)


@dataclasses.dataclass(frozen=True)
class Proxies:
    """Where a draw list's exact surfaces can reach in a viewport: each object's `screen_rectangle` and
    `proxy_polygon`, and whether two rectangles share a pixel (only then may objects hide one another, so depth
    is cleared, written and tested). One value for every pass of a draw list, so they cannot disagree."""

    rectangles: list[tuple[int, int, int, int]]
    polygons: list[np.ndarray]
    overlap: bool


def draw_list_proxies(draw_list: DrawList, viewport: tuple[int, int, int, int]) -> Proxies:
    """The `Proxies` of `draw_list` in `viewport`, with one bounding sphere per object."""
    spheres = [bounding_sphere(item) for item in draw_list.items]
    rectangles = [screen_rectangle(draw_list, item, viewport, sphere) for item, sphere in zip(draw_list.items, spheres)]
    polygons = [proxy_polygon(draw_list, item, viewport, sphere) for item, sphere in zip(draw_list.items, spheres)]
    return Proxies(rectangles, polygons, overlapping(rectangles))


def overlapping(rectangles: list[tuple[int, int, int, int]]) -> bool:
    """Whether any two pixel rectangles (x, y, w, h) share a pixel: only then can the objects occlude each other."""
    for i, (x, y, w, h) in enumerate(rectangles):
        for u, v, s, t in rectangles[i + 1:]:
            if x < u + s and u < x + w and y < v + t and v < y + h:
                return True
    return False


def surface_shape(item: DrawItem) -> np.ndarray:
    """(kind, size, size, 0) of one object's exact surface, as the Surface block's `shape` holds it."""
    surface = SURFACES[item.obj.primitive]
    params = dict(item.obj.params)
    if surface == "sphere":
        sizes = (params["radius"], 0.0)
    elif surface == "torus":
        sizes = (params["major_radius"], params["minor_radius"])
    elif surface == "plane":
        size = params["size"]
        sizes = (size, size) if isinstance(size, (int, float)) else tuple(size)
    else:
        sizes = (params["size"] / 2.0, 0.0)
    return np.array([SURFACE_KINDS[surface], *sizes, 0.0])


def pack_surface(draw_list: DrawList, item: DrawItem, viewport: tuple[int, int, int, int]) -> bytes:
    """The Surface block of one object: inverse model-view and projection (float64, then float32), viewport, shape."""
    cam = draw_list.scene.camera
    return pack_block(SURFACE, {"eye_to_object": np.linalg.inv(item.modelview),
                           "inverse_projection": np.linalg.inv(draw_list.projection),
                           "viewport": np.array(viewport, float), "shape": surface_shape(item),
                           "limits": np.array([cam.near, cam.far, 1.0 if item.cull_back else 0.0, 0.0])})



class ExactSurfaces:
    """Draws a draw list's exact surfaces into a framebuffer (with a depth attachment) of a renderer's GL context,
    made current before each use (several contexts may live in one process)."""

    def __init__(self, renderer: Renderer, shader_dir: Path = SHADER_DIR):
        self.renderer = renderer
        renderer.make_current()
        self.ctx = ctx = renderer.ctx
        self.shader_dir = shader_dir
        self._programs: OrderedDict[tuple[Features, str, bool, bool],
                                    tuple[moderngl.Program, moderngl.VertexArray]] = OrderedDict()
        self.resources = renderer.resources
        self._surface = ctx.buffer(reserve=256)
        self._proxy = ctx.buffer(reserve=PROXY_SIDES * 2 * 4)
        self._target = TargetSlot(ctx)

    def _program(self, features: Features, surface: str, error_map: bool = False,
                 write_depth: bool = True) -> tuple[moderngl.Program, moderngl.VertexArray]:
        key = (features, surface, error_map, write_depth)
        entry = self._programs.get(key)
        if entry is not None:
            self._programs.move_to_end(key)
            return entry
        prog = self.resources.programs.hold(exact_sources(features, surface, self.shader_dir, error_map,
                                                          write_depth))
        bind_error_pixel(prog)
        entry = (prog, self.ctx.vertex_array(prog, [(self._proxy, "2f", "in_ndc")]))
        self._programs[key] = entry
        while len(self._programs) > MAX_PROGRAMS:
            _, (old, vao) = self._programs.popitem(last=False)
            vao.release()
            old.release()
        return entry

    def draw(self, draw_list: DrawList, fbo: moderngl.Framebuffer, viewport: tuple[int, int, int, int] | None = None,
             clear: bool = True, error_map: bool = False, proxies: Proxies | None = None) -> None:
        """Draw the exact surfaces of `draw_list` (lit with the features its mode uses) into `fbo`.

        With `error_map`, `fbo` is the live view's map (heatmap, figures, depth) and the caller has bound the
        ErrorView block and the mode's image: each pixel the exact surfaces cover is measured in place against
        the mode (the nearest surface wins, as in the image).
        `proxies` (`draw_list_proxies` of this draw list and viewport) may be passed by a caller that has them already.
        Refuses (LabError naming the object) a draw list with an object that has no exact surface."""
        self.renderer.make_current()
        check_supported(draw_list.scene)
        viewport = viewport or (0, 0, *draw_list.size)
        fbo.use()
        fbo.viewport = viewport
        if clear:
            fbo.scissor = viewport
            fbo.clear(*draw_list.scene.render.background, 1.0, depth=1.0)
            fbo.scissor = None
        proxies = proxies or draw_list_proxies(draw_list, viewport)
        write_depth = proxies.overlap
        self.ctx.disable(moderngl.CULL_FACE)
        if write_depth:
            self.ctx.enable(moderngl.DEPTH_TEST)
            self.ctx.depth_func = "<"
        else:
            self.ctx.disable(moderngl.DEPTH_TEST)
        features = mode_features(draw_list.mode, draw_list.features)
        res = self.resources
        res.camera.write_for(draw_list.projection, pack_camera)
        res.lights.write(pack_lights(draw_list))
        for item, rectangle, polygon in zip(draw_list.items, proxies.rectangles, proxies.polygons):
            _, vao = self._program(features, SURFACES[item.obj.primitive], error_map, write_depth)
            res.object.write(pack_object(item))
            write_fresh(self._surface, pack_surface(draw_list, item, viewport))
            self._surface.bind_to_uniform_block(SURFACE_BINDING)
            write_fresh(self._proxy, polygon.tobytes())
            fbo.scissor = rectangle
            vao.render(moderngl.TRIANGLE_FAN, vertices=len(polygon))
        fbo.scissor = None

    def render(self, draw_list: DrawList) -> tuple[np.ndarray, np.ndarray]:
        """float32 (H, W, 3) radiance of the exact surfaces (background filled in) and the coverage mask, drawn
        into this object's own float32 target (kept while the size stays)."""
        self.renderer.make_current()
        from ..compare import SENTINEL

        target = self._target.get(draw_list.size, "float32")
        probe = dataclasses.replace(draw_list, scene=draw_list.scene.with_render(background=(SENTINEL,) * 3))
        self.draw(probe, target.fbo)
        image = target.read_radiance()
        covered = np.any(image != np.float32(SENTINEL), axis=2)
        background = np.asarray(draw_list.scene.render.background, np.float32)
        return np.where(covered[:, :, None], image, background), covered

    def release(self) -> None:
        self.renderer.make_current()
        self._target.release()
        for prog, vao in self._programs.values():
            vao.release()
            prog.release()
        self._programs.clear()
        for buf in (self._surface, self._proxy):
            buf.release()


def require_exact(draw_list: DrawList) -> None:
    """A LabError (exit 2 at the CLI) naming the first object without an exact surface."""
    try:
        check_supported(draw_list.scene)
    except LabError as exc:
        raise LabError(f"{exc} An error view against 'truth' needs the exact surface of every object; "
                       "'--error phong' works for any mesh.") from None
