"""`shading-lab turntable SCENE --frames N [--mode M[,M...]|all] [--degrees 360] -o OUT.png|.webp|.gif|.mp4`."""

from __future__ import annotations

import argparse
import math
import sys
import warnings
from pathlib import Path
from typing import Callable

from .common import (add_backend, add_scene, add_shaders, add_variant, check_output, mode_label, modes_of, scene_of,
                     shader_dir)


def _bounded(convert: Callable[[str], float], lo: float, hi: float, expected: str) -> Callable[[str], float]:
    """An argparse type: `convert(text)` within lo..hi (lo excluded), or an error saying what was expected."""

    def parse(text: str) -> float:
        try:
            value = convert(text)
        except ValueError:
            value = math.nan
        if not lo < value <= hi:
            raise argparse.ArgumentTypeError(f"{text!r}: {expected} was expected")
        return value

    return parse


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_scene(p)
    p.add_argument("--frames", type=_bounded(int, 0, 100000, "a whole number of frames from 1 to 100000"),
                   required=True, metavar="N", help="number of frames")
    p.add_argument("--degrees", type=_bounded(float, -1e6, 1e6, "an angle in degrees, e.g. 360"), default=360.0,
                   help="how far the camera turns about `up` over the N frames (default 360; frame k is at k·degrees/N)")
    p.add_argument("--fps", type=_bounded(float, 0.0, 1000.0, "frames per second above 0 and at most 1000"),
                   default=24.0, help="frames per second (default 24)")
    add_variant(p, several="side by side in every frame")
    add_backend(p)
    add_shaders(p)
    p.add_argument("-o", "--output", required=True, type=Path,
                   help="OUT.png (animated PNG, exact colours), OUT.webp (lossless WebP), OUT.gif (256 colours) or "
                        "OUT.mp4 (H.264; the 'video' extra)")


def run(args: argparse.Namespace) -> int:
    from ..figures.turntable import check_format, check_timing, render_turntable, save_animation
    from ..progress import TerminalProgress

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_format(args.output)
    for w in caught:
        print(f"shading-lab: warning: {args.output}: {w.message}", file=sys.stderr)
    check_timing(args.output, args.frames, args.fps)
    scene = scene_of(args)
    shaders = shader_dir(args)
    check_output(args.output, scene, shaders)
    modes = modes_of(args, scene)
    frames = render_turntable(scene, modes, args.frames, args.degrees, specular=args.specular, size=args.size,
                              backend=args.backend, progress=TerminalProgress(args.frames, "turntable"),
                              labels=[mode_label(m) for m in modes], shader_dir=shaders)
    save_animation(args.output, frames, args.fps)
    print(f"wrote {args.output} ({args.frames} frames)")
    return 0
