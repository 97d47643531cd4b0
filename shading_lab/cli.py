"""`shading-lab` command line: the command table, argument parsing and error reporting.

Each command lives in `shading_lab/commands/<name>.py` with `add_arguments(parser)` and `run(args)`;
only the chosen command's module is imported, so `render` never imports glfw. User mistakes arrive as
`LabError` and are printed as one paragraph with exit code 2; anything else is a bug and keeps its
traceback.
"""

from __future__ import annotations

import os
import signal
import threading

INTERRUPTED = "shading-lab: interrupted; no output was left half-written."


def _interrupted_while_starting(_signum: int, _frame: object) -> None:
    """Ctrl-C while this module and its imports load (before `main` can catch it): the one line `main` prints,
    exit status 130, and no traceback; nothing has been written yet."""
    os.write(2, (INTERRUPTED + "\n").encode())
    os._exit(130)


_STARTING = threading.current_thread() is threading.main_thread() and \
    signal.getsignal(signal.SIGINT) is signal.default_int_handler
if _STARTING:
    signal.signal(signal.SIGINT, _interrupted_while_starting)

import argparse  # noqa: E402  (after the Ctrl-C handler: these imports are what it covers)
import importlib  # noqa: E402
import logging  # noqa: E402
import sys  # noqa: E402
import textwrap  # noqa: E402
import warnings  # noqa: E402

from .errors import LabError, LabWarning  # noqa: E402

COMMANDS: dict[str, str] = {
    "render": "render a scene headless to PNG (8-bit) or NPY (float32 radiance)",
    "shader": "print the exact GLSL that runs for a scene, mode and stage",
    "compare": "render with the GPU and the NumPy reference and report their difference",
    "view": "open the interactive window (keys toggle modes, terms, lights; live shader editing)",
    "study": "error-vs-time sweep and numerical stability catalogue",
    "bench": "per-frame times of each mode against a bare moderngl baseline",
    "profile": "plot the radiance along one image row or column, one curve per mode (Mach bands, missed highlights)",
    "lobe": "polar plots of the light a surface point sends in each direction (diffuse, Phong and Blinn lobes)",
    "grid": "a sheet of panels sweeping one or two scene values (--vary PATH=V1,V2,...), rows × columns",
    "turntable": "animate the camera orbiting the scene: animated PNG, lossless WebP, GIF or MP4",
    "gallery": "draw every lecture figure of scenes/lecture/ into a folder, each by the command its scene names",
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
    para = textwrap.fill("shading-lab: error: " + " ".join(head.split()), width=100, break_on_hyphens=False,
                         break_long_words=False)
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


class _Stdout:
    """Standard output as the commands see it: a write that fails (a full disk, `> /dev/full`) is a user
    problem reported as one paragraph; a closed pipe (`| head -1`) passes through as BrokenPipeError."""

    def __init__(self, stream):
        self._stream = stream

    def _guard(self, call, *args):
        try:
            return call(*args)
        except BrokenPipeError:
            raise
        except OSError as exc:
            raise LabError(f"standard output cannot be written ({exc.strerror or exc}); the files the command "
                           "wrote, if any, are complete.") from None

    def write(self, text: str) -> int:
        return self._guard(self._stream.write, text)

    def flush(self) -> None:
        self._guard(self._stream.flush)

    def __getattr__(self, name: str):
        return getattr(self._stream, name)


def _escape_unencodable(stream) -> str | None:
    """Print names the terminal's encoding cannot show (a file name that is not UTF-8) as escapes, not a
    UnicodeEncodeError; returns the previous error handler."""
    old = getattr(stream, "errors", None)
    if old is not None and hasattr(stream, "reconfigure"):
        try:
            stream.reconfigure(errors="backslashreplace")
        except (ValueError, OSError):
            return None
        return old
    return None


def _quiet_after_broken_pipe() -> int:
    """The conventional quiet exit on a closed pipe: no message, the status of a SIGPIPE death, and nothing
    more written to the pipe when Python flushes at exit."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.__stdout__.fileno())
    except (OSError, AttributeError, ValueError):
        pass
    return 128 + signal.SIGPIPE


def lab_warnings(previous):
    """A `warnings.showwarning` that prints each `LabWarning` as one `shading-lab: warning: …` line on stderr and
    hands other warnings to `previous`."""

    def show(message, category, filename, lineno, file=None, line=None) -> None:
        if issubclass(category, LabWarning):
            print(f"shading-lab: {category.prefix}: {message}", file=sys.stderr)
        else:
            previous(message, category, filename, lineno, file, line)

    return show


def main(argv: list[str] | None = None) -> int:
    """The whole process's error handling: imports, parsing, the command, and its output."""
    argv = list(sys.argv[1:] if argv is None else argv)
    previous = _catch_termination()
    streams = {name: getattr(sys, name) for name in ("stdout", "stderr")}
    errors = {name: _escape_unencodable(stream) for name, stream in streams.items()}
    sys.stdout = _Stdout(streams["stdout"])
    try:
        try:
            code = _run(argv)
            sys.stdout.flush()
            return code
        except LabError as exc:
            print(format_error(exc), file=sys.stderr)
            return 2
    except KeyboardInterrupt:
        print(INTERRUPTED, file=sys.stderr)
        return 130
    except Terminated as exc:
        name = signal.Signals(exc.signum).name
        print(f"shading-lab: stopped by {name}; no output was left half-written.", file=sys.stderr)
        return 128 + exc.signum
    except BrokenPipeError:
        return _quiet_after_broken_pipe()
    finally:
        sys.stdout = streams["stdout"]
        for name, old in errors.items():
            if old is not None:
                getattr(sys, name).reconfigure(errors=old)
        for signum, handler in previous.items():
            signal.signal(signum, handler if handler is not None else signal.SIG_DFL)


def _run(argv: list[str]) -> int:
    """Parse (importing only the chosen command) and run the command; LabErrors reach `main`."""
    chosen = next((a for a in argv if not a.startswith("-")), None)
    parser = build_parser(chosen if chosen in COMMANDS else None)
    args = parser.parse_args(argv)
    # trimesh's log about a file it reads is answered by the lab's own message (MeshError or the hygiene report)
    logging.getLogger("trimesh").setLevel(logging.ERROR)
    with warnings.catch_warnings():
        warnings.simplefilter("always", LabWarning)
        warnings.showwarning = lab_warnings(warnings.showwarning)
        return int(args.func(args) or 0)


if _STARTING and signal.getsignal(signal.SIGINT) is _interrupted_while_starting:
    signal.signal(signal.SIGINT, signal.default_int_handler)  # from here on `main` catches KeyboardInterrupt

if __name__ == "__main__":
    sys.exit(main())
