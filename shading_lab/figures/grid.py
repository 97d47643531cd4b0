"""Parameter sweeps: a grid of panels, each exactly what `render --set PATH=VALUE` draws for its cell.

One `Sweep` is a row of panels; two are rows × columns; several modes of a one-dimensional sweep give one
row per mode. Every cell's scene is built first with `Scene.with_values` (the loader's rules and messages),
so a bad value is refused before anything is drawn; then one `Renderer` draws every panel. `grid(...)` is the
command's sheet from Python (`shading_lab.grid`), shown by a notebook as that PNG.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Protocol, Sequence

import numpy as np

from .. import budget
from ..display import Picture
from ..draw_list import prepare
from ..errors import LabError, SceneError
from ..paths import SHADER_DIR
from ..scene import TERMS, Scene, load_scene, parse_modes
from ..scene.edit import parse_set
from .labels import font_of, terms_words

GAP = 4
BACKGROUND = (24, 24, 24)
INK = (235, 235, 235)
MODE_PATH = "mode"
"""The row header's name when the rows are the modes of a one-dimensional sweep."""
_OPEN, _CLOSE, _QUOTES = "[{", "]}", "\"'"


class Steps(Protocol):
    def step(self, what: str = "") -> None: ...


@dataclass(frozen=True)
class Sweep:
    """One axis: a key path and its values (as TOML read them) with the text each was written as."""

    path: str
    values: tuple[Any, ...]
    texts: tuple[str, ...]


@dataclass(frozen=True)
class Cell:
    scene: Scene
    mode: str | None
    """None: the cell scene's own [render] mode."""


@dataclass(frozen=True)
class Grid:
    """The cells row by row with the headers that name them."""

    cells: tuple[tuple[Cell, ...], ...]
    rows: Sweep
    columns: Sweep


def split_top_level(text: str) -> list[str]:
    """'[1,0,0],[0,1,0]' -> ['[1,0,0]', '[0,1,0]']: commas inside brackets, braces or quotes do not split."""
    items, depth, quote, start = [], 0, "", 0
    for i, ch in enumerate(text):
        if quote:
            quote = "" if ch == quote else quote
        elif ch in _QUOTES:
            quote = ch
        elif ch in _OPEN:
            depth += 1
        elif ch in _CLOSE:
            depth = max(0, depth - 1)
        elif ch == "," and depth == 0:
            items.append(text[start:i])
            start = i + 1
    items.append(text[start:])
    return [item.strip() for item in items]


def parse_vary(argument: str) -> Sweep:
    """'objects[0].material.shininess=1,10,100' -> a Sweep; each value read by `--set`'s TOML rule."""
    path, eq, text = argument.partition("=")
    if not eq or not path.strip() or not text.strip():
        raise SceneError(f"--vary {argument!r}: PATH=V1,V2,... was expected (e.g. --vary "
                         "objects[0].material.shininess=1,10,100), but the path or the values are missing.")
    values, texts = [], []
    for item in split_top_level(text):
        if not item:
            raise SceneError(f"--vary {argument!r}: an empty value between commas; one TOML value per comma-"
                             "separated item was expected.")
        try:
            values.append(parse_set(f"{path.strip()}={item}")[1])
        except SceneError as exc:
            raise SceneError(str(exc).replace("--set ", "--vary ", 1)) from None
        texts.append(item)
    return Sweep(path.strip(), tuple(values), tuple(texts))


OVERRIDDEN = {"render.mode": "mode", "render.specular": "specular", "render.size": "size"}
"""The key paths a grid's own option replaces in every panel, by the option's name (--mode, mode=...)."""


def _normalized(sweep: Sweep) -> Sweep:
    """The sweep with its key path spelt as the loader spells it: objects[00] and objects[0] are one key."""
    from ..scene.edit import brief, parse_path, show_path

    return dataclasses.replace(sweep, path=show_path(parse_path(sweep.path, f"--vary {brief(sweep.path)}")))


def _overlaps(a: str, b: str) -> bool:
    """One key path is the other or holds it (render and render.mode; objects[0] and objects[0].material)."""
    return a == b or b.startswith(a + ".") or b.startswith(a + "[") or a.startswith(b + ".") or a.startswith(b + "[")


