"""`render SCENE --error truth|phong|reference`: the error view written as a heatmap PNG or a signed NPY.

Kept out of commands/render.py, which only adds these arguments and hands over when --error is given; the error
maps and their pictures are shading_lab/errorview/'s.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errorview import DEFAULT_SCALE, TARGETS
from ..scene import Scene


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"{text!r}: a positive number of 8-bit levels was expected, e.g. 16")
    return value


def add_error_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--error", choices=TARGETS,
                   help="write the per-pixel error of the mode instead of the image: against the exact surface "
                        "(truth), per-pixel Phong on the same mesh (phong) or the float64 reference (reference); "
                        "PNG: heatmap of |Δ| with its figures, NPY: float32 signed Δ in 8-bit units, NaN off surface")
    p.add_argument("--error-scale", type=_positive, default=DEFAULT_SCALE, metavar="LEVELS",
                   help=f"|Δ| in 8-bit levels at the top of the heatmap's colour bar (default {DEFAULT_SCALE:g})")


def run_error(args: argparse.Namespace, scene: Scene, shader_dir: Path | None = None) -> int:
    """Render each mode and its target, print the figures, write the heatmap sheet or the signed differences.

    `shader_dir` (render's --shaders) holds the modes' GLSL; the truth and the reference need none."""
    import numpy as np

    from ..draw_list import prepare
    from ..errorview.errormap import error_map
    from ..errorview.heatmap import error_sheet, figures_text, nonfinite_error
    from ..gpu.renderer import Renderer
    from ..image import save_npy, save_png
    from ..nonfinite import warn_drawn
    from .common import mode_label, modes_of

    out: Path = args.output
    modes = modes_of(args, scene)
    draw_lists = [prepare(scene, mode=m, specular=args.specular, size=args.size) for m in modes]
    options = {"shader_dir": shader_dir} if shader_dir is not None else {}
    with Renderer(backend=args.backend, **options) as renderer:
        maps = [error_map(renderer, draw_list, args.error) for draw_list in draw_lists]
    for m in maps:
        warn_drawn(int(np.count_nonzero(nonfinite_error(m))), f"the {m.mode} image where both images have a surface")
        over = f" over {m.figures.compared_pixels} px (8-bit levels)" if m.figures.compared_pixels else ""
        print(f"{m.mode} vs {m.target}: {figures_text(m.figures)}{over}")
    if out.suffix.lower() == ".npy":
        save_npy(out, np.concatenate([m.difference for m in maps], axis=1))
    else:
        titles = [f"{mode_label(m.mode)} vs {m.target}" for m in maps]
        save_png(out, error_sheet(maps, titles, args.error_scale))
    print(f"wrote {out}")
    return 0
