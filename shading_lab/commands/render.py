"""`shading-lab render SCENE -o OUT.png|OUT.npy`: one image, or every mode side by side."""

from __future__ import annotations

import argparse
from pathlib import Path

from .. import budget
from ..errors import LabError
from .common import (add_backend, add_scene, add_shaders, add_variant, check_output, mode_label, modes_of, scene_of,
                     shader_dir)
from .render_error import add_error_arguments, run_error


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_scene(p)
    add_variant(p)
    add_backend(p)
    add_shaders(p)
    p.add_argument("-o", "--output", required=True, type=Path,
                   help="OUT.png (8-bit RGB, row 0 at the top; several modes: labelled panels side by side) or "
                        "OUT.npy (float32 (H, W, 3) radiance; several modes: the panels side by side, (H, N·W, 3))")
    add_error_arguments(p)


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from .. import nonfinite
    from ..image import save_npy, save_png
    from ..render_api import render_modes, render_modes_8bit

    out: Path = args.output
    if out.suffix.lower() not in (".png", ".npy"):
        raise LabError(f"{out}: the output file must end in .png (8-bit image) or .npy (float32 radiance).")
    scene = scene_of(args)
    shaders = shader_dir(args)
    check_output(out, scene, shaders)
    modes = modes_of(args, scene)
    size, npy = args.size or scene.render.size, out.suffix.lower() == ".npy"
    budget.check(budget.Need("render --error", size, budget.REFERENCE, len(modes)) if args.error else
                 budget.image_need("render", size, len(modes), npy, scene.render.gamma is not None))
    if args.error:
        return run_error(args, scene, shaders)
    options = {"specular": args.specular, "size": args.size, "backend": args.backend, "shader_dir": shaders}
    if npy:
        images = render_modes(scene, modes, **options)
        for mode, image in zip(modes, images):
            nonfinite.warn(image, f"the {mode} image", f"kept as they are in {out}")
        save_npy(out, images[0] if len(images) == 1 else np.concatenate(images, axis=1))
    else:
        panels = render_modes_8bit(scene, modes, **options)
        if len(panels) == 1:
            save_png(out, panels[0])
        else:
            from ..figures.labels import mode_sheet, variant_note

            save_png(out, mode_sheet(panels, [mode_label(m) for m in modes], variant_note(scene, args.specular)))
    print(f"wrote {out}")
    return 0
