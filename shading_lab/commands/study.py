"""`shading-lab study error-vs-time|stability`: the lab's studies, each a subcommand.

`error-vs-time` lives in `shading_lab.study.error_vs_time`; `stability` in the package `shading_lab.study.stability`,
driven by `commands/study_stability.py`, which declares its own arguments and is imported only when that subcommand
is chosen.
"""

from __future__ import annotations

import argparse
import importlib
from pathlib import Path
from types import ModuleType
from typing import Any, Callable

from .. import budget
from ..errors import LabError
from .common import add_backend, add_shaders, parse_size, shader_dir

STABILITY_MODULE = "shading_lab.commands.study_stability"


class _LazyParser(argparse.ArgumentParser):
    """A subcommand's parser that imports its module and declares its arguments only when it is chosen."""

    def __init__(self, *args: Any, loader: Callable[[], ModuleType] | None = None, **kwargs: Any):
        super().__init__(*args, **kwargs)
        self._loader = loader
        self._missing: str | None = None

    def parse_known_args(self, args: Any = None, namespace: Any = None):  # type: ignore[override]
        if self._loader is not None:
            loader, self._loader = self._loader, None
            try:
                module = loader()
            except LabError as exc:
                self._missing = str(exc)
            else:
                module.add_arguments(self)
                self.set_defaults(study_run=module.run)
        if self._missing is not None:
            namespace = namespace if namespace is not None else argparse.Namespace()
            message = self._missing
            namespace.study_run = lambda _args: _fail(message)
            return namespace, []
        return super().parse_known_args(args, namespace)


def _fail(message: str) -> int:
    raise LabError(message)


def _load_stability() -> ModuleType:
    try:
        return importlib.import_module(STABILITY_MODULE)
    except ModuleNotFoundError as exc:
        if exc.name not in (STABILITY_MODULE, STABILITY_MODULE.rpartition(".")[0]):
            raise
        raise LabError("the stability study is not part of this installation yet: the module "
                       f"{STABILITY_MODULE} (shading_lab/commands/study_stability.py) was not found. "
                       "'shading-lab study error-vs-time' is available.") from None


def add_arguments(p: argparse.ArgumentParser) -> None:
    sub = p.add_subparsers(dest="study", required=True, metavar="STUDY", parser_class=_LazyParser)
    ev = sub.add_parser("error-vs-time",
                        help="error against the analytic truth versus GPU time, per mode and tessellation",
                        description="Sweep tessellation × mode × specular variant; time each point on the GPU, measure "
                                    "its error against the analytic ground truth and its difference from the NumPy "
                                    "reference; write results.csv, results.json, table.md and error_vs_time.png.")
    ev.add_argument("--scene", action="append", metavar="S",
                    help="scene file, or a built-in study scene (sphere, uv-sphere, torus, plane); repeatable; "
                         "default: all built-in scenes (--quick: sphere, torus, plane)")
    ev.add_argument("--out", type=Path, default=Path("out/error-vs-time"), metavar="DIR",
                    help="output folder (default: out/error-vs-time)")
    ev.add_argument("--quick", action="store_true",
                    help="reduced sweep for CI: levels 0–4 at 160x120, the reference on every point")
    ev.add_argument("--frames", type=int, default=20, metavar="N",
                    help="timed frames per point, at least 20 (default 20)")
    ev.add_argument("--size", type=parse_size, metavar="WxH",
                    help="image size (default: the scene's; --quick: 160x120)")
    ev.add_argument("--no-plot", action="store_true", help="skip error_vs_time.png (no matplotlib needed)")
    add_backend(ev)
    add_shaders(ev)
    ev.set_defaults(study_run=_run_error_vs_time)
    sub.add_parser("stability", help="numerical stability catalogue of stiff and extreme cases",
                   description="The stability catalogue (shading_lab/study/stability/).", loader=_load_stability)


def _run_error_vs_time(args: argparse.Namespace) -> int:
    from ..progress import Progress
    from ..study import error_vs_time as ev
    from ..study.scenes import resolve_scene

    if args.frames < 20:
        raise LabError(f"--frames {args.frames}: at least 20 timed frames per point are needed for a stable median.")
    scenes = tuple(resolve_scene(s) for s in args.scene) if args.scene else None
    changes: dict[str, Any] = {"frames": args.frames, "backend": args.backend, "shader_dir": shader_dir(args)}
    if args.size:
        changes["size"] = args.size
    config = ev.quick_config(scenes, **changes) if args.quick else ev.full_config(scenes, **changes)
    for name, scene in config.scenes:
        budget.check(budget.Need(f"study error-vs-time ({name})", config.size or scene.render.size, budget.REFERENCE,
                                 len(config.speculars)))
    result = ev.run_sweep(config, Progress(ev.point_count(config), "error-vs-time"))
    for path in ev.write_outputs(result, args.out, plot=not args.no_plot):
        print(f"wrote {path}")
    print(ev.summary(result))
    return 0


def run(args: argparse.Namespace) -> int:
    from ..atomic_io import output_folder

    if getattr(args, "out", None) is not None:
        output_folder(args.out)
    return int(args.study_run(args) or 0)
