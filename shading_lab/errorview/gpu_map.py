"""The error view at the window's frame rate: the mode's image, the map and its figures stay on the GPU.

Per frame the mode is drawn into a float32 texture. Only its depth is cleared, and only in the region the objects
can reach (the objects' exact-surface rectangles against the truth, the box their vertices project to against
Phong: `mesh_rectangles`); where it covers is read from that depth (a float32 colour clear costs llvmpipe about
four times a depth clear, and nothing outside the region is read). Against the truth, the map is cleared in the
region, shaders/mode_cover.frag marks the pixels the mode covers (drawn in the objects' polygons of
`exact.proxy_polygon` on the far plane, depth test '>' against the mode's own depth buffer: no texture read),
and the exact surfaces are ray-cast straight into the map (exact.frag's ERROR_MAP variant): each pixel they
cover is compared with the mode's and written as its heatmap colour and its share of the figures, with no image
of the exact surfaces in between. Against Phong, Phong is drawn as the mode was into a second float32 texture
(Phong against itself: the mode's image serves as both) and shaders/error_map.frag compares the two in the
region. shaders/error_reduce.frag then adds the figures up over tiles of `TILE` × `TILE` pixels, and only those
tiles come back, so NumPy finishes RMSE, max and the silhouette mismatch on a few thousand numbers. The
per-pixel definition is `metrics.signed_difference_8bit`'s, evaluated in float32 (tests hold the two to each
other); the headless command and the study use `errormap`, float64 throughout. Every target is a
`gpu.target.RenderTarget`, kept while the size stays, so a frame allocates nothing.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import moderngl
import numpy as np

from ..compare import SENTINEL
from ..draw_list import DrawList, pixel_rectangle
from ..gpu.blocks import write_fresh
from ..gpu.renderer import Renderer
from ..gpu.target import ImageTexture, RenderTarget
from ..palette import COLOR_BACKGROUND, colour_scale
from ..paths import SHADER_DIR
from ..shader_abi import ERROR_VIEW_BINDING
from ..shader_source import stage_sources
from . import DEFAULT_SCALE
from .exact import PROXY_SIDES, ExactSurfaces, draw_list_proxies
from .pixel import SAMPLER_UNITS, bind_error_pixel, pack_error_view

LIVE_TARGETS = ("truth", "phong")
"""What the live view can measure against at the frame rate (the float64 reference cannot be)."""
TILE = 4
"""Side in pixels of the tiles the figures are added up over on the GPU before they are read back."""
NO_FIGURE = -1.0
"""error_pixel.glsl's mark for a figure that does not exist (no |d| where not both images cover)."""
_BACKGROUND = tuple(c / 255.0 for c in COLOR_BACKGROUND)


@dataclass(frozen=True)
class LiveFigures:
    """What the live view shows beside the map: RMSE and max of |Δ| in 8-bit levels, silhouette mismatch."""

    rmse_8bit: float
    max_8bit: float
    compared_pixels: int
    silhouette_mismatch: int


def mesh_rectangles(draw_list: DrawList) -> list[tuple[int, int, int, int]]:
    """Pixel rectangles (x, y, w, h) holding every pixel each object's triangles can cover: the box of its
    vertices' projection with a pixel of margin; the whole image for an object reaching the near plane."""
    w, h = draw_list.size
    out = []
    for item in draw_list.items:
        if len(item.mesh.vertices) == 0:
            continue
        rect = pixel_rectangle(draw_list, item, item.mesh.vertices)
        if rect is None:
            return [(0, 0, w, h)]
        x0, y0 = min(max(rect[0], 0), w), min(max(rect[1], 0), h)
        x1, y1 = min(max(rect[0] + rect[2], 0), w), min(max(rect[1] + rect[3], 0), h)
        out.append((x0, y0, x1 - x0, y1 - y0))
    return out


def _program(renderer: Renderer, fragment: str, shader_dir: Path,
             vertex: str = "fullscreen.vert") -> moderngl.Program:
    program = renderer.resources.programs.hold(stage_sources({"vertex": vertex, "fragment": fragment}, shader_dir))
    bind_error_pixel(program)
    return program


