"""Scanline profiles: the radiance along one row or column of the image, one curve per shading mode.

The values are exactly those `render -o OUT.npy` writes (float32 linear radiance, before the 8-bit clamp
and any gamma), read from the same renderer. Gouraud's linear interpolation shows as a straight segment
per triangle with a kink at every edge, the origin of Mach bands, and as the highlight it misses.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..atomic_io import save_text
from ..draw_list import DrawList, prepare
from ..errors import LabError
from ..image import to_8bit
from ..paths import SHADER_DIR
from ..scene import Scene

AXES = ("row", "column")
CHANNELS = ("r", "g", "b")


@dataclass(frozen=True)
class Profile:
    """The rendered images and which line of them is profiled."""

    axis: str
    index: int
    modes: tuple[str, ...]
    images: tuple[np.ndarray, ...]
    gamma: float | None = None
    edges: np.ndarray = field(default_factory=lambda: np.zeros(0))
    """Where the line crosses an edge of a front-facing triangle, in pixels along the line (pixel i's centre at i)."""

    @property
    def values(self) -> tuple[np.ndarray, ...]:
        """Per mode, the (length, 3) float32 radiance along the line (left to right, or top to bottom)."""
        return tuple(scanline(image, self.axis, self.index) for image in self.images)

    @property
    def coloured(self) -> bool:
        """Whether R, G and B differ anywhere on the line, so that one curve per channel is needed."""
        return any(bool(np.any(v != v[:, :1])) for v in self.values)


def scanline(image: np.ndarray, axis: str, index: int) -> np.ndarray:
    """Row `index` (row 0 at the top) or column `index` (0 at the left) of an (H, W, 3) image."""
    return image[index, :, :] if axis == "row" else image[:, index, :]


def check_line(axis: str, index: int, size: tuple[int, int]) -> None:
    """A LabError when the line lies outside a (width, height) image."""
    if axis not in AXES:
        raise ValueError(f"axis must be one of {AXES}, not {axis!r}")
    extent = size[1] if axis == "row" else size[0]
    if not 0 <= index < extent:
        what = "high" if axis == "row" else "wide"
        raise LabError(f"--{axis} {index} lies outside the {extent}-pixel-{what} image; a {axis} from 0 to "
                       f"{extent - 1} was expected (the size is {size[0]}x{size[1]}).")


def render_profile(scene: Scene, modes: list[str], axis: str, index: int, specular: str | None = None,
                   size: tuple[int, int] | None = None, backend: str = "auto",
                   shader_dir: Path = SHADER_DIR) -> Profile:
    """Render the scene in each mode on one context (as `render` does to NPY) and keep the line to profile."""
    from ..nonfinite import MARK_NAME, warn
    from ..render_api import render_modes

    check_line(axis, index, size or scene.render.size)
    images = render_modes(scene, modes, specular=specular, size=size, backend=backend, shader_dir=shader_dir)
    for mode, image in zip(modes, images):
        warn(image, f"the {mode} image", f"drawn {MARK_NAME} in the plot, written as nan or inf in the CSV")
    edges = edge_crossings(prepare(scene, mode=modes[0], specular=specular, size=size), axis, index)
    return Profile(axis, index, tuple(modes), tuple(images), scene.render.gamma, edges)


def edge_crossings(draw_list: DrawList, axis: str, index: int) -> np.ndarray:
    """Sorted positions where the line through the centres of row/column `index` crosses a triangle edge.

    Triangles facing away (when culled) or reaching behind the eye are left out; hidden ones are not, so on
    overlapping objects some marks fall on an edge that is not seen."""
    w, h = draw_list.size
    line = index + 0.5
    found = []
    for item in draw_list.items:
        clip = np.c_[item.mesh.vertices, np.ones(len(item.mesh.vertices))] @ (draw_list.projection @ item.modelview).T
        faces = item.mesh.faces
        usable = np.all(clip[faces, 3] > 0, axis=1)
        ndc = clip[:, :2] / np.where(clip[:, 3:] > 0, clip[:, 3:], 1.0)
        if item.cull_back:
            a, b, c = (ndc[faces[:, i]] for i in range(3))
            usable &= (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]) > 0
        pixel = np.c_[(ndc[:, 0] + 1.0) / 2.0 * w, (1.0 - ndc[:, 1]) / 2.0 * h]
        across, along = (1, 0) if axis == "row" else (0, 1)
        for i, j in ((0, 1), (1, 2), (2, 0)):
            p, q = pixel[faces[usable, i]], pixel[faces[usable, j]]
            dp, dq = p[:, across] - line, q[:, across] - line
            hit = dp * dq < 0
            t = dp[hit] / (dp[hit] - dq[hit])
            found.append(p[hit, along] + t * (q[hit, along] - p[hit, along]) - 0.5)
    positions = np.concatenate(found) if found else np.zeros(0)
    extent = w if axis == "row" else h
    positions = positions[(positions > -0.5) & (positions < extent - 0.5)]
    return np.unique(np.round(positions, 3))


