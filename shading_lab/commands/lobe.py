"""`shading-lab lobe [--p 1,10,100] [--incidence DEG] [--specular phong|blinn|both] -o OUT.png`: BRDF lobes."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import LabError


def _numbers(text: str) -> list[float]:
    try:
        return [float(t) for t in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: a comma list of numbers was expected, e.g. 1,10,100") from None


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--p", type=_numbers, default=[1.0, 10.0, 100.0], metavar="P[,P...]",
                   help="Phong exponents, one lobe each (default 1,10,100)")
    p.add_argument("--incidence", type=float, default=45.0, metavar="DEG",
                   help="angle of the light from the normal, 0 to below 90 degrees (default 45)")
    p.add_argument("--specular", choices=("phong", "blinn", "both"), default="both",
                   help="reflection vector e.r (phong), half vector n.h (blinn), or both side by side (default)")
    p.add_argument("--kd", type=float, default=0.6, help="diffuse coefficient, 0 to 1 (default 0.6)")
    p.add_argument("--ks", type=float, default=0.4, help="specular coefficient, 0 to 1 (default 0.4)")
    p.add_argument("-o", "--output", required=True, type=Path, help="OUT.png")


def run(args: argparse.Namespace) -> int:
    from ..atomic_io import output_target
    from ..figures.lobe import lobes, plot_lobes
    from ..figures.mpl import pyplot

    out: Path = args.output
    if out.suffix.lower() != ".png":
        raise LabError(f"{out}: the output file must end in .png.")
    output_target(out)
    pyplot("the lobe plot")
    models = ("phong", "blinn") if args.specular == "both" else (args.specular,)
    data = lobes(args.p, incidence=args.incidence, models=models, kd=args.kd, ks=args.ks)
    plot_lobes(data, out)
    print(f"wrote {out}")
    return 0
