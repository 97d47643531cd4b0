"""The parent's side of the grading child process: start it in its own process group, send it requests, wait
at most the wall-clock limit for each answer, and kill the whole group when it is done, hangs or crashes.

A shader that loops forever hangs the child's draw (or read-back), not the grader: the answer does not come
in time, the group is killed, and the check is "timed out". A driver crash or the memory limit ends the child:
"crashed". Nothing is left behind: `close()` kills the group in every case.

The child starts in the background: `Worker(...)` returns at once, and requests may be sent before it is ready
(they wait in its stdin). `send` and `receive` let the parent work while the child renders; answers come in the
order the requests were sent, each within `timeout` of the moment the child could start it: the later of its
request and the child's previous answer (or its being ready), as the child stamps them, however late the parent
reads them.
"""

from __future__ import annotations

import json
import os
import selectors
import signal
import subprocess
import sys
import tempfile
import time
from collections import deque
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .arrays import SUFFIX, read_arrays

DEFAULT_TIMEOUT = 20.0
"""Seconds one render (compile, draw, read-back) may take in the child; a normal check takes well under one."""
START_TIMEOUT = 60.0
"""Seconds the child may take to import the lab and create its GL context."""
DEFAULT_MEMORY = 4 << 30
"""The child's address-space limit (RLIMIT_AS): 4 GiB; llvmpipe needs well under 1 GiB at 320x240."""


NOT_RUN = "not run"
"""The status of a request sent after the one that stopped the child: it was never rendered; send it again to a
fresh child."""
STOPPED_BEFORE = "the grading process had stopped before this render"


@dataclass
class Rendered:
    """One answer: status "ok" with the image and coverage, or "compile error" / "refused" / "timed out" /
    "crashed" with a message, or NOT_RUN."""

    status: str
    image: np.ndarray | None = None
    coverage: np.ndarray | None = None
    message: str = ""
    seconds: float = 0.0


def _not_run() -> Rendered:
    """The answer to a request the child never reached (it had stopped)."""
    return Rendered(NOT_RUN, message=STOPPED_BEFORE)


class Pending:
    """A request sent to the child, answered by `Worker.receive` (`result` is set once the answer is in)."""

    def __init__(self, name: str, sent: float):
        self.name, self.sent = name, sent
        self.result: Rendered | None = None


