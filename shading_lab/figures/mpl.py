"""matplotlib for the figures: imported only here, with the Agg backend, and saved atomically."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..atomic_io import atomic_write
from ..errors import LabError

MODE_COLORS = {"ambient": "#666666", "flat": "#d95f02", "gouraud": "#1b9e77", "phong": "#7570b3"}
"""One colour per shading mode, the same as the error-vs-time plot's."""


def pyplot(what: str) -> Any:
    """matplotlib.pyplot on the Agg backend, or a LabError naming the extra that provides it."""
    try:
        import matplotlib
    except ImportError:
        raise LabError(f"{what} needs matplotlib, the 'study' extra: pip install 'shading-lab[study]' "
                       "(or ./lab, which installs it).") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig: Any, path: str | Path, dpi: int = 100) -> Path:
    """Write a figure as PNG atomically and close it."""
    plt = pyplot("saving a figure")
    try:
        return atomic_write(path, lambda fh: fig.savefig(fh, format="png", dpi=dpi))
    finally:
        plt.close(fig)


def figure_png(fig: Any, dpi: int = 100) -> bytes:
    """A figure as PNG bytes, in memory, and closed: for commands that draw everything before the first write."""
    import io

    plt = pyplot("saving a figure")
    buffer = io.BytesIO()
    try:
        fig.savefig(buffer, format="png", dpi=dpi)
    finally:
        plt.close(fig)
    return buffer.getvalue()