class LiveErrorView:
    """Error maps of frames drawn with `renderer` (headless or on a window's context), on the GPU."""

    def __init__(self, renderer: Renderer, shader_dir: Path = SHADER_DIR):
        self.renderer = renderer
        renderer.make_current()
        self.ctx: moderngl.Context = renderer.ctx
        self.exact = ExactSurfaces(renderer, shader_dir)
        built: list = [self.exact]
        try:  # an edited folder's program that fails to build leaves nothing held (a window asks every frame)
            for name, fragment, vertex in (("program", "error_map.frag", "fullscreen.vert"),
                                           ("reduce_program", "error_reduce.frag", "fullscreen.vert"),
                                           ("cover_program", "mode_cover.frag", "exact_proxy.vert")):
                built.append(_program(renderer, fragment, shader_dir, vertex=vertex))
                setattr(self, name, built[-1])
        except BaseException:
            for thing in reversed(built):
                thing.release()
            raise
        self._vao, self._reduce_vao = (self.ctx.vertex_array(p, []) for p in (self.program, self.reduce_program))
        self._polygon = self.ctx.buffer(reserve=PROXY_SIDES * 2 * 4)
        self._cover_vao = self.ctx.vertex_array(self.cover_program, [(self._polygon, "2f", "in_ndc")])
        lut = colour_scale()
        self._scale = ImageTexture(self.ctx, (len(lut), 1), 4,
                                   np.concatenate([lut, np.full((len(lut), 1), 255, np.uint8)], axis=1)[None])
        self._block = self.ctx.buffer(reserve=len(pack_error_view(DEFAULT_SCALE, None, TILE)))
        self._size: tuple[int, int] | None = None
        self._parts: list = []
        self.region: tuple[int, int, int, int] = (0, 0, 0, 0)

    def _targets(self, size: tuple[int, int]) -> None:
        if self._size == size:
            return
        self._release_targets()
        ctx = self.ctx
        # The mode's and Phong's images, each with a depth texture that says where it covers (so only depth is
        # cleared); the map (heatmap and figures) with its own depth, and framebuffers over its parts: with the
        # mode's depth (the cover pass tests against it), the heatmap alone and the figures alone (for clears).
        parts = self._parts = []

        def own(target: RenderTarget) -> RenderTarget:
            parts.append(target)
            return target

        try:  # a size the driver refuses half way leaves nothing held
            self.mode = own(RenderTarget(ctx, size, "float32", texture=True, depth="texture"))
            self.phong = own(RenderTarget(ctx, size, "float32", texture=True, depth="texture"))
            self.map = own(RenderTarget(ctx, size, "rgba8", texture=True, extra=[("float32", 2)]))
            self._cover = own(self.map.share(depth=self.mode))
            self._heatmap_only = own(self.map.share([0], depth=False))
            self._figures_only = own(self.map.share([1], depth=False))
            self.tiles = (-(-size[0] // TILE), -(-size[1] // TILE))
            self.tile_target = own(RenderTarget(ctx, self.tiles, "float32", texture=True, depth=None))
        except BaseException:
            self._release_targets()
            raise
        self._tile_data = np.empty((self.tiles[1], self.tiles[0], 4), np.float32)
        self._size = size

    @property
    def heatmap_texture(self) -> moderngl.Texture:
        """The last map's picture (rgba8, rows bottom-up as GL draws them)."""
        return self.map.colours[0]

    @staticmethod
    def _region(rectangles: list[tuple[int, int, int, int]], size: tuple[int, int]) -> tuple[int, int, int, int]:
        """The part of the map the objects can touch, in whole tiles: the union of their rectangles (the exact
        surfaces', outside which neither the surfaces nor their meshes, whose vertices lie on them, cover a pixel;
        or the boxes of the meshes' projected vertices)."""
        w, h = size
        if not rectangles:
            return (0, 0, 0, 0)
        x0 = min(x for x, _, _, _ in rectangles) // TILE * TILE
        y0 = min(y for _, y, _, _ in rectangles) // TILE * TILE
        x1 = min(w, -(-max(x + rw for x, _, rw, _ in rectangles) // TILE) * TILE)
        y1 = min(h, -(-max(y + rh for _, y, _, rh in rectangles) // TILE) * TILE)
        return (x0, y0, max(0, x1 - x0), max(0, y1 - y0))

    def _start_map(self, size: tuple[int, int], region: tuple[int, int, int, int], depth: bool,
                   polygons: list[np.ndarray]) -> None:
        """In the region: figures 0 (and, where objects may overlap, depth 1), the heatmap's background, then the
        mode's pixels marked as covered by the mode alone (inside the objects' polygons, which hold their meshes
        too). Outside the region nothing is drawn, copied or read (`read_heatmap` fills it in)."""
        (self.map if depth else self._figures_only).clear((0.0, NO_FIGURE, 0.0), region, alpha=0.0)
        self._heatmap_only.clear(_BACKGROUND, region)
        self.ctx.disable(moderngl.CULL_FACE)
        self.ctx.enable(moderngl.DEPTH_TEST)
        self.ctx.depth_func = ">"
        cover = self._cover.use()
        cover.scissor = region
        cover.depth_mask = False
        for polygon in polygons:
            write_fresh(self._polygon, polygon.tobytes())
            self._cover_vao.render(moderngl.TRIANGLE_FAN, vertices=len(polygon))
        cover.depth_mask = True
        cover.scissor = None
        self.ctx.depth_func = "<"

    def _reduce(self, region: tuple[int, int, int, int]) -> None:
        """The figures added up over the tiles of the region; the other tiles are 0."""
        self.map.colours[1].use(SAMPLER_UNITS["figures_image"])
        self.tile_target.clear((0.0, NO_FIGURE, 0.0), alpha=0.0, depth=False)
        x, y, w, h = region
        tiles = self.tile_target.use()
        tiles.scissor = (x // TILE, y // TILE, -(-w // TILE), -(-h // TILE))
        self._full_screen(self.tile_target, self._reduce_vao)
        tiles.scissor = None

    def _draw_image(self, target: RenderTarget, draw_list: DrawList, region: tuple[int, int, int, int]) -> None:
        """`draw_list` into `target` where it can cover: only the depth is cleared, in the region (its depth then says
        where its objects cover: error_pixel.glsl's mode_covers); outside it no pass reads the image."""
        target.clear(None, region)
        self.renderer.draw(draw_list, fbo=target.fbo, clear=False)

    def draw(self, draw_list: DrawList, target: str = "truth", scale: float = DEFAULT_SCALE) -> None:
        """Draw the mode and the map into this view's textures (`heatmap_texture` holds the picture) and add the
        figures up over tiles (`figures()` reads them). `region` (x, y, w, h) is then the part of the map that can
        differ from the background colour: a window need copy only that."""
        if target not in LIVE_TARGETS:
            raise ValueError(f"the live error view measures against {LIVE_TARGETS}, not {target!r}")
        self.renderer.make_current()
        self._targets(draw_list.size)
        probe = dataclasses.replace(draw_list, scene=draw_list.scene.with_render(background=(SENTINEL,) * 3))
        if target == "truth":
            proxies = draw_list_proxies(draw_list, (0, 0, *draw_list.size))
            region = self._region(proxies.rectangles, draw_list.size)
        else:
            region = self._region(mesh_rectangles(draw_list), draw_list.size)
        self._draw_image(self.mode, probe, region)
        self.region = region
        write_fresh(self._block, pack_error_view(scale, draw_list.scene.render.gamma, TILE))
        self._block.bind_to_uniform_block(ERROR_VIEW_BINDING)
        self.mode.colour.use(SAMPLER_UNITS["mode_image"])
        self.mode.depth.use(SAMPLER_UNITS["mode_depth"])
        self._scale.use(SAMPLER_UNITS["colour_scale"])
        if target == "truth":
            # The passes that draw into the mode's depth or test against it (the mode, the cover pass) sample
            # nothing on its unit, so it is never read and written by one draw.
            self._start_map(draw_list.size, region, proxies.overlap, proxies.polygons)
            self.exact.draw(probe, self.map.fbo, clear=False, error_map=True, proxies=proxies)
        else:
            # Phong against itself is its own image; else Phong is drawn as the mode was.
            phong = self.mode
            if draw_list.mode != "phong":
                phong = self.phong
                self._draw_image(phong, dataclasses.replace(probe, mode="phong"), region)
            phong.colour.use(SAMPLER_UNITS["target_image"])
            phong.depth.use(SAMPLER_UNITS["target_depth"])
            # The pass writes every pixel of the region; outside it neither image covers a pixel.
            map_fbo = self.map.use()
            map_fbo.scissor = region
            self._full_screen(self.map, self._vao)
            map_fbo.scissor = None
        self._reduce(region)

    def _full_screen(self, target: RenderTarget, vao: moderngl.VertexArray) -> None:
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        target.fbo.use()
        target.fbo.viewport = (0, 0, *target.size)
        vao.render(moderngl.TRIANGLES, vertices=3)

    def figures(self) -> LiveFigures:
        """RMSE, max and silhouette mismatch of the last map, from its tiles' sums."""
        self.renderer.make_current()
        data = self.tile_target.read_floats(out=self._tile_data)
        compared = int(round(float(np.sum(data[..., 2], dtype=np.float64))))
        squares = float(np.sum(data[..., 0], dtype=np.float64))
        rmse = math.sqrt(squares / (3 * compared)) if compared else math.nan
        largest = float(data[..., 1].max()) if compared else math.nan
        mismatch = int(round(float(np.sum(data[..., 3], dtype=np.float64))))
        return LiveFigures(rmse, largest, compared, mismatch)

    def read_heatmap(self) -> np.ndarray:
        """The last heatmap as uint8 (H, W, 3), row 0 at the top: the region as drawn, the background around it."""
        self.renderer.make_current()
        w, h = self._size
        out = np.empty((h, w, 3), np.uint8)
        out[:] = COLOR_BACKGROUND
        x, y, rw, rh = self.region
        if rw and rh:
            out[h - y - rh:h - y, x:x + rw] = self.map.read_rgb8(area=self.region)
        return out

    def _release_targets(self) -> None:
        for part in reversed(self._parts):  # the shared framebuffers before the targets they share
            part.release()
        self._parts, self._size = [], None

    def release(self) -> None:
        self.renderer.make_current()
        self._release_targets()
        self.exact.release()
        for thing in (self._vao, self._reduce_vao, self._cover_vao, self.program, self.reduce_program,
                      self.cover_program, self._polygon, self._scale, self._block):
            thing.release()
