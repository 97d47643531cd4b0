"""The error-against-run-time sweep: tessellation × mode × specular variant, timed on the GPU, measured against truth.

For every point it times the lab's renderer (draw + `ctx.finish()`, then read-back, each over many frames
after warm-up), compares the image with the analytic ground truth of the same scene on the pixels both
cover, and, up to a mesh size, renders the same draw list with the NumPy reference to show how far float32
on the GPU lies from float64. Error figures are deterministic (the rasterizer and the truth are); times
are not, so every run also measures an empty frame as a baseline of the machine's state.

About 440 lines: the sweep's configuration, its points and the files it writes form one pipeline; the plot
(`plot.py`), the study scenes (`scenes.py`) and the metrics (`metrics.py`) already live apart.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import platform
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..atomic_io import save_text
from ..draw_list import DrawList, prepare
from ..gpu.renderer import Renderer
from ..metrics import Timing, displayed, error_figures, mean_square, time_frames
from ..modes import lit_names
from ..paths import SHADER_DIR
from ..progress import Progress
from ..reference.render import render_draw_list
from ..scene import Scene
from ..truth import check_supported, render_truth
from .scenes import SCENE_SETS, at_level, builtin_scene, level_label, levels_of

SENTINEL = (-1.0, -1.0, -1.0)
"""The float32 target is cleared to this, so a pixel is covered exactly when its red is ≥ 0 (no light is negative)."""
MODES: tuple[str, ...] = lit_names()
"""The modes swept: those that evaluate the illumination model (shading_lab/modes.py), in registry order,
from the least smooth (flat) to the smoothest (Phong)."""
SPECULARS: tuple[str, ...] = ("phong", "blinn")
REFERENCE_MAX_TRIANGLES = 100_000
"""In the full sweep the NumPy reference is skipped above this many triangles (it takes seconds per image there)."""

COLUMNS: tuple[str, ...] = (
    "scene", "level", "tessellation", "triangles", "mode", "specular", "width", "height", "frames",
    "render_ms_median", "render_ms_min", "render_ms_max", "read_ms_median", "read_ms_min", "read_ms_max",
    "rmse_8bit", "max_8bit", "p99_8bit", "rmse_rel", "max_rel", "p99_rel", "compared_pixels", "silhouette_mismatch",
    "reference_ms", "reference_max_diff_8bit", "reference_rmse_8bit", "reference_max_diff_radiance",
    "reference_coverage_mismatch", "pareto",
)
ERROR_COLUMNS: tuple[str, ...] = (
    "rmse_8bit", "max_8bit", "p99_8bit", "rmse_rel", "max_rel", "p99_rel", "compared_pixels", "silhouette_mismatch",
    "reference_max_diff_8bit", "reference_rmse_8bit", "reference_max_diff_radiance", "reference_coverage_mismatch",
)
"""The columns two runs must reproduce exactly."""
REFERENCE_COLUMNS = ("reference_ms", "reference_max_diff_8bit", "reference_rmse_8bit",
                     "reference_max_diff_radiance", "reference_coverage_mismatch")


@dataclass(frozen=True)
class SweepConfig:
    """What to sweep and how to measure it."""

    scenes: tuple[tuple[str, Scene], ...]
    levels: tuple[int, ...] | None = None
    modes: tuple[str, ...] = MODES
    speculars: tuple[str, ...] = SPECULARS
    size: tuple[int, int] | None = None
    frames: int = 20
    warmup: int = 3
    reference_max_triangles: int | None = REFERENCE_MAX_TRIANGLES
    backend: str = "auto"
    name: str = "full"
    shader_dir: Path = SHADER_DIR


def full_config(scenes: tuple[tuple[str, Scene], ...] | None = None, **changes: Any) -> SweepConfig:
    """The full sweep: every level of every built-in scene (or the given ones) at the scenes' own size."""
    if scenes is None:
        scenes = tuple((n, builtin_scene(n)) for n in SCENE_SETS["all"])
    return replace(SweepConfig(scenes=scenes), **changes)


