"""`shading-lab study stability`: measure eps, run the catalogue, print the tables, write the report files.

This is the command-line part of the study (commands/study.py imports it only when the subcommand is chosen):
it alone prints; the measuring and the report text live in shading_lab/study/stability/.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from ..atomic_io import save_text
from ..image import save_png
from ..modes import names as mode_names
from ..modes import reference_names
from ..study.stability.catalogue import CASE_NOTES, SPECULARS, Case, catalogue, rejected_meshes
from ..study.stability.eps import LOBE_CASES, LOBE_EXPONENTS, measure_pow_error, measure_rendered_eps
from ..study.stability.evaluate import Result, evaluate
from ..study.stability.report import (StabilityReport, case_table, contact_sheet, eps_table, pow_table, rejection_list,
                                      thumbnail)
from .common import add_shaders, shader_dir


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", type=Path, default=Path("out/stability"), metavar="DIR",
                   help="output folder for the contact sheets, tables and generated meshes (default: out/stability)")
    p.add_argument("--case", action="append", metavar="NAME", help=f"run only this case (repeatable); the cases: "
                                                                  f"{', '.join(CASE_NOTES)}")
    p.add_argument("--mode", action="append", choices=mode_names(),
                   help="run only this mode (repeatable; default: every mode the reference can render)")
    p.add_argument("--specular", action="append", choices=SPECULARS,
                   help="run only this specular variant (repeatable; default: both)")
    p.add_argument("--backend", choices=("auto", "egl", "osmesa"), default="auto",
                   help="headless OpenGL backend (default auto: EGL, falling back to OSMesa)")
    add_shaders(p)


Sheets = dict[str, list[np.ndarray]]


def run_catalogue(renderer, cases: Sequence[Case], modes: Sequence[str], speculars: Sequence[str],
                  step: Callable[[str], None]) -> tuple[list[Result], Sheets, Sheets]:
    """Evaluate every case in every mode and variant; thumbnails of the first variant's images per mode, with
    and without the guards. `step` is told each render done."""
    results: list[Result] = []
    sheets: Sheets = {m: [] for m in modes}
    unguarded_sheets: Sheets = {m: [] for m in modes}
    for case in cases:
        for mode in modes:
            for i, specular in enumerate(speculars):
                outcome = evaluate(renderer, case, mode, specular)
                results.append(outcome.result)
                if i == 0:
                    sheets[mode].append(thumbnail(outcome.gpu))
                    unguarded_sheets[mode].append(thumbnail(outcome.unguarded, outcome.gpu))
                step(f"{case.name} {mode} {specular}")
    return results, sheets, unguarded_sheets


def run(args: argparse.Namespace) -> int:
    """Measure the pow error, run the catalogue, print both tables, write contact sheets; 1 if any case fails."""
    from ..gpu.renderer import Renderer
    from ..progress import Progress

    modes = tuple(args.mode or reference_names())
    speculars = tuple(args.specular or SPECULARS)
    out: Path = args.out
    cases = catalogue(out / "meshes", args.case)
    start = time.perf_counter()
    with Renderer(backend=args.backend, shader_dir=shader_dir(args)) as renderer:
        print(f"shading-lab study stability: {len(cases)} cases x {len(modes)} modes x {len(speculars)} specular "
              f"variants on {renderer.renderer_string}")
        pow_rows = [r for v in speculars for r in measure_pow_error(renderer, variant=v)]
        lobe_cases = [c for c in cases if c.name in LOBE_CASES]
        lobe = measure_rendered_eps(renderer, lobe_cases, speculars=speculars) if lobe_cases else {}
        progress = Progress(len(cases) * len(modes) * len(speculars), "stability")
        results, sheets, unguarded_sheets = run_catalogue(renderer, cases, modes, speculars, progress.step)
    seconds = time.perf_counter() - start
    report = StabilityReport(tuple(pow_rows), lobe, tuple(results), tuple(rejected_meshes(out / "meshes")), seconds,
                             speculars, out)
    print("\nfloat32 vs float64 of max(0, s)^p (fragment probe of the lighting include):\n")
    print(pow_table(report.pow_rows))
    print(f"\nthe same, measured in rendered specular images at p = {', '.join(f'{p:g}' for p in LOBE_EXPONENTS)}:\n")
    print(eps_table(report.rendered_eps))
    print("\nthe catalogue (worst of the specular variants; errors in radiance units):\n")
    print(case_table(report.results))
    print("\nmeshes with NaN or Inf in their data:\n")
    print(rejection_list(report.rejections))
    print("\n" + report.summary())
    labels = [c.name for c in cases]
    for mode in modes:
        save_png(out / f"stability-{mode}.png", contact_sheet(sheets[mode], labels))
        save_png(out / f"stability-{mode}-unguarded.png", contact_sheet(unguarded_sheets[mode], labels))
    save_text(out / "stability.md", report.markdown())
    save_text(out / "stability.json", report.json())
    for r in report.failed:
        print(f"shading-lab: {r.case} {r.mode} {r.specular}: {r.over} px over the bound, {r.nonfinite} NaN/Inf, "
              f"repeatable: {r.repeatable}", file=sys.stderr)
    return 1 if report.failed else 0
