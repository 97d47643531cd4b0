"""The window's error view (E): each panel's error map, its colour bar and its figures, drawn into the window.

Against the truth and Phong the map is `errorview.gpu_map.LiveErrorView`'s, at the frame rate. Against the float64
reference it is computed off the GL thread: the mode's image is drawn here, and a worker thread runs the NumPy
reference, the metric and the heatmap, one job at a time, and wakes the window when it is done; meanwhile the
panel says "computing…" over the last map it had. A job is started only when none is running, so while the view
keeps changing the latest view is computed as soon as the previous job ends, and the one the view stops on is
always computed. A legend strip of `LEGEND_HEIGHT` pixels (times the window's UI scale: `legend_sizes`) at the
bottom of each panel holds the numbers (RMSE and max of |Δ| in 8-bit levels, the silhouette mismatch) and the
colour bar labelled in 8-bit levels, drawn with Pillow's default font into a texture. No glfw here: the window
passes its wake-up call in.
"""

from __future__ import annotations

import dataclasses
import functools
import threading
from collections import OrderedDict
from concurrent.futures import Future
from pathlib import Path
from typing import Callable

import moderngl
import numpy as np

from ..draw_list import DrawList, prepare
from ..errors import LabError
from ..errorview import DEFAULT_SCALE
from ..gpu.blocks import pack_block, write_fresh
from ..gpu.renderer import Renderer
from ..gpu.resources import GpuResources
from ..gpu.target import ImageTexture
from ..image import font_of
from ..palette import COLOR_BACKGROUND, SHEET, TEXT, colour_scale
from ..paths import SHADER_DIR
from ..scene import Scene
from ..shader_abi import PLACEMENT, PLACEMENT_BINDING
from ..shader_source import stage_sources
from .glyphs import draw_text, text_width
from .panels import Viewport
from .ui_scale import BASE_FONT_PX

LEGEND_HEIGHT = 34
"""Rows at the bottom of each panel taken by the legend (numbers above the colour bar), at UI scale 1."""
FONT_SIZE = round(BASE_FONT_PX)
"""The legend's text at UI scale 1: the panel's and the HUD's size, so it reads as well from the back of a room."""
MARGIN = 3
BAR_HEIGHT = 7
COMPUTING = "computing…"
NO_MAP = "no map (the message above)"
KEPT_REFERENCE_MAPS = 8
"""Reference maps kept (the least recently shown go first), so a view already computed shows at once."""



@dataclasses.dataclass(frozen=True)
class LegendSizes:
    """The legend's measures in pixels at one UI scale: its height, the font's size, the margin, the bar's
    height (`LEGEND_HEIGHT`, `FONT_SIZE`, `MARGIN`, `BAR_HEIGHT` times the scale, rounded)."""

    height: int
    font: int
    margin: int
    bar: int

    @property
    def step(self) -> int:
        """The small offsets of the text from the margins: a pixel at scale 1."""
        return max(1, round(self.height / LEGEND_HEIGHT))


@functools.lru_cache(maxsize=32)
def legend_sizes(ui_scale: float = 1.0) -> LegendSizes:
    """The legend at `ui_scale` pixels per unit (the window's UI scale times its framebuffer's pixels per window
    unit), so that it grows with the panel, the HUD and the labels (`ui_scale.py`)."""
    k = max(float(ui_scale), 0.5)
    return LegendSizes(round(LEGEND_HEIGHT * k), round(FONT_SIZE * k), max(1, round(MARGIN * k)),
                       max(1, round(BAR_HEIGHT * k)))


def legend_rectangle(viewport: Viewport, ui_scale: float = 1.0) -> Viewport:
    """The legend's part of a panel (GL viewport): its bottom `legend_sizes(ui_scale).height` rows, or all of a
    smaller panel."""
    x, y, w, h = viewport
    return (x, y, w, min(h, legend_sizes(ui_scale).height))


@dataclasses.dataclass(frozen=True)
class PanelResult:
    """A computed reference map: its heatmap (uint8, rows top-down) and legend line, or None and the message."""

    heatmap: np.ndarray | None
    text: str


def _level(value: float) -> str:
    """8-bit levels as the legend writes them: two decimals, or two significant digits below 0.01."""
    return f"{value:.2f}" if value == 0.0 or abs(value) >= 0.01 else f"{value:.1e}"


def figures_line(label: str, rmse: float, largest: float, mismatch: int) -> str:
    """The legend's numbers: RMSE and max of |Δ| in 8-bit levels, and the silhouette mismatch."""
    if not rmse == rmse:  # NaN: no pixel both images cover
        return f"{label}: no pixel in common"
    return f"{label}: RMSE {_level(rmse)}  max {_level(largest)}  silhouette {mismatch} px"


