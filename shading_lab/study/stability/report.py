"""What the stability study found, as text and pictures: Markdown tables, the summary, the JSON record and
contact sheets of thumbnails (NaN/Inf in magenta, visibly changed pixels in cyan). Nothing here prints."""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from ...image import labelled_row, to_8bit
from ...numerics import EPS_S
from .eps import PowError
from .evaluate import Result

VISIBLE = 2.0 / 255.0
"""An error a viewer sees: the lab's general 8-bit image tolerance (docs/compare.md), in radiance units."""
MAGENTA = np.array([1.0, 0.0, 1.0])
CYAN = np.array([0.0, 1.0, 1.0])
THUMBNAIL_SCALE = 3
SHEET_COLUMNS = 6
SHEET_GREY = 24
"""8-bit grey of the padding and gaps between a contact sheet's thumbnails."""
SHEET_GAP_PX = 4

RenderedEps = dict[tuple[str, str], tuple[float, str, float]]
"""(mode, specular variant) → (eps, case, p) of the worst pixel, as `eps.measure_rendered_eps` returns it."""


def pow_table(rows: Sequence[PowError]) -> str:
    """The measured float32-vs-float64 error of max(0, s)^p as a Markdown table."""
    lines = ["| variant | p | max abs error | of which pow itself | max error of s | max error of n·l | "
             "eps = max ln-ratio / p |", "|---|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        eps = f"{r.eps:.2e}" if r.p > 0 else "—"
        lines.append(f"| {r.variant} | {r.p:g} | {r.max_abs:.2e} | {r.pow_only:.2e} | {r.s_error:.2e} | "
                     f"{r.n_dot_l_error:.2e} | {eps} |")
    return "\n".join(lines)


def eps_table(worst: RenderedEps) -> str:
    """The relative error of s measured in rendered images, as a Markdown table."""
    lines = ["| mode | variant | eps = max ln-ratio / p | worst case | at p |", "|---|---|---:|---|---:|"]
    for (mode, specular), (eps, case, p) in sorted(worst.items()):
        lines.append(f"| {mode} | {specular} | {eps:.2e} | {case} | {p:g} |")
    lines.append(f"| | | EPS_S = {EPS_S:.2e} | | |")
    return "\n".join(lines)


def case_table(results: Sequence[Result]) -> str:
    """One row per case and mode (the worst of the specular variants run) as a Markdown table."""
    lines = ["| case | mode | max abs error | RMS | NaN/Inf | f32 inputs | bound (max) | over bound | "
             "conditioned px | repeatable | unguarded NaN/Inf | unguarded max error |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|"]
    groups: dict[tuple[str, str], list[Result]] = {}
    for r in results:
        groups.setdefault((r.case, r.mode), []).append(r)
    for (case, mode), rs in groups.items():
        rms = math.sqrt(sum(r.rms ** 2 for r in rs) / len(rs))
        lines.append(
            f"| {case} | {mode} | {max(r.max_abs for r in rs):.2e} | {rms:.2e} | {sum(r.nonfinite for r in rs)} | "
            f"{max(r.f32_inputs for r in rs):.2e} | {max(r.bound for r in rs):.2e} | {sum(r.over for r in rs)} | "
            f"{max(r.conditioned for r in rs)} | {'yes' if all(r.repeatable for r in rs) else 'NO'} | "
            f"{sum(r.unguarded_nonfinite for r in rs)} | {max(r.unguarded_max for r in rs):.2e} |")
    return "\n".join(lines)


def rejection_list(messages: Sequence[str]) -> str:
    """What loading each mesh with NaN or Inf said, as a Markdown list."""
    return "\n".join(f"- {m}" for m in messages)


@dataclass(frozen=True)
class StabilityReport:
    """Everything one run of the study measured, and where its pictures go."""

    pow_rows: tuple[PowError, ...]
    rendered_eps: RenderedEps
    results: tuple[Result, ...]
    rejections: tuple[str, ...]
    seconds: float
    speculars: tuple[str, ...]
    out: Path

    @property
    def failed(self) -> list[Result]:
        """The renders over their bound, with NaN/Inf, or not repeatable."""
        return [r for r in self.results if not r.ok]

    def summary(self) -> str:
        """The closing paragraph: render count and time, NaN/Inf with and without guards, failures, files."""
        return (f"{len(self.results)} renders in {self.seconds:.1f} s: "
                f"{sum(r.nonfinite for r in self.results)} NaN/Inf pixels with the guards, "
                f"{sum(r.unguarded_nonfinite for r in self.results)} without; {len(self.failed)} over their bound "
                f"or not repeatable. Contact sheets (specular {self.speculars[0]}): {self.out}/stability-<mode>.png, "
                f"and without the guards (NaN/Inf magenta, visibly changed pixels cyan): "
                f"{self.out}/stability-<mode>-unguarded.png")

    def markdown(self) -> str:
        """stability.md: the three tables, the rejected meshes and the summary."""
        return "\n\n".join([pow_table(self.pow_rows), eps_table(self.rendered_eps), case_table(self.results),
                            rejection_list(self.rejections), self.summary()]) + "\n"

    def json(self) -> str:
        """stability.json: every measured row."""
        return json.dumps({
            "pow": [dataclasses.asdict(r) for r in self.pow_rows],
            "rendered_eps": [{"mode": m, "specular": s, "eps": e, "case": c, "p": p}
                             for (m, s), (e, c, p) in self.rendered_eps.items()],
            "cases": [dataclasses.asdict(r) for r in self.results]}, indent=1) + "\n"


def thumbnail(image: np.ndarray, other: np.ndarray | None = None) -> np.ndarray:
    """uint8 RGB of a radiance image, clamped to [0, 1] and enlarged THUMBNAIL_SCALE times; NaN or Inf pixels in
    magenta and, given another image, pixels that differ from it visibly (> VISIBLE) in cyan."""
    bad = ~np.isfinite(image).all(axis=-1)
    shown = np.nan_to_num(image, nan=0.0, posinf=1.0, neginf=0.0)
    if other is not None:
        shown = np.where((np.abs(shown - other) > VISIBLE).any(axis=-1)[..., None], CYAN, shown)
    rgb8 = to_8bit(np.where(bad[..., None], MAGENTA, shown))
    return np.repeat(np.repeat(rgb8, THUMBNAIL_SCALE, axis=0), THUMBNAIL_SCALE, axis=1)


def contact_sheet(panels: Sequence[np.ndarray], labels: Sequence[str], columns: int = SHEET_COLUMNS) -> np.ndarray:
    """Labelled thumbnails in rows of `columns`, padded to the largest panel."""
    h = max(p.shape[0] for p in panels)
    w = max(p.shape[1] for p in panels)

    def pad(p: np.ndarray) -> np.ndarray:
        out = np.full((h, w, 3), SHEET_GREY, np.uint8)
        out[:p.shape[0], :p.shape[1]] = p
        return out

    rows = []
    for start in range(0, len(panels), columns):
        chunk = [pad(p) for p in panels[start:start + columns]]
        names = list(labels[start:start + columns])
        while len(chunk) < columns:
            chunk.append(np.full((h, w, 3), SHEET_GREY, np.uint8))
            names.append("")
        rows.append(labelled_row(chunk, names))
    gap = np.full((SHEET_GAP_PX, rows[0].shape[1], 3), SHEET_GREY, np.uint8)
    return np.concatenate([part for row in rows for part in (row, gap)][:-1], axis=0)
