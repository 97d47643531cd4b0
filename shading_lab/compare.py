"""GPU image against the NumPy reference: coverage masks, 8-bit differences, the tolerance (the diff images are
`figures.diff_image`'s).

The tolerance is stated once, here (docs/compare.md gives the reasons):

* on pixels covered by the same object in both images, eroded by `EROSION_PX`, every channel of the
  8-bit images differs by at most `MAX_ABS_DIFF_8BIT` levels;
* the coverage differs on at most `MAX_COVERAGE_MISMATCH_SHARE` of all pixels, and only along edges:
  every pixel covered in one image only has a neighbour whose reference coverage differs from its own.
  In flat mode a pixel on an edge between two triangles that the GPU gave to the other triangle (its
  GPU colour is that triangle's reference colour, seen at a neighbour that matches) is counted here
  too, not as a colour difference: an edge within float32 rounding of a pixel centre may fall either
  way, and the two sides of a flat-shaded edge differ by far more than the colour tolerance.

GPU coverage is read from the GPU itself: the draw list is drawn with the clear colour `SENTINEL`, a
radiance no shading produces (every term of the model is at least 0), so a pixel is covered exactly
when it no longer holds the sentinel. The reference reports its coverage directly (its owner map).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .draw_list import DrawList
from .image import to_8bit
from .metrics import ErrorFigures, error_figures
from .modes import mode as mode_entry

if TYPE_CHECKING:
    from .gpu.renderer import Renderer
    from .reference.render import ReferenceImage

MAX_ABS_DIFF_8BIT = 2
"""Largest |Δ| allowed in any channel of the 8-bit images, in levels of 1/255."""
MAX_COVERAGE_MISMATCH_SHARE = 0.001
"""Largest share of all pixels whose coverage may differ between GPU and reference (0.1 %)."""
EROSION_PX = 1
"""Width of the band along every coverage boundary that the colour comparison leaves out."""
SENTINEL = -1.0
"""Clear value of the GPU's float32 target while comparing: no shading produces a negative radiance."""


@dataclass(frozen=True)
class Tolerance:
    """What a comparison allows; the defaults are the lab's tolerance."""

    max_abs_diff: int = MAX_ABS_DIFF_8BIT
    max_coverage_share: float = MAX_COVERAGE_MISMATCH_SHARE
    erosion_px: int = EROSION_PX

    def describe(self) -> str:
        return (f"max |Δ| ≤ {self.max_abs_diff}/255 per channel (8-bit) on the common coverage eroded by "
                f"{self.erosion_px} px; coverage may differ on ≤ {100 * self.max_coverage_share:g} % of pixels, "
                "only along edges")


TOLERANCE = Tolerance()