def quick_config(scenes: tuple[tuple[str, Scene], ...] | None = None, **changes: Any) -> SweepConfig:
    """The CI sweep: coarse levels at 160×120, the reference on every point."""
    if scenes is None:
        scenes = tuple((n, builtin_scene(n)) for n in SCENE_SETS["quick"])
    base = SweepConfig(scenes=scenes, levels=(0, 1, 2, 3, 4), size=(160, 120), reference_max_triangles=None,
                       name="quick")
    return replace(base, **changes)


@dataclass
class SweepResult:
    """The rows (one per point, keyed by COLUMNS) and what the numbers came from."""

    rows: list[dict[str, Any]]
    meta: dict[str, Any] = field(default_factory=dict)


def _versions() -> dict[str, str]:
    from importlib import metadata

    out = {"python": platform.python_version()}
    for dist in ("shading-lab", "numpy", "moderngl", "glcontext", "pyrr", "matplotlib", "Pillow"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "not installed"
    return out


def machine() -> dict[str, Any]:
    """The machine the numbers came from: CPU model and count, OS, load average."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    info: dict[str, Any] = {"cpu": cpu, "cpus": os.cpu_count(), "system": platform.platform(),
                            "hostname": platform.node()}
    if hasattr(os, "getloadavg"):
        info["load_average"] = [round(x, 2) for x in os.getloadavg()]
    return info


def _baseline(renderer: Renderer, draw_list: DrawList, frames: int, warmup: int) -> dict[str, Any]:
    """Times of an empty frame (clear, finish, read-back) at the sweep's size: the machine's state right now."""
    empty = replace(draw_list, items=())
    render, read, _ = time_frames(lambda: renderer.draw(empty), renderer.ctx.finish, renderer.read, frames, warmup)
    return {"render_ms": asdict(render), "read_ms": asdict(read)}


def _reference_figures(draw_list: DrawList, image: np.ndarray, covered: np.ndarray) -> dict[str, Any]:
    t0 = time.perf_counter()
    ref, owner = render_draw_list(draw_list, return_coverage=True)
    ms = (time.perf_counter() - t0) * 1e3
    ref_covered = owner >= 0
    both = covered & ref_covered
    gamma = draw_list.scene.render.gamma
    if both.any():
        d8 = np.abs(displayed(image[both], gamma) - displayed(ref[both], gamma)) * 255.0
        max8, rmse8 = float(d8.max()), math.sqrt(mean_square(d8))
        raw = float(np.abs(image[both].astype(np.float64) - ref[both]).max())
    else:
        max8 = rmse8 = raw = math.nan
    return {"reference_ms": ms, "reference_max_diff_8bit": max8, "reference_rmse_8bit": rmse8,
            "reference_max_diff_radiance": raw,
            "reference_coverage_mismatch": int(np.count_nonzero(covered ^ ref_covered))}


def _point(renderer: Renderer, draw_list: DrawList, truth_image: np.ndarray, truth_covered: np.ndarray,
           config: SweepConfig) -> tuple[dict[str, Any], np.ndarray]:
    render, read, image = time_frames(lambda: renderer.draw(draw_list), renderer.ctx.finish, renderer.read,
                                      config.frames, config.warmup)
    covered = image[..., 0] >= 0.0
    figures = error_figures(image, covered, truth_image, truth_covered, draw_list.scene.render.gamma)
    row: dict[str, Any] = {
        "render_ms_median": render.median, "render_ms_min": render.min, "render_ms_max": render.max,
        "read_ms_median": read.median, "read_ms_min": read.min, "read_ms_max": read.max,
        **asdict(figures),
    }
    triangles = sum(item.mesh.triangle_count for item in draw_list.items)
    if config.reference_max_triangles is None or triangles <= config.reference_max_triangles:
        row.update(_reference_figures(draw_list, image, covered))
    else:
        row.update({k: None for k in REFERENCE_COLUMNS})
    return row, image


def mark_pareto(rows: list[dict[str, Any]]) -> None:
    """Set `pareto` on the points no other point of the same scene and variant beats in both time and error."""
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for row in rows:
        groups.setdefault((row["scene"], row["specular"]), []).append(row)
    for group in groups.values():
        for row in group:
            t, e = row["render_ms_median"], row["rmse_8bit"]
            row["pareto"] = not any(
                o is not row and o["render_ms_median"] <= t and o["rmse_8bit"] <= e
                and (o["render_ms_median"] < t or o["rmse_8bit"] < e) for o in group)


def scene_levels(config: SweepConfig, scene: Scene) -> tuple[int, ...]:
    """The levels swept for one scene: the configured ones that its longest ladder has, or all of them."""
    count = levels_of(scene)
    return tuple(l for l in (config.levels if config.levels is not None else range(count)) if 0 <= l < count)


def point_count(config: SweepConfig) -> int:
    """How many points the sweep measures."""
    levels = sum(len(scene_levels(config, s)) for _, s in config.scenes)
    return levels * len(config.modes) * len(config.speculars)


def run_sweep(config: SweepConfig, progress: Progress | None = None, renderer: Renderer | None = None) -> SweepResult:
    """Run every point of the sweep and return its rows, Pareto front marked, with the run's metadata."""
    plan = []
    for name, scene in config.scenes:
        check_supported(scene)
        levels = scene_levels(config, scene)
        plan.append((name, scene.with_render(background=SENTINEL), levels))
    own = renderer is None
    renderer = renderer or Renderer(backend=config.backend, shader_dir=config.shader_dir)
    started = time.time()
    rows: list[dict[str, Any]] = []
    baselines: list[dict[str, Any]] = []
    skipped: list[str] = []
    try:
        for name, scene, levels in plan:
            size = config.size or scene.render.size
            truths = {}
            for specular in config.speculars:
                truth = render_truth(prepare(at_level(scene, 0), specular=specular, size=size))
                truths[specular] = (truth.radiance, truth.covered)
            first = prepare(at_level(scene, 0), mode=config.modes[0], size=size)
            baselines.append({"scene": name, "when": "start",
                              **_baseline(renderer, first, config.frames, config.warmup)})
            for level in levels:
                leveled = at_level(scene, level)
                for specular in config.speculars:
                    for mode in config.modes:
                        draw_list = prepare(leveled, mode=mode, specular=specular, size=size)
                        triangles = sum(item.mesh.triangle_count for item in draw_list.items)
                        row, _ = _point(renderer, draw_list, *truths[specular], config)
                        if row["reference_ms"] is None:
                            skipped.append(f"{name} level {level} {mode}/{specular}")
                        rows.append({"scene": name, "level": level, "tessellation": level_label(leveled, level),
                                     "triangles": triangles, "mode": mode, "specular": specular,
                                     "width": size[0], "height": size[1], "frames": config.frames, **row})
                        if progress is not None:
                            progress.step(f"{name} {level_label(leveled, level)} {mode}/{specular}")
            baselines.append({"scene": name, "when": "end", **_baseline(renderer, first, config.frames, config.warmup)})
        renderer_string = renderer.renderer_string
    finally:
        if own:
            renderer.release()
    mark_pareto(rows)
    for row in rows:
        row.setdefault("pareto", False)
    meta = {
        "study": "error-vs-time",
        "sweep": config.name,
        "started": time.strftime("%Y-%m-%dT%H:%M:%S%z", time.localtime(started)),
        "seconds": round(time.time() - started, 1),
        "machine": machine(),
        "renderer": renderer_string,
        "shaders": str(config.shader_dir),
        "versions": _versions(),
        "frames": config.frames,
        "warmup": config.warmup,
        "timing": "render = draw + ctx.finish() (wall clock); read = Renderer.read() of the float32 RGBA target "
                  "into a float32 (H, W, 3) array; median, min and max over the frames after warm-up",
        "errors": "on clamp(R, 0, 1) per RGB channel, on pixels both the GPU image and the analytic truth cover; "
                  "8-bit = |Δ|·255 (not rounded); rel = |Δ| / max(truth, 1/255); silhouette = pixels only one covers",
        "reference": ("run on every point" if config.reference_max_triangles is None else
                      f"skipped (n/a) above {config.reference_max_triangles} triangles"),
        "reference_skipped_points": len(skipped),
        "baseline_empty_frame": baselines,
        "columns": list(COLUMNS),
    }
    return SweepResult(rows, meta)


# --------------------------------------------------------------------------------------------
# Output


def _cell(value: Any) -> str:
    if value is None:
        return "n/a"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def to_csv(rows: list[dict[str, Any]]) -> str:
    """Every column of every row; `n/a` where the reference was skipped; floats in full precision."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(COLUMNS)
    for row in rows:
        writer.writerow([_cell(row[c]) for c in COLUMNS])
    return buf.getvalue()


def _json_safe(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_json_safe(v) for v in value]
    return value


def to_json(result: SweepResult) -> str:
    return json.dumps(_json_safe({**result.meta, "rows": result.rows}), indent=1) + "\n"


def _ms(row: dict[str, Any], key: str) -> str:
    return f"{row[f'{key}_median']:.2f} [{row[f'{key}_min']:.2f}–{row[f'{key}_max']:.2f}]"


def _num(value: Any, digits: int = 2) -> str:
    if value is None:
        return "n/a"
    if isinstance(value, float) and not math.isfinite(value):
        return "–"
    return f"{value:.{digits}f}"


def _sig(value: Any) -> str:
    if value is None:
        return "n/a"
    if isinstance(value, float) and not math.isfinite(value):
        return "–"
    return f"{value:.3g}"


TABLE_HEADER = ("| scene | specular | tessellation | triangles | mode | render ms median [min–max] | read ms median | "
                "RMSE (8-bit) | p99 (8-bit) | max (8-bit) | RMSE rel | silhouette px | reference ms | "
                "GPU−reference max (8-bit) | Pareto |")


def table_row(row: dict[str, Any]) -> str:
    return (f"| {row['scene']} | {row['specular']} | {row['tessellation']} | {row['triangles']:,} | {row['mode']} | "
            f"{_ms(row, 'render_ms')} | {row['read_ms_median']:.2f} | {_sig(row['rmse_8bit'])} | "
            f"{_sig(row['p99_8bit'])} | {_sig(row['max_8bit'])} | {_sig(row['rmse_rel'])} | "
            f"{row['silhouette_mismatch']} | {_num(row['reference_ms'], 0)} | "
            f"{_sig(row['reference_max_diff_8bit'])} | {'★' if row['pareto'] else ''} |")


def pivot_table(rows: list[dict[str, Any]], scene: str, specular: str) -> list[str]:
    """One scene and variant as tessellation × mode: RMSE (8-bit) and median render ms; ★ on the Pareto front."""
    group = [r for r in rows if r["scene"] == scene and r["specular"] == specular]
    modes = [m for m in MODES if any(r["mode"] == m for r in group)]
    header = "| tessellation | triangles | " + " | ".join(f"{m}: RMSE (ms)" for m in modes) + " |"
    lines = [header, "|" + "---|" * (len(modes) + 2)]
    for level in sorted({r["level"] for r in group}):
        cells = {r["mode"]: r for r in group if r["level"] == level}
        first = next(iter(cells.values()))
        lines.append(f"| {first['tessellation']} | {first['triangles']:,} | " + " | ".join(
            f"{_sig(cells[m]['rmse_8bit'])} ({cells[m]['render_ms_median']:.2f}){' ★' if cells[m]['pareto'] else ''}"
            if m in cells else "" for m in modes) + " |")
    return lines


def to_markdown(result: SweepResult) -> str:
    """Per scene and variant a tessellation × mode summary, then the table of every point, then the findings."""
    m = result.meta
    lines = [
        "# Error against run time",
        "",
        f"Sweep `{m['sweep']}`, {len(result.rows)} points, {m['frames']} timed frames each after {m['warmup']} "
        f"warm-up; renderer {m['renderer']}; CPU {m['machine']['cpu']} × {m['machine']['cpus']}; "
        f"load average at the end {m['machine'].get('load_average', 'n/a')}. Reference: {m['reference']}.",
        "",
    ]
    for scene, specular in dict.fromkeys((r["scene"], r["specular"]) for r in result.rows):
        lines += [f"## {scene}, {specular} specular", ""] + pivot_table(result.rows, scene, specular) + [""]
    lines += ["## Every point", "", TABLE_HEADER, "|" + "---|" * (TABLE_HEADER.count("|") - 1)]
    lines += [table_row(r) for r in result.rows]
    lines += ["", "## Findings", ""] + [f"- {f}" for f in findings(result.rows)] + [""]
    return "\n".join(lines)


def findings(rows: list[dict[str, Any]]) -> list[str]:
    """Plain statements the numbers support: for each scene and variant, the Pareto front, and where a
    cheaper mode on a coarser mesh matches a costlier one on a finer mesh."""
    out = []
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for row in rows:
        groups.setdefault((row["scene"], row["specular"]), []).append(row)
    for (scene, specular), group in groups.items():
        front = sorted((r for r in group if r["pareto"]), key=lambda r: r["render_ms_median"])
        modes = sorted({r["mode"] for r in front}, key=MODES.index)
        out.append(f"{scene}, {specular} specular: the Pareto front holds "
                   + ", ".join(f"{r['mode']} at {r['tessellation']} ({r['render_ms_median']:.2f} ms, "
                               f"RMSE {r['rmse_8bit']:.3g})" for r in front)
                   + f" — modes on it: {', '.join(modes)}.")
        for better, worse in reversed(list(zip(MODES[1:], MODES))):
            fine = [r for r in group if r["mode"] == worse]
            coarse = [r for r in group if r["mode"] == better]
            if not fine or not coarse:
                continue
            best_worse = min(fine, key=lambda r: r["rmse_8bit"])
            match = [r for r in coarse if r["rmse_8bit"] <= best_worse["rmse_8bit"]]
            if match:
                cheapest = min(match, key=lambda r: r["triangles"])
                out.append(
                    f"{scene}, {specular}: {better} at {cheapest['tessellation']} "
                    f"({cheapest['triangles']:,} triangles, "
                    f"{cheapest['render_ms_median']:.2f} ms, RMSE {cheapest['rmse_8bit']:.3g}) is already as close "
                    f"to the truth as {worse} at its finest, {best_worse['tessellation']} "
                    f"({best_worse['triangles']:,} triangles, {best_worse['render_ms_median']:.2f} ms, "
                    f"RMSE {best_worse['rmse_8bit']:.3g}).")
    return out


def write_outputs(result: SweepResult, out_dir: Path, plot: bool = True) -> list[Path]:
    """results.csv, results.json, table.md and (with matplotlib) error_vs_time.png, each written atomically."""
    out_dir = Path(out_dir)
    written = [
        save_text(out_dir / "results.csv", to_csv(result.rows)),
        save_text(out_dir / "results.json", to_json(result)),
        save_text(out_dir / "table.md", to_markdown(result)),
    ]
    if plot:
        from .plot import plot_error_vs_time

        written.append(plot_error_vs_time(result.rows, result.meta, out_dir / "error_vs_time.png"))
    return written


def summary(result: SweepResult) -> str:
    """A short report for the terminal: where the numbers came from, the baseline, the findings."""
    m = result.meta
    lines = [f"renderer: {m['renderer']}", f"machine: {m['machine']['cpu']} × {m['machine']['cpus']} "
             f"(load average {m['machine'].get('load_average', 'n/a')})"]
    for b in m["baseline_empty_frame"]:
        lines.append(f"baseline (empty frame, {b['scene']}, {b['when']}): render {Timing(**b['render_ms'])}, "
                     f"read {Timing(**b['read_ms'])}")
    lines.append(f"reference: {m['reference']}" + (f"; {m['reference_skipped_points']} points have n/a"
                                                   if m["reference_skipped_points"] else ""))
    lines += findings(result.rows)
    return "\n".join(lines)