def build_grid(scene: Scene, sweeps: list[Sweep], modes: list[str | None],
               options: Mapping[str, str] | None = None) -> Grid:
    """Every cell's scene, validated by the loader (a SceneError names the --vary value), before any drawing.

    A 1-D sweep gives a row per mode; a 2-D sweep takes one mode (several: a LabError). Paths are compared as the
    loader spells them. `options` names each option given that replaces a key in every panel ("mode": "--mode");
    a sweep of that key is refused (its panels would all look alike under different labels)."""
    if not 1 <= len(sweeps) <= 2:
        raise LabError(f"grid takes one or two --vary (rows, or rows × columns); {len(sweeps)} were given.")
    written = [s.path for s in sweeps]
    sweeps = [_normalized(s) for s in sweeps]
    if len(sweeps) == 2 and _overlaps(sweeps[0].path, sweeps[1].path):
        same = sweeps[0].path == sweeps[1].path
        raise LabError(f"the sweeps of {written[0]} and {written[1]} "
                       f"{f'name the same key, {sweeps[0].path}' if same else 'overlap (one key holds the other)'}; "
                       "two different keys were expected.")
    for sweep in sweeps:
        for key, name in OVERRIDDEN.items():
            if (options or {}).get(name) and _overlaps(sweep.path, key):
                flag = options[name]
                raise LabError(f"the sweep of {sweep.path} changes {key}, but {flag} sets {key} for every panel, so "
                               f"the panels would be drawn alike under different labels; the sweep or {flag}, not "
                               "both, was expected.")
    if len(sweeps) == 2 and len(modes) > 1:
        raise LabError(f"a two-dimensional grid draws one mode, but --mode asked for {', '.join(map(str, modes))}; "
                       "run grid once per mode (or vary render.mode as one of the two axes).")

    def cell(values: dict[str, tuple[Any, str]], mode: str | None) -> Cell:
        origins = {p: f"--vary {p}={text}" for p, (_, text) in values.items()}
        return Cell(scene.with_values({p: v for p, (v, _) in values.items()}, origins), mode)

    first = sweeps[0]
    pairs = list(zip(first.values, first.texts))
    if len(sweeps) == 1:
        names = tuple(m or scene.render.mode for m in modes)
        cells = tuple(tuple(cell({first.path: p}, m) for p in pairs) for m in modes)
        return Grid(cells, Sweep(MODE_PATH, names, names), first)
    second = sweeps[1]
    cells = tuple(tuple(cell({first.path: p, second.path: q}, modes[0]) for q in zip(second.values, second.texts))
                  for p in pairs)
    return Grid(cells, first, second)


def _flat(grid: Grid) -> list[Cell]:
    return [c for row in grid.cells for c in row]


def panel_size(grid: Grid, size: tuple[int, int] | None) -> tuple[int, int]:
    """The one (W, H) of every panel; a sweep that changes render.size without --size is refused."""
    if size is not None:
        return size
    sizes = {c.scene.render.size for c in _flat(grid)}
    if len(sizes) > 1:
        raise LabError("the grid's panels would have different sizes (" + ", ".join(f"{w}x{h}" for w, h in
                       sorted(sizes)) + "); one size for every panel was expected (a sheet's panels share one size, "
                       "so render.size cannot be swept).")
    return sizes.pop()


def render_grid(grid: Grid, eight_bit: bool, specular: str | None = None, size: tuple[int, int] | None = None,
                backend: str = "auto", progress: Steps | None = None, shader_dir: Path = SHADER_DIR) -> np.ndarray:
    """(rows, cols, H, W, 3) panels on one context: uint8 as `render -o .png` writes them, or float32 radiance
    as `render -o .npy` does."""
    from ..gpu.renderer import Renderer, eight_bit_target
    from ..nonfinite import warn, warn_drawn

    size = panel_size(grid, size)
    flat = _flat(grid)
    float_target = not eight_bit or any(eight_bit_target(c.scene.render.gamma, shader_dir) == "float32" for c in flat)
    budget.check(budget.image_need("grid", size, len(flat), not eight_bit, float_target))
    panels = []
    with Renderer(backend=backend, target="float32" if float_target else "rgba8", shader_dir=shader_dir) as renderer:
        for i, c in enumerate(flat):
            renderer.draw(prepare(c.scene, mode=c.mode, specular=specular, size=size))
            panels.append(renderer.read_rgb8(c.scene.render.gamma) if eight_bit else renderer.read())
            if progress is not None:
                progress.step(f"panel {i + 1}")
        warn_drawn(renderer.nonfinite_pixels, f"the {len(flat)} panels")
    if not eight_bit:
        warn(np.stack(panels), f"the {len(flat)} panels", "kept as they are in the .npy file")
    rows, cols = len(grid.cells), len(grid.cells[0])
    return np.stack(panels).reshape(rows, cols, *panels[0].shape)