@dataclass(frozen=True)
class Comparison:
    """The GPU and reference images of one draw list and how far apart they are."""

    mode: str
    gpu: np.ndarray
    reference: np.ndarray
    gpu8: np.ndarray
    reference8: np.ndarray
    gpu_coverage: np.ndarray
    reference_owner: np.ndarray
    compared: np.ndarray
    edge_flips: np.ndarray
    delta: np.ndarray
    gpu_only: np.ndarray
    reference_only: np.ndarray
    off_edge: np.ndarray
    tolerance: Tolerance
    gpu_seconds: float = float("nan")
    reference_seconds: float = float("nan")
    within_bound: np.ndarray | None = None
    """Pixels over the 8-bit tolerance whose float32 error stays within the bound derived in docs/numerics.md."""
    gamma: float | None = None

    @property
    def figures(self) -> ErrorFigures:
        """RMSE, max, p99 and silhouette mismatch by the lab's error metric (metrics), unrounded, over the
        common coverage: the numbers `render --error reference` gives for the same draw list. The tolerance above is
        held on the rounded 8-bit images of the eroded coverage instead."""
        return error_figures(self.gpu, self.gpu_coverage, self.reference, self.reference_owner >= 0, self.gamma)

    @property
    def pixels(self) -> int:
        return int(self.delta.size)

    @property
    def colour_mask(self) -> np.ndarray:
        """The pixels whose colours are held to the tolerance: compared, less the triangle-edge flips."""
        return self.compared & ~self.edge_flips

    @property
    def compared_pixels(self) -> int:
        return int(np.count_nonzero(self.colour_mask))

    @property
    def max_abs_diff(self) -> int:
        """Largest 8-bit |Δ| over the compared pixels and channels (0 when none are compared)."""
        return int(self.delta[self.colour_mask].max(initial=0))

    @property
    def rmse(self) -> float:
        """Root mean square of the 8-bit differences over the compared pixels and all channels."""
        mask = self.colour_mask
        if not mask.any():
            return 0.0
        d = self.gpu8[mask].astype(np.float64) - self.reference8[mask]
        return float(np.sqrt(np.mean(d * d)))

    @property
    def over_mask(self) -> np.ndarray:
        over = self.colour_mask & (self.delta > self.tolerance.max_abs_diff)
        return over if self.within_bound is None else over & ~self.within_bound

    @property
    def over_count(self) -> int:
        return int(np.count_nonzero(self.over_mask))

    @property
    def bounded_count(self) -> int:
        """Pixels over 2/255 that the derived float32 bound accounts for (a huge p, a light exactly at a step)."""
        return 0 if self.within_bound is None else int(np.count_nonzero(self.within_bound))

    @property
    def over_share(self) -> float:
        """Share of the compared pixels whose |Δ| exceeds the tolerance."""
        return self.over_count / self.compared_pixels if self.compared_pixels else 0.0

    @property
    def coverage_mismatches(self) -> int:
        """Pixels covered by one image only, plus pixels the GPU gave to the triangle across an edge."""
        return int(np.count_nonzero(self.gpu_only | self.reference_only | self.edge_flips))

    @property
    def triangle_flips(self) -> int:
        return int(np.count_nonzero(self.edge_flips))

    @property
    def mismatches_off_edge(self) -> int:
        return int(np.count_nonzero(self.off_edge))

    def failures(self) -> list[str]:
        """Each way this comparison breaks the tolerance, in words; empty when it passes."""
        from .nonfinite import finding

        tol, out = self.tolerance, []
        out += [text for image, what in ((self.gpu, "the GPU image"), (self.reference, "the reference image"))
                if (text := finding(image, what)) is not None]
        if self.over_count:
            worst = int(self.delta[self.over_mask].max())
            out.append(f"max |Δ| {worst}/255 > {tol.max_abs_diff}/255 on {self.over_count} of "
                       f"{self.compared_pixels} compared pixels"
                       + (", beyond the derived float32 bound too" if self.within_bound is not None else ""))
        if self.coverage_mismatches > tol.max_coverage_share * self.pixels:
            out.append(f"coverage differs on {self.coverage_mismatches} pixels "
                       f"({100 * self.coverage_mismatches / self.pixels:.3f} % > {100 * tol.max_coverage_share:g} %)")
        if self.mismatches_off_edge:
            out.append(f"{self.mismatches_off_edge} coverage mismatches lie away from any edge")
        return out

    @property
    def passed(self) -> bool:
        return not self.failures()

    def summary(self) -> str:
        """One line: the figures the `compare` command prints."""
        return (f"{self.mode}: max |Δ| {self.max_abs_diff}/255, RMSE {self.rmse:.3f}/255, "
                f"over tolerance {100 * self.over_share:.3f} % of {self.compared_pixels} px, "
                f"coverage mismatches {self.coverage_mismatches} ({self.triangle_flips} across triangle edges, "
                f"{self.mismatches_off_edge} off edges)")


def _neighbourhood(a: np.ndarray, radius: int) -> list[np.ndarray]:
    """The (2r+1)² shifted copies of a 2-D array, edge-replicated so the image border is no boundary."""
    h, w = a.shape
    padded = np.pad(a, radius, mode="edge")
    size = 2 * radius + 1
    return [padded[dy:dy + h, dx:dx + w] for dy in range(size) for dx in range(size)]


