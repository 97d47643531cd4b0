"""`shading-lab turntable SCENE --frames N [--mode M[,M...]|all] [--degrees 360] -o OUT.png|.webp|.gif|.mp4`."""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

from ..figures.modes import mode_list
from .common import add_backend, add_scene, mode_label, parse_size


def _positive_int(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: a whole number of frames, at least 1, was expected")
    return n


def _positive_float(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        x = 0.0
    if not 0.0 < x <= 1000.0:
        raise argparse.ArgumentTypeError(f"{text!r}: frames per second above 0 and at most 1000 were expected")
    return x


def _finite_float(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        x = float("nan")
    if not abs(x) <= 1e6:
        raise argparse.ArgumentTypeError(f"{text!r}: an angle in degrees was expected, e.g. 360")
    return x


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_scene(p)
    p.add_argument("--frames", type=_positive_int, required=True, metavar="N", help="number of frames")
    p.add_argument("--degrees", type=_finite_float, default=360.0,
                   help="how far the camera turns about `up` over the N frames (default 360; frame k is at k·degrees/N)")
    p.add_argument("--fps", type=_positive_float, default=24.0, help="frames per second (default 24)")
    p.add_argument("--mode", type=mode_list, metavar="M[,M...]|all",
                   help="mode, or modes side by side (default: the scene's [render] mode)")
    p.add_argument("--specular", choices=("phong", "blinn"),
                   help="specular term: reflection vector e.r (phong) or half vector n.h (blinn)")
    p.add_argument("--size", type=parse_size, metavar="WxH", help="image size, overriding [render] size")
    add_backend(p)
    p.add_argument("-o", "--output", required=True, type=Path,
                   help="OUT.png (animated PNG, exact colours), OUT.webp (lossless WebP), OUT.gif (256 colours) or "
                        "OUT.mp4 (H.264; the 'video' extra)")


def run(args: argparse.Namespace) -> int:
    from ..figures.terminal_progress import TerminalProgress
    from ..figures.turntable import check_output, render_turntable, save_animation
    from ..scene import load_scene

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_output(args.output)
    for w in caught:
        print(f"shading-lab: warning: {args.output}: {w.message}", file=sys.stderr)
    scene = load_scene(args.scene)
    modes = args.mode or [scene.render.mode]
    frames = render_turntable(scene, modes, args.frames, args.degrees, specular=args.specular, size=args.size,
                              backend=args.backend, progress=TerminalProgress(args.frames, "turntable"),
                              labels=[mode_label(m) for m in modes])
    save_animation(args.output, frames, args.fps)
    print(f"wrote {args.output} ({args.frames} frames)")
    return 0