def _shorter(text: str) -> list[str]:
    """The line, then ever shorter forms of it for a narrow panel: without the silhouette, without the label."""
    forms = [text]
    if "  silhouette" in text:
        forms.append(text.split("  silhouette")[0])
    if ": " in forms[-1]:
        forms.append(forms[-1].split(": ", 1)[1])
    return forms


@functools.lru_cache(maxsize=16)
def _legend_base(width: int, height: int, scale: float, sizes: LegendSizes) -> np.ndarray:
    """The legend without its text line: the colour bar from 0 to `scale` levels with its two ends written. It
    depends on the panel's width, the scale and the sizes only, so it is drawn once, not at every frame the
    numbers change."""
    from PIL import Image, ImageDraw

    sheet = Image.new("RGB", (width, height), SHEET)
    draw = ImageDraw.Draw(sheet)
    font = font_of(sizes.font)
    margin = sizes.margin
    low, high = "0", f"{scale:g}"
    top = height - margin - sizes.bar
    left = margin + round(draw.textlength(low, font=font)) + margin
    right = width - margin - round(draw.textlength(high, font=font)) - margin
    if right > left:
        levels = colour_scale()
        bar = levels[np.linspace(0, len(levels) - 1, right - left).round().astype(np.intp)]
        sheet.paste(Image.fromarray(np.repeat(bar[None], sizes.bar, axis=0), "RGB"), (left, top))
        beside = top - round((sizes.font - sizes.bar) / 2) - sizes.step  # the ends' numbers level with the bar
        draw.text((margin, beside), low, fill=TEXT, font=font)
        draw.text((right + margin, beside), high, fill=TEXT, font=font)
    base = np.asarray(sheet)
    base.flags.writeable = False
    return base


def legend_image(width: int, height: int, text: str, scale: float, ui_scale: float = 1.0) -> np.ndarray:
    """uint8 (height, width, 3), rows top-down: the text line (shortened to fit), then the colour bar from 0 to
    `scale` levels, both at `ui_scale` (`legend_sizes`)."""
    sizes = legend_sizes(ui_scale)
    sheet = _legend_base(width, height, scale, sizes).copy()
    forms = _shorter(text)
    fits = [t for t in forms if text_width(t, sizes.font) <= width - 2 * sizes.margin]
    draw_text(sheet, (sizes.margin, sizes.margin - sizes.step), fits[0] if fits else forms[-1], sizes.font, TEXT)
    return sheet


def message_image(width: int, height: int, text: str, ui_scale: float = 1.0) -> np.ndarray:
    """uint8 (height, width, 3), rows top-down: `text` wrapped to the width at the legend's font size, for a
    panel that has no map."""
    from PIL import Image, ImageDraw

    sizes = legend_sizes(ui_scale)
    sheet = Image.new("RGB", (width, height), SHEET)
    draw = ImageDraw.Draw(sheet)
    font = font_of(sizes.font)
    lines: list[str] = []
    for word in text.split():
        if lines and draw.textlength(f"{lines[-1]} {word}", font=font) <= width - 2 * sizes.margin:
            lines[-1] = f"{lines[-1]} {word}"
        else:
            lines.append(word)
    draw.multiline_text((sizes.margin, sizes.margin), "\n".join(lines), fill=TEXT, font=font)
    return np.asarray(sheet)


def _reference_map(image: np.ndarray, covered: np.ndarray, draw_list: DrawList,
                   scale: float) -> tuple[np.ndarray, tuple]:
    """The worker's job: the float64 reference of the draw list, the metric, the heatmap (no GL)."""
    from ..errorview.errormap import error_map_of
    from ..errorview.heatmap import heatmap
    from ..reference.render import render_draw_list

    reference, owner = render_draw_list(draw_list, return_coverage=True)
    m = error_map_of(image, covered, reference, owner >= 0, draw_list.mode, "reference", draw_list.scene.render.gamma)
    f = m.figures
    return heatmap(m, scale), (f.rmse_8bit, f.max_8bit, f.silhouette_mismatch)