def compared_mask(owner: np.ndarray, gpu_coverage: np.ndarray, erosion_px: int = EROSION_PX) -> np.ndarray:
    """Pixels where the GPU covers and the reference shows the same object across the whole neighbourhood.

    This erodes each object's common coverage by `erosion_px`, so silhouettes and the boundaries
    between objects are left out, while edges between triangles of one object stay in.
    """
    keep = (owner >= 0) & gpu_coverage
    for o, g in zip(_neighbourhood(owner, erosion_px), _neighbourhood(gpu_coverage, erosion_px)):
        keep &= (o == owner) & g
    return keep


def coverage_edges(coverage: np.ndarray) -> np.ndarray:
    """Pixels with a 3×3 neighbour whose coverage differs from their own."""
    edge = np.zeros_like(coverage)
    for c in _neighbourhood(coverage, 1):
        edge |= c != coverage
    return edge


def channel_max(a: np.ndarray) -> np.ndarray:
    """The largest of the three channels (last axis) of each pixel: a.max(axis=-1), without NumPy's slow
    reduction over a short last axis."""
    return np.maximum(np.maximum(a[..., 0], a[..., 1]), a[..., 2])


def triangle_edge_flips(gpu8: np.ndarray, reference8: np.ndarray, owner: np.ndarray, triangle: np.ndarray,
                        candidates: np.ndarray, max_abs_diff: int, delta: np.ndarray) -> np.ndarray:
    """Candidate pixels the GPU drew from the triangle across an edge.

    Such a pixel's GPU colour matches the reference colour of a 3×3 neighbour in another triangle of the
    same object, and that neighbour itself matches between the images; a wrong colour everywhere
    (a shading bug) therefore never passes for a flip. `delta`: the images' per-pixel largest channel
    difference (`channel_max` of |gpu8 - reference8|), which the caller has already.
    """
    flips = np.zeros_like(candidates)
    ys, xs = np.nonzero(candidates)
    if not len(ys):
        return flips
    h, w = owner.shape
    own, tri, gpu = owner[ys, xs], triangle[ys, xs], gpu8[ys, xs].astype(np.int16)
    neighbour_ok = delta <= max_abs_diff
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            ny, nx = np.clip(ys + dy, 0, h - 1), np.clip(xs + dx, 0, w - 1)
            across = (owner[ny, nx] == own) & (triangle[ny, nx] != tri)
            close = channel_max(np.abs(gpu - reference8[ny, nx])) <= max_abs_diff
            close &= neighbour_ok[ny, nx]
            flips[ys[across & close], xs[across & close]] = True
    return flips


def compare_images(gpu: np.ndarray, gpu_coverage: np.ndarray, reference: np.ndarray, owner: np.ndarray,
                   triangle: np.ndarray | None = None, mode: str = "", gamma: float | None = None,
                   tolerance: Tolerance = TOLERANCE, gpu_seconds: float = float("nan"),
                   reference_seconds: float = float("nan"), reference8: np.ndarray | None = None) -> Comparison:
    """Compare radiance images (H, W, 3) given the GPU's coverage mask and the reference's owner map.

    In a mode evaluated per face (flat), given the reference's per-pixel `triangle` map, pixels the GPU
    drew from the neighbouring triangle count as coverage mismatches instead of colour differences. Only
    there: each triangle has one colour, so the neighbour's colour is exactly what such a pixel must
    show, while in the smooth modes the two sides of an edge agree and a flip needs no excuse.

    `reference8` is `to_8bit(reference, gamma)` where the caller keeps it (the grader compares many images with one
    reference).
    """
    if gpu.shape != reference.shape or gpu.shape[:2] != owner.shape or owner.shape != gpu_coverage.shape:
        raise ValueError(f"shapes differ: gpu {gpu.shape}, reference {reference.shape}, owner {owner.shape}, "
                         f"coverage {gpu_coverage.shape}")
    gpu8 = to_8bit(gpu, gamma)
    ref8 = to_8bit(reference, gamma) if reference8 is None else reference8
    delta = channel_max(np.abs(gpu8.astype(np.int16) - ref8))
    compared = compared_mask(owner, gpu_coverage, tolerance.erosion_px)
    flips = np.zeros_like(compared)
    if triangle is not None and mode and mode_entry(mode).evaluated_at == "face":
        flips = triangle_edge_flips(gpu8, ref8, owner, triangle, compared & (delta > tolerance.max_abs_diff),
                                    tolerance.max_abs_diff, delta)
    ref_cov = owner >= 0
    mismatch = ref_cov != gpu_coverage
    return Comparison(
        mode=mode, gpu=gpu, reference=reference, gpu8=gpu8, reference8=ref8,
        gpu_coverage=gpu_coverage, reference_owner=owner, compared=compared, edge_flips=flips, delta=delta,
        gpu_only=gpu_coverage & ~ref_cov, reference_only=ref_cov & ~gpu_coverage,
        off_edge=mismatch & ~coverage_edges(ref_cov), tolerance=tolerance,
        gpu_seconds=gpu_seconds, reference_seconds=reference_seconds, gamma=gamma,
    )