def _number(value: np.float32) -> str:
    return np.format_float_positional(np.float32(value), unique=True, trim="-")


def profile_csv(profile: Profile) -> str:
    """One row per pixel on the line: its position, then R, G, B of each mode, as shortest exact float32."""
    position = "x" if profile.axis == "row" else "y"
    header = [position] + [f"{mode}_{c}" for mode in profile.modes for c in CHANNELS]
    values = profile.values
    lines = [",".join(header)]
    for i in range(values[0].shape[0]):
        lines.append(",".join([str(i)] + [_number(v[i, c]) for v in values for c in range(3)]))
    return "\n".join(lines) + "\n"


def save_profile_csv(path: str | Path, profile: Profile) -> Path:
    return save_text(path, profile_csv(profile))


def profile_png(profile: Profile, title: str = "") -> bytes:
    """The curves above the images (as the PNG shows them), the profiled line marked on each, as PNG bytes drawn
    in memory: `profile` draws them before it writes any file, so a plot that fails leaves the CSV as it was."""
    from .mpl import MODE_COLORS, figure_png, pyplot

    plt = pyplot("the profile plot")
    values = profile.values
    channels = [0, 1, 2] if profile.coloured else [0]
    h, w = profile.images[0].shape[:2]
    n = len(profile.modes)
    panel_w = 3.2 if n > 1 else 5.6
    fig_w = max(6.4, panel_w * n)
    curve_h, image_h = (1.6 if profile.coloured else 2.2), min(panel_w * h / w, 6.0)
    fig = plt.figure(figsize=(fig_w, curve_h * len(channels) + image_h + 0.6))
    grid = fig.add_gridspec(len(channels) + 1, n, height_ratios=[curve_h] * len(channels) + [image_h])
    position = "x (pixels from the left)" if profile.axis == "row" else "y (pixels from the top)"
    for row, c in enumerate(channels):
        ax = fig.add_subplot(grid[row, :])
        for mode, v in zip(profile.modes, values):
            ax.plot(np.arange(v.shape[0]), v[:, c], color=MODE_COLORS[mode], linewidth=1.0, label=mode)
        for k, x in enumerate(profile.edges):
            ax.axvline(x, color="#bbbbbb", linewidth=0.6, zorder=0, label="triangle edge" if k == 0 else None)
        if max(float(v[:, c].max()) for v in values) > 1.0:
            ax.axhline(1.0, color="#999999", linewidth=0.7, linestyle=":", label="1 (the PNG clamps above)")
        name = f"radiance {CHANNELS[c].upper()}" if profile.coloured else "radiance (R = G = B)"
        ax.set_ylabel(name, fontsize=8)
        ax.set_xlim(0, max(1, v.shape[0] - 1))  # one pixel: (0, 0) would be a singular range
        ax.tick_params(labelsize=7)
        ax.grid(True, linewidth=0.3, alpha=0.5)
        if row == 0:
            first = ax
            if title:
                ax.set_title(title, fontsize=9)
        if row == len(channels) - 1:
            ax.set_xlabel(position, fontsize=8)
    legend = {label: handle for a in fig.axes for handle, label in zip(*a.get_legend_handles_labels())}
    first.legend(legend.values(), legend.keys(), fontsize=7, loc="upper right", frameon=False)
    for i, (mode, image) in enumerate(zip(profile.modes, profile.images)):
        ax = fig.add_subplot(grid[len(channels), i])
        ax.imshow(to_8bit(image, profile.gamma), interpolation="nearest")
        mark = ax.axhline if profile.axis == "row" else ax.axvline
        mark(profile.index, color="#ffd400", linewidth=0.8, alpha=0.7)
        ax.set_title(mode, fontsize=8, color=MODE_COLORS[mode])
        ax.set_xticks([])
        ax.set_yticks([])
    fig.tight_layout()
    return figure_png(fig)
