"""`shading-lab` command line: the command table, argument parsing and error reporting.

Each command lives in `shading_lab/commands/<name>.py` with `add_arguments(parser)` and `run(args)`;
only the chosen command's module is imported, so `render` never imports glfw. User mistakes arrive as
`LabError` and are printed as one paragraph with exit code 2; anything else is a bug and keeps its
traceback.
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys
import threading
import textwrap

from .errors import LabError

COMMANDS: dict[str, str] = {
    "render": "render a scene headless to PNG (8-bit) or NPY (float32 radiance)",
    "shader": "print the exact GLSL that runs for a scene, mode and stage",
    "compare": "render with the GPU and the NumPy reference and report their difference",
    "view": "open the interactive window (keys toggle modes, terms, lights; live shader editing)",
    "study": "error-vs-time sweep and numerical stability catalogue",
    "bench": "per-frame times of each mode against a bare moderngl baseline",
}


def _command_module(name: str):
    return importlib.import_module(f"{__package__}.commands.{name}")


def build_parser(chosen: str | None = None) -> argparse.ArgumentParser:
    """The parser; only the chosen command's module is imported to declare its arguments."""
    parser = argparse.ArgumentParser(
        prog="shading-lab",
        description="A GPU shader playground for the Phong illumination model and flat, Gouraud and Phong shading.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, help_text in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        if name == chosen:
            module = _command_module(name)
            module.add_arguments(p)
            p.set_defaults(func=module.run)
    return parser


def format_error(exc: BaseException) -> str:
    """One paragraph; multi-line messages (compiler logs) keep their lines after the first."""
    text = str(exc).strip()
    head, _, rest = text.partition("\n")
    para = textwrap.fill("shading-lab: error: " + " ".join(head.split()), width=100)
    return para + ("\n" + rest if rest else "")


class Terminated(BaseException):
    """SIGTERM or SIGHUP, raised in the main thread so that every atomic write on the way out removes its
    temporary file, as on Ctrl-C (a BaseException, so no `except Exception` swallows it)."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


TERMINATING_SIGNALS = (signal.SIGTERM, signal.SIGHUP)


def _raise_terminated(signum: int, _frame: object) -> None:
    raise Terminated(signum)


def _catch_termination() -> dict:
    """Turn SIGTERM and SIGHUP into `Terminated`, unless the caller ignores them (nohup) or this is not the
    main thread; returns the handlers to put back."""
    previous = {}
    if threading.current_thread() is threading.main_thread():
        for signum in TERMINATING_SIGNALS:
            handler = signal.getsignal(signum)
            if handler is not signal.SIG_IGN:
                previous[signum] = handler
                signal.signal(signum, _raise_terminated)
    return previous


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    previous = _catch_termination()
    try:
        return _run(argv)
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler if handler is not None else signal.SIG_DFL)


def _run(argv: list[str]) -> int:
    chosen = next((a for a in argv if not a.startswith("-")), None)
    parser = build_parser(chosen if chosen in COMMANDS else None)
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except LabError as exc:
        print(format_error(exc), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("shading-lab: interrupted; no output was left half-written.", file=sys.stderr)
        return 130
    except Terminated as exc:
        name = signal.Signals(exc.signum).name
        print(f"shading-lab: stopped by {name}; no output was left half-written.", file=sys.stderr)
        return 128 + exc.signum


if __name__ == "__main__":
    sys.exit(main())