def gpu_pass(renderer: Renderer, draw_list: DrawList, warm_up: bool = False) -> tuple[np.ndarray, np.ndarray, float]:
    """GPU radiance (background filled in), coverage mask, and the seconds of one draw plus read-back.

    With `warm_up`, `draw_list` is drawn once before the timed draw, so the time leaves out compiling.
    """
    background = np.asarray(draw_list.scene.render.background, np.float32)
    probe = dataclasses.replace(draw_list, scene=draw_list.scene.with_render(background=(SENTINEL,) * 3))
    if warm_up:
        renderer.draw(probe)
        renderer.read()
    start = time.perf_counter()
    renderer.draw(probe)
    image = renderer.read()
    seconds = time.perf_counter() - start
    coverage = channel_max(image != np.float32(SENTINEL))
    return np.where(coverage[:, :, None], image, background), coverage, seconds


def reference_pass(draw_list: DrawList) -> tuple[ReferenceImage, float]:
    """The reference render with its object and triangle maps, and the seconds it took."""
    from .reference.render import render_draw_list_detail

    start = time.perf_counter()
    result = render_draw_list_detail(draw_list)
    return result, time.perf_counter() - start


def compare_draw_list(renderer: Renderer, draw_list: DrawList, tolerance: Tolerance = TOLERANCE,
                  warm_up: bool = False) -> Comparison:
    """Render one draw list on the GPU and with the reference, and compare them."""
    gpu, coverage, gpu_s = gpu_pass(renderer, draw_list, warm_up)
    ref, ref_s = reference_pass(draw_list)
    c = compare_images(gpu, coverage, ref.image, ref.owner, ref.triangle, draw_list.mode, draw_list.scene.render.gamma,
                       tolerance, gpu_s, ref_s)
    if c.over_count:
        c = with_derived_bound(c, draw_list)
    return c


def with_derived_bound(c: Comparison, draw_list: DrawList, bound: np.ndarray | None = None) -> Comparison:
    """Accept pixels over the 8-bit tolerance whose error float32 is known to cause (docs/numerics.md).

    The fixed 2/255 holds for ordinary scenes; where float32 cannot follow float64 — p = 1e6, a light
    exactly at the spot cone's edge or at n·l = 0 — the stability study's per-pixel bound (the specular
    lobe's sensitivity to p and the model's response to inputs rounded to float32) decides instead.
    `bound` is `numerics.expected(draw_list).bound` where the caller has it already (the grader caches it).
    """
    if bound is None:
        from .numerics import expected

        bound = expected(draw_list).bound
    within = np.all(np.abs(c.gpu.astype(np.float64) - c.reference) <= bound, axis=2)
    over = c.colour_mask & (c.delta > c.tolerance.max_abs_diff)
    return dataclasses.replace(c, within_bound=over & within)
