"""`shading-lab compare SCENE`: the GPU image against the NumPy reference, mode by mode, with diff images."""

from __future__ import annotations

import argparse
from pathlib import Path

from .. import budget
from ..errors import LabError
from ..modes import reference_names
from .common import add_backend, add_scene, add_shaders, add_variant, modes_of, scene_of, shader_dir


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_scene(p)
    add_variant(p)
    add_backend(p)
    add_shaders(p)
    p.add_argument("--out", type=Path, metavar="DIR",
                   help="folder for MODE/gpu.png, MODE/reference.png and MODE/diff.png "
                        "(default: compare-out/SCENE-NAME)")


def _table_row(cells: list[str], widths: list[int]) -> str:
    return "  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(cells, widths))).rstrip()


def run(args: argparse.Namespace) -> int:
    from ..atomic_io import output_folder
    from ..compare import TOLERANCE, compare_draw_list
    from ..draw_list import prepare
    from ..figures.diff_image import write_images
    from ..gpu.renderer import Renderer
    from ..reference.render import require_reference

    scene = scene_of(args)
    modes = modes_of(args, scene, every=reference_names())
    require_reference(modes)
    budget.check(budget.Need("compare", args.size or scene.render.size, budget.REFERENCE, len(modes)))
    out: Path = args.out or Path("compare-out") / args.scene.stem
    shaders = shader_dir(args)
    output_folder(out, create=False)
    draw_lists = [prepare(scene, mode=m, specular=args.specular, size=args.size) for m in modes]
    with Renderer(backend=args.backend, shader_dir=shaders) as renderer:
        w, h = draw_lists[0].size
        print(f"scene {args.scene}  {w}x{h}  specular {draw_lists[0].scene.render.specular}  "
              f"on {renderer.renderer_string}")
        print(f"tolerance: {TOLERANCE.describe()}")
        limit = int(TOLERANCE.max_coverage_share * w * h)
        widths = [8, 7, 7, 8, 10, 9, 14, 9, 5]
        print(_table_row(["mode", "GPU ms", "ref ms", "max |Δ|", "RMSE", "over tol", "coverage mism.",
                          "off edge", ""], widths))
        failed, notes = [], []
        for draw_list in draw_lists:
            c = compare_draw_list(renderer, draw_list, warm_up=True)
            try:
                write_images(c, out / draw_list.mode)
            except OSError as exc:
                raise LabError(f"{out / draw_list.mode}: the images cannot be written there "
                               f"({exc.strerror}).") from None
            if c.bounded_count:
                notes.append(f"{draw_list.mode}: {c.bounded_count} pixels over {TOLERANCE.max_abs_diff}/255 lie "
                             "within the float32 bound derived in docs/numerics.md (a huge exponent or a light exactly at a step)")
            if c.triangle_flips:
                notes.append(f"{draw_list.mode}: {c.triangle_flips} of the coverage mismatches "
                             f"{'is a pixel' if c.triangle_flips == 1 else 'are pixels'} on a triangle edge "
                             "that the GPU drew from the neighbouring triangle")
            print(_table_row([
                draw_list.mode, f"{1e3 * c.gpu_seconds:.1f}", f"{1e3 * c.reference_seconds:.1f}",
                f"{c.max_abs_diff}/255", f"{c.rmse:.3f}/255", f"{100 * c.over_share:.3f} %",
                f"{c.coverage_mismatches}/{limit}", f"{c.mismatches_off_edge}", "ok" if c.passed else "FAIL",
            ], widths))
            failed += [f"{draw_list.mode}: {reason}" for reason in c.failures()]
    print(f"wrote {out}/{{{','.join(modes)}}}/{{gpu,reference,diff}}.png" if len(modes) > 1
          else f"wrote {out / modes[0]}/{{gpu,reference,diff}}.png")
    for note in notes:
        print(f"note: {note}")
    if failed:
        print("over tolerance:\n  " + "\n  ".join(failed))
        return 1
    print("all modes within tolerance" if len(modes) > 1 else f"{modes[0]} within tolerance")
    return 0