class Worker:
    """One child process rendering one composed shader folder."""

    def __init__(self, shader_dir: Path, timeout: float = DEFAULT_TIMEOUT, memory: int = DEFAULT_MEMORY,
                 threads: int | None = None):
        self.shader_dir, self.timeout = shader_dir, timeout
        self._tmp = tempfile.TemporaryDirectory(prefix="shading-lab-worker-")
        self.out_dir = Path(self._tmp.name)
        self._stderr = open(self.out_dir / "stderr.txt", "w+b")
        env = dict(os.environ)
        if threads:
            env["LP_NUM_THREADS"] = str(threads)
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "shading_lab.exercises.worker", str(shader_dir), str(self.out_dir), str(memory),
             str(os.getpid())],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._stderr, start_new_session=True, env=env,
            cwd=self.out_dir)
        self._started = time.monotonic()
        self._buffer = b""
        self._count = 0
        self._renderer: str | None = None
        self._pending: deque[Pending] = deque()
        self._clock = 0.0
        self.dead: str | None = None

    def _await_ready(self) -> None:
        if self._renderer is not None or self.dead:
            return
        ready = self._receive(self._started + START_TIMEOUT - time.monotonic())
        if ready is None or "ready" not in ready:
            self.dead = self.dead or "crashed"
            self.kill()
            return
        self._renderer = ready["ready"]
        self._clock = self._stamp(ready, self._started)

    @property
    def renderer_string(self) -> str:
        """The child's GL renderer string ("" if it did not start); waits for the child to be ready."""
        self._await_ready()
        return self._renderer or ""

    def _receive(self, timeout: float) -> dict | None:
        """The next JSON line from the child, or None (and the group killed) if it ends or takes too long."""
        deadline = time.monotonic() + timeout
        with selectors.DefaultSelector() as sel:
            sel.register(self.proc.stdout, selectors.EVENT_READ)
            while b"\n" not in self._buffer:
                left = deadline - time.monotonic()
                if not sel.select(max(left, 0.0)):  # an answer already there counts, however late it is read
                    self.dead = "timed out"
                    self.kill()
                    return None
                chunk = os.read(self.proc.stdout.fileno(), 65536)
                if not chunk:
                    self.dead = "crashed"
                    self.kill()
                    return None
                self._buffer += chunk
        line, _, self._buffer = self._buffer.partition(b"\n")
        try:
            return json.loads(line)
        except ValueError:
            self.dead = "crashed"
            self.kill()
            return None

    def send(self, scene: Path, mode: str, size: tuple[int, int], terms: tuple[str, ...] | None = None,
             shaders: Path | None = None) -> Pending:
        """Ask for one check's GPU image (of some terms alone, with `terms`; from another shader folder, with
        `shaders`) without waiting for it."""
        self._count += 1
        pending = Pending(f"r{self._count}", time.monotonic())
        if self.dead:
            pending.result = _not_run()
            return pending
        request = {"scene": str(scene), "mode": mode, "size": list(size), "terms": None if terms is None else
                   list(terms), "out": pending.name, "shaders": None if shaders is None else str(shaders)}
        try:
            self.proc.stdin.write((json.dumps(request) + "\n").encode())
            self.proc.stdin.flush()
        except OSError:
            self._await_ready()  # a child that died at start says so on its stderr
            self.dead = self.dead or "crashed"
            self.kill()
            pending.result = self._lost()
            return pending
        self._pending.append(pending)
        return pending

    def receive(self, pending: Pending) -> Rendered:
        """The answer to `pending`, waiting for it (and for the answers to the requests sent before it)."""
        while pending.result is None:
            self._receive_next()
        return pending.result

    def _receive_next(self) -> None:
        head = self._pending.popleft()
        self._await_ready()
        answer = None
        start = max(head.sent, self._clock)
        if not self.dead:
            answer = self._receive(start + self.timeout - time.monotonic())
        now = self._stamp(answer, start) if answer is not None else time.monotonic()
        seconds, self._clock = now - start, now
        if answer is None:
            head.result = self._lost(seconds)
            for p in self._pending:
                p.result = _not_run()
            self._pending.clear()
        elif answer.get("status") != "ok":
            head.result = Rendered(answer.get("status", "crashed"), message=answer.get("message", ""),
                                   seconds=seconds)
        else:
            path = self.out_dir / f"{head.name}{SUFFIX}"
            data = read_arrays(path)
            image, coverage = data["image"], data["coverage"]
            path.unlink()
            head.result = Rendered("ok", image, coverage, seconds=seconds)

    @staticmethod
    def _stamp(answer: dict, earliest: float) -> float:
        """When the child wrote `answer` (its time.monotonic(): one clock for every process of the machine), kept
        between `earliest` and now: the next render's time limit counts from there, not from when the parent,
        busy with references or comparisons, read the answer."""
        now = time.monotonic()
        t = answer.get("t")
        return min(now, max(earliest, float(t))) if isinstance(t, (int, float)) else now

    def _lost(self, seconds: float = 0.0) -> Rendered:
        return Rendered(self.dead or "crashed", message=self.death_message(), seconds=seconds)

    def render(self, scene: Path, mode: str, size: tuple[int, int], terms: tuple[str, ...] | None = None,
               shaders: Path | None = None) -> Rendered:
        """One check's GPU image, waited for (`send` then `receive`)."""
        return self.receive(self.send(scene, mode, size, terms, shaders))

    def death_message(self) -> str:
        if self.dead == "timed out":
            return (f"the render took longer than {self.timeout:g} s (a loop that never ends, or GLSL that takes "
                    "too long to compile?) and was stopped; no points.")
        tail = ""
        try:
            self._stderr.seek(0)
            lines = [l for l in self._stderr.read()[-4000:].decode("utf-8", "replace").splitlines() if l.strip()]
            tail = lines[-1].strip() if lines else ""
        except (OSError, ValueError):
            pass
        code = self.proc.returncode
        how = (f"killed by {signal.Signals(-code).name}" if code is not None and code < 0 and -code in
               signal.valid_signals() else f"exit status {code}")
        return f"the grading process ended ({how}{': ' + tail[:300] if tail else ''}); no points."

    def kill(self) -> None:
        """Kill the child's whole process group and reap it."""
        if self.proc.returncode is None:  # not reaped yet, so the group id is still the child's
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            pass

    def close(self) -> None:
        for stream in (self.proc.stdin, self.proc.stdout):
            try:
                stream.close()
            except OSError:
                pass
        self.kill()
        self._stderr.close()
        self._tmp.cleanup()

    def __enter__(self) -> "Worker":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
