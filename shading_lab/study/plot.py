"""The log-log plot of error against GPU time: one panel per scene and specular variant, one curve per mode.

matplotlib (the `study` extra) is imported only here, with the Agg backend, so no display is needed.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from .. import modes
from ..atomic_io import atomic_write
from ..errors import LabError

ERROR_FLOOR = 1e-6
"""Errors are drawn no lower than this on the log axis (an exact match would otherwise vanish)."""


def _pyplot():
    try:
        import matplotlib
    except ImportError:
        raise LabError("the plot needs matplotlib, the 'study' extra: pip install 'shading-lab[study]' "
                       "(results.csv, results.json and table.md are written without it).") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


MIN_WIDTH_INCHES = 6.0


def plot_error_vs_time(rows: list[dict[str, Any]], meta: dict[str, Any], path: Path) -> Path:
    """Draw RMSE (8-bit) against median render time, log-log, mark the Pareto front, write the PNG atomically.
    `rows` and `meta` are a `SweepResult`'s."""
    plt = _pyplot()
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    speculars = list(dict.fromkeys(r["specular"] for r in rows))
    # One scene alone would be 4.2 inches wide: too narrow for the legend's row and the footer's lines.
    width = max(4.2 * len(scenes), MIN_WIDTH_INCHES)
    fig, axes = plt.subplots(len(speculars), len(scenes), figsize=(width, 3.6 * len(speculars) + 0.6),
                             squeeze=False)
    for i, specular in enumerate(speculars):
        for j, scene in enumerate(scenes):
            _panel(axes[i][j], [r for r in rows if r["scene"] == scene and r["specular"] == specular])
            axes[i][j].set_title(f"{scene} — {specular} specular", fontsize=10)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", ncol=len(labels), frameon=False, fontsize=9)
    m = meta
    size = f"{rows[0]['width']}×{rows[0]['height']}" if rows else ""
    fig.text(0.5, 0.005, f"{m['renderer']}\n{m['machine']['cpu']} × {m['machine']['cpus']}\n{size} · median of "
                         f"{m['frames']} frames · numbers beside points: tessellation level",
             ha="center", va="bottom", fontsize=7, color="#555555", wrap=True)
    fig.tight_layout(rect=(0, 0.07, 1, 0.94))

    def write(fh: Any) -> None:
        fig.savefig(fh, format="png", dpi=110)

    try:
        return atomic_write(path, write)
    finally:
        plt.close(fig)


def _panel(ax: Any, rows: list[dict[str, Any]]) -> None:
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    for entry in modes.REGISTRY:
        mode = entry.name
        points = sorted((r for r in rows if r["mode"] == mode), key=lambda r: r["level"])
        if not points:
            continue
        x = [r["render_ms_median"] for r in points]
        y = [max(ERROR_FLOOR, r["rmse_8bit"]) if math.isfinite(r["rmse_8bit"]) else math.nan for r in points]
        ax.plot(x, y, marker=entry.marker, color=entry.color, label=mode, linewidth=1.2, markersize=4)
        for r, xi, yi in zip(points, x, y):
            ax.annotate(str(r["level"]), (xi, yi), textcoords="offset points", xytext=(3, 3), fontsize=6,
                        color=entry.color)
    front = sorted((r for r in rows if r["pareto"]), key=lambda r: r["render_ms_median"])
    if front:
        fx = [r["render_ms_median"] for r in front]
        fy = [max(ERROR_FLOOR, r["rmse_8bit"]) for r in front]
        ax.step(fx, fy, where="post", color="black", linewidth=0.8, linestyle="--", label="Pareto front")
        ax.scatter(fx, fy, s=60, facecolors="none", edgecolors="black", linewidths=0.9, zorder=3)
    ax.set_xscale("log")
    ax.set_yscale("log")
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        axis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:g}"))
        axis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("GPU time per frame (ms, draw + finish)", fontsize=8)
    ax.set_ylabel("RMSE vs analytic truth (8-bit units)", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(True, which="both", linewidth=0.3, alpha=0.5)
