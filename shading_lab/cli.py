"""`shading-lab` command line: running the chosen command and reporting its errors.

Each command lives in `shading_lab/commands/<name>.py` with `add_arguments(parser)` and `run(args)`; the command
table and the parser are `shading_lab.commands`', which imports only the chosen command's module, so `render` never
imports glfw. User mistakes arrive as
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

import sys  # noqa: E402  (after the Ctrl-C handler: these imports are what it covers)
import warnings  # noqa: E402

from .commands import COMMANDS, build_parser  # noqa: E402
from .errors import LabError, LabWarning, format_error  # noqa: E402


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
    chosen = chosen if chosen in COMMANDS else None
    parser = build_parser(chosen, listing=chosen is None or argv[0] != chosen)
    args = parser.parse_args(argv)
    with warnings.catch_warnings():
        warnings.simplefilter("always", LabWarning)
        warnings.showwarning = lab_warnings(warnings.showwarning)
        return int(args.func(args) or 0)


if _STARTING and signal.getsignal(signal.SIGINT) is _interrupted_while_starting:
    signal.signal(signal.SIGINT, signal.default_int_handler)  # from here on `main` catches KeyboardInterrupt

if __name__ == "__main__":
    sys.exit(main())