class ErrorLayer:
    """Draws the error view of a window's panels into its screen; `poll()` says when a reference map arrived."""

    def __init__(self, resources: GpuResources, wake: Callable[[], None] = lambda: None):
        self.ctx = ctx = resources.ctx
        self._programs_of = resources.programs
        self.wake = wake
        self._live = None
        self._live_for: Renderer | None = None
        self._programs: dict[Path, tuple[moderngl.Program, moderngl.VertexArray]] = {}
        self._placement = ctx.buffer(reserve=len(pack_block(PLACEMENT, {"texels": np.zeros(4)})))
        self._textures: dict[tuple[str, int], ImageTexture] = {}
        self._uploaded: dict[tuple[str, int], object] = {}
        self._running: tuple[tuple, str, Future] | None = None
        self._reference: OrderedDict[tuple, PanelResult] = OrderedDict()
        self._arrived = False
        self.last_text: list[str] = []
        """Each panel's line of the last draw, the message whole where there is no map (the title and the HUD)."""
        self.triangles = 0
        """The triangles of the last panel drawn (every panel draws the same scene)."""
        self.ui_scale = 1.0
        """The legend's pixels per unit: a window sets its UI scale times its framebuffer's pixels per window unit."""

    def legend_height(self) -> int:
        """The rows the legend takes at the bottom of a panel (of one at least that tall)."""
        return legend_sizes(self.ui_scale).height

    # -- GL helpers ----------------------------------------------------------------------------

    @staticmethod
    def _shader_dir(renderer: Renderer) -> Path:
        """The renderer's folder when it holds the error view's shaders (edited copies), else the shipped ones."""
        folder = Path(renderer.shader_dir)
        return folder if (folder / "exact.frag").is_file() and (folder / "panel_image.frag").is_file() else SHADER_DIR

    def _blit_program(self, shader_dir: Path) -> tuple[moderngl.Program, moderngl.VertexArray]:
        entry = self._programs.get(shader_dir)
        if entry is None:
            files = {"vertex": "fullscreen.vert", "fragment": "panel_image.frag"}
            program = self._programs_of.hold(stage_sources(files, shader_dir))
            program["Placement"].binding = PLACEMENT_BINDING
            program["image"].value = 0
            entry = self._programs[shader_dir] = (program, self.ctx.vertex_array(program, []))
        return entry

    def _live_view(self, renderer: Renderer):
        from ..errorview.gpu_map import LiveErrorView

        if self._live_for is not renderer:
            if self._live is not None:
                self._live.release()
            self._live = LiveErrorView(renderer, self._shader_dir(renderer))
            self._live_for = renderer
        return self._live

    def _texture(self, slot: tuple[str, int], size: tuple[int, int]) -> ImageTexture:
        texture = self._textures.get(slot)
        if texture is None or texture.size != tuple(size):
            if texture is not None:
                texture.release()
            texture = self._textures[slot] = ImageTexture(self.ctx, size)
            self._uploaded.pop(slot, None)
        return texture

    def _upload(self, slot: tuple[str, int], size: tuple[int, int], key: object,
                image: Callable[[], np.ndarray]) -> ImageTexture:
        """The slot's texture holding `image()` (8-bit RGB, rows top-down, `size` = (w, h)), made and written
        only when `key` changed."""
        texture = self._texture(slot, size)
        if self._uploaded.get(slot) != key:
            texture.write(image())
            self._uploaded[slot] = key
        return texture

    def _blit(self, screen: moderngl.Framebuffer, texture: moderngl.Texture | ImageTexture, rect: Viewport,
              shader_dir: Path, part: Viewport | None = None) -> None:
        """The texture into `rect` of the screen, pixel for pixel; `part` (in the texture's pixels) copies only that."""
        program, vao = self._blit_program(shader_dir)
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)
        screen.use()
        corner = (0, 0)
        if part is not None:
            rect, corner = (rect[0] + part[0], rect[1] + part[1], part[2], part[3]), part[:2]
            if rect[2] <= 0 or rect[3] <= 0:
                return
        screen.viewport = rect
        write_fresh(self._placement, pack_block(PLACEMENT, {"texels": np.array([*corner, *rect[2:]], float)}))
        self._placement.bind_to_uniform_block(PLACEMENT_BINDING)
        texture.use(0)
        vao.render(moderngl.TRIANGLES, vertices=3)

    # -- the reference, off the GL thread ------------------------------------------------------

    def _reference_result(self, renderer: Renderer, draw_list: DrawList, key: tuple, scale: float,
                          label: str) -> PanelResult | None:
        """The panel's reference map if computed; else starts it when no job is running, and returns None."""
        self._collect()
        if key in self._reference:
            self._reference.move_to_end(key)
            return self._reference[key]
        if self._running is None:
            from .. import budget
            from ..compare import gpu_pass

            try:
                budget.check(budget.Need("the error view against the reference", draw_list.size, budget.REFERENCE))
                image, covered, _ = gpu_pass(renderer, draw_list)
            except LabError as exc:
                self._store(key, PanelResult(None, str(exc)))
                return self._reference[key]
            self._running = (key, label, self._start(_reference_map, image, covered, draw_list, scale))
        return None

    def _start(self, job: Callable, *args: object) -> Future:
        """Runs `job` in a daemon thread (quitting the window does not wait for it), then wakes the window."""
        future: Future = Future()

        def run() -> None:
            try:
                future.set_result(job(*args))
            except BaseException as exc:  # handed to the GL thread, which reports it
                future.set_exception(exc)
            self.wake()

        threading.Thread(target=run, name="shading-lab-reference", daemon=True).start()
        return future

    def _store(self, key: tuple, result: PanelResult) -> None:
        self._reference[key] = result
        while len(self._reference) > KEPT_REFERENCE_MAPS:
            self._reference.popitem(last=False)

    def _collect(self) -> None:
        if self._running is None or not self._running[2].done():
            return
        key, label, future = self._running
        self._running = None
        self._arrived = True
        try:
            heat, (rmse, largest, mismatch) = future.result()
        except LabError as exc:
            self._store(key, PanelResult(None, str(exc)))
            return
        self._store(key, PanelResult(heat, figures_line(label, rmse, largest, mismatch)))

    def poll(self) -> bool:
        """Whether a reference map arrived since the last call (the window should draw again)."""
        self._collect()
        arrived, self._arrived = self._arrived, False
        return arrived

    # -- drawing -------------------------------------------------------------------------------

    def draw(self, renderer: Renderer, scene: Scene, target: str, panels: list[tuple[str, Viewport]],
             screen: moderngl.Framebuffer, size: tuple[int, int]) -> None:
        """Each panel's error map of `scene` in its mode against `target`, with its legend (the colour bar from 0
        to `DEFAULT_SCALE` levels), into `screen`."""
        scale = DEFAULT_SCALE
        shader_dir = self._shader_dir(renderer)
        screen.use()
        screen.viewport = (0, 0, *size)
        screen.clear(*(np.array(COLOR_BACKGROUND) / 255.0), 1.0, depth=1.0)
        self.last_text = []
        for index, (mode, viewport) in enumerate(panels):
            draw_list = prepare(scene, mode=mode, size=viewport[2:])
            self.triangles = sum(item.mesh.triangle_count for item in draw_list.items)
            label = f"{mode} vs {target}"
            map_texture, text, message, part = self._panel(renderer, draw_list, target, scale, label, index)
            legend = legend_rectangle(viewport, self.ui_scale)
            if map_texture is not None:
                self._blit(screen, map_texture, viewport, shader_dir, part)
            elif message is not None and viewport[3] > legend[3]:
                area = (viewport[0], viewport[1] + legend[3], viewport[2], viewport[3] - legend[3])
                texture = self._upload(("message", index), area[2:], (message, self.ui_scale),
                                       lambda: message_image(area[2], area[3], message, self.ui_scale))
                self._blit(screen, texture, area, shader_dir)
            if callable(text):
                text = text()
            texture = self._upload(("legend", index), legend[2:], (text, scale, self.ui_scale),
                                   lambda: legend_image(legend[2], legend[3], text, scale, self.ui_scale))
            self._blit(screen, texture, legend, shader_dir)
            self.last_text.append(f"{label}: {message}" if message is not None else text)

    def _panel(self, renderer: Renderer, draw_list: DrawList, target: str, scale: float, label: str,
               index: int) -> tuple[moderngl.Texture | ImageTexture | None, str | Callable[[], str], str | None,
                                   Viewport | None]:
        """The panel's map texture (or None), its legend line, the message when there is no map, and the part of
        the map that differs from the background the screen was cleared to (None: all of it). The live map's
        line is a call that reads its figures back, made after the map is queued to the screen: the read-back
        waits for the GPU, and the copy of the map then runs while the legend is drawn."""
        if target == "reference":
            key = (draw_list.scene, draw_list.mode, draw_list.size, scale, label)
            result = self._reference_result(renderer, draw_list, key, scale, label)
            if result is None:
                shown = self._uploaded.get(("reference", index))
                texture = self._textures.get(("reference", index))
                keep = texture is not None and shown is not None and texture.size == tuple(draw_list.size)
                return (texture if keep else None), f"{label}: {COMPUTING}", None, None
            if result.heatmap is None:
                return None, f"{label}: {NO_MAP}", result.text, None
            heat = result.heatmap
            return self._upload(("reference", index), draw_list.size, key, lambda: heat), result.text, None, None
        if target == "truth":
            from ..errorview.exact import require_exact

            try:
                require_exact(draw_list)
            except LabError as exc:
                return None, f"{label}: {NO_MAP}", str(exc), None
        live = self._live_view(renderer)
        live.draw(draw_list, target, scale)

        def line() -> str:
            f = live.figures()
            return figures_line(label, f.rmse_8bit, f.max_8bit, f.silhouette_mismatch)

        return live.heatmap_texture, line, None, live.region

    def release(self) -> None:
        """Frees the GL objects; a running job finishes on its own and wakes nothing."""
        self.wake = lambda: None
        if self._live is not None:
            self._live.release()
        for program, vao in self._programs.values():
            vao.release()
            program.release()
        for texture in self._textures.values():
            texture.release()
        self._placement.release()