def _one(values: set) -> Any:
    return next(iter(values)) if len(values) == 1 else None


def title(grid: Grid, name: str, specular: str | None) -> str:
    """What holds for the whole sheet: the scene, the mode (unless the rows are the modes), the specular
    variant and p where one value holds for every panel."""
    flat = _flat(grid)
    parts = [name]
    mode = _one({c.mode or c.scene.render.mode for c in flat})
    parts.append(f"{mode} mode" if mode else "modes by row" if grid.rows.path == MODE_PATH else "modes vary")
    terms = _one({c.scene.render.terms for c in flat})
    if terms is not None and "specular" not in terms:
        parts.append("no specular term")
    else:
        variant = _one({specular or c.scene.render.specular for c in flat})
        parts.append(f"{variant} specular" if variant else "specular varies")
        p = _one({o.material.shininess for c in flat for o in c.scene.objects})
        if p is not None:
            parts.append(f"p = {p:g}")
    if terms is not None and terms != TERMS:
        parts.append(terms_words(terms))
    return " · ".join(parts)


def header_heights(panel_h: int) -> tuple[int, int]:
    """(line, top): one text line's height, and the title plus column headers above the panels (three lines)."""
    line = max(18, panel_h // 14)
    return line, 3 * line


def sheet(panels: np.ndarray, grid: Grid, heading: str) -> Picture:
    """uint8 panels (rows, cols, H, W, 3) as one labelled picture: the heading on top, then the column path and
    each column's value, the row path and each row's value on the left; panels `GAP` pixels apart.

    The panels are copied in NumPy, the background filled only in the gaps, and only the header strips go
    through Pillow: a sheet of 16 large panels would otherwise spend a good part of the drawing time on copies."""
    from PIL import Image, ImageDraw

    rows, cols, h, w = panels.shape[:4]
    line, top = header_heights(h)
    font = font_of(max(12, int(line * 0.7)))
    probe = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    left = int(max(probe.textlength(t, font=font) for t in (grid.rows.path, *grid.rows.texts))) + 2 * GAP
    grid_w = cols * w + (cols - 1) * GAP
    out = np.empty((top + rows * h + (rows - 1) * GAP, left + grid_w, 3), np.uint8)
    for r in range(rows):
        y = top + r * (h + GAP)
        out[y + h:y + h + GAP] = BACKGROUND
        for c in range(cols):
            x = left + c * (w + GAP)
            out[y:y + h, x:x + w] = panels[r, c]
            out[y:y + h, x + w:x + w + GAP] = BACKGROUND
    pad = line * 0.12

    def centred(draw: ImageDraw.ImageDraw, text: str, x0: float, width: float, y: float) -> None:
        draw.text((x0 + (width - draw.textlength(text, font=font)) / 2, y), text, fill=INK, font=font)

    header = Image.new("RGB", (out.shape[1], top), BACKGROUND)
    draw = ImageDraw.Draw(header)
    centred(draw, heading, 0, header.width, pad)
    centred(draw, grid.columns.path, left, grid_w, line + pad)
    draw.text((GAP, 2 * line + pad), grid.rows.path, fill=INK, font=font)
    for c, text in enumerate(grid.columns.texts):
        centred(draw, text, left + c * (w + GAP), w, 2 * line + pad)
    side = Image.new("RGB", (left, out.shape[0] - top), BACKGROUND)
    draw = ImageDraw.Draw(side)
    for r, text in enumerate(grid.rows.texts):
        centred(draw, text, 0, left, r * (h + GAP) + (h - line) / 2)
    out[:top] = np.asarray(header)
    out[top:, :left] = np.asarray(side)
    return Picture(out)


def value_text(value: Any) -> str:
    """A header's text for a value given from Python: a word as it is, anything else as TOML/JSON writes it."""
    return value if isinstance(value, str) else json.dumps(value, default=repr)


def _python_value(value: Any) -> Any:
    """NumPy scalars and arrays as the Python numbers and lists a TOML file would give."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (list, tuple)):
        return [_python_value(v) for v in value]
    return value


def api_sweeps(vary: Any) -> list[Sweep]:
    """`grid(vary=...)` checked: a dict of one or two key paths, each with a list (tuple, array, range) of values."""
    from ..errors import ArgumentError

    example = "e.g. vary={'objects[0].material.shininess': [1, 10, 100]}"
    if not isinstance(vary, Mapping) or not 1 <= len(vary) <= 2:
        raise ArgumentError(f"grid(vary={vary!r}): a dict of one or two key paths, each with a list of values, was "
                            f"expected ({example}).")
    sweeps = []
    for path, values in vary.items():
        if not isinstance(path, str):
            raise ArgumentError(f"grid(vary=...): the key {path!r} is not a key path; a string like "
                                f"'objects[0].material.shininess' was expected ({example}).")
        if isinstance(values, (str, bytes, Mapping)) or not isinstance(values, (Sequence, np.ndarray, range)):
            raise ArgumentError(f"grid(vary=...): {path} has the value {values!r}; a list of values (a row of panels) "
                                f"was expected ({example}).")
        values = [_python_value(v) for v in values]
        if not values:
            raise ArgumentError(f"grid(vary=...): {path} has no values; one or more values per key path were "
                                "expected.")
        sweeps.append(Sweep(path, tuple(values), tuple(value_text(v) for v in values)))
    return sweeps


def grid(scene: Scene | str | Path, vary: Mapping[str, Sequence[Any]], mode: str | list[str] | None = None,
         specular: str | None = None, size: tuple[int, int] | None = None, backend: str = "auto",
         shader_dir: Path = SHADER_DIR) -> Picture:
    """The labelled sheet `shading-lab grid` writes, from Python (a notebook shows it as that PNG).

    `vary` maps one key path to its values (a row of panels; several modes: a row per mode), or two paths
    (rows × columns, one mode): `grid("scene.toml", {"objects[0].material.shininess": [1, 10, 100]})`.
    """
    from ..errors import ArgumentError
    from ..draw_list import check_overrides

    if not isinstance(scene, Scene):
        if not isinstance(scene, (str, Path)):
            raise ArgumentError(f"grid() takes a Scene or the path of a scene file, not {type(scene).__name__}.")
        scene = load_scene(scene)
    sweeps = api_sweeps(vary)
    check_overrides(specular=specular, size=size)
    try:
        modes: list[str | None] = [None] if mode is None else list(parse_modes(mode))
    except (ValueError, TypeError) as exc:
        raise ArgumentError(f"grid(mode={mode!r}): {exc}.") from None
    options = {name: f"grid({name}={value!r})" for name, value in (("mode", mode), ("specular", specular),
                                                                   ("size", size)) if value is not None}
    built = build_grid(scene, sweeps, modes, options)
    panels = render_grid(built, eight_bit=True, specular=specular, size=size, backend=backend, shader_dir=shader_dir)
    name = scene.path.name if scene.path else "scene"
    return sheet(panels, built, title(built, name, specular))


def sidecar(grid: Grid, scene: Scene, specular: str | None, size: tuple[int, int]) -> str:
    """The JSON beside an NPY grid: what each axis of (rows, cols, H, W, 3) holds."""
    flat = _flat(grid)
    data = {
        "scene": str(scene.path) if scene.path else None,
        "shape": [len(grid.cells), len(grid.cells[0]), size[1], size[0], 3],
        "rows": {"path": grid.rows.path, "values": list(grid.rows.values)},
        "columns": {"path": grid.columns.path, "values": list(grid.columns.values)},
        "modes": [[c.mode or c.scene.render.mode for c in row] for row in grid.cells],
        "specular": sorted({specular or c.scene.render.specular for c in flat}),
    }
    return json.dumps(data, indent=2, default=str) + "\n"
