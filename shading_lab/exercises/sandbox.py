"""The parent's side of the grading child process: start it in its own process group, send it requests, wait
at most the wall-clock limit for each answer, and kill the whole group when it is done, hangs or crashes.

A shader that loops forever hangs the child's draw (or read-back), not the grader: the answer does not come
in time, the group is killed, and the check is "timed out". A driver crash or the memory limit ends the child:
"crashed". Nothing is left behind: `close()` kills the group in every case.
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
from dataclasses import dataclass
from pathlib import Path

import numpy as np

DEFAULT_TIMEOUT = 20.0
"""Seconds one render (compile, draw, read-back) may take in the child; a normal check takes well under one."""
START_TIMEOUT = 60.0
"""Seconds the child may take to import the lab and create its GL context."""
DEFAULT_MEMORY = 4 << 30
"""The child's address-space limit (RLIMIT_AS): 4 GiB; llvmpipe needs well under 1 GiB at 320x240."""


@dataclass
class Rendered:
    """One answer: status "ok" with the image and coverage, or "compile error" / "refused" / "timed out" /
    "crashed" with a message."""

    status: str
    image: np.ndarray | None = None
    coverage: np.ndarray | None = None
    message: str = ""
    seconds: float = 0.0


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
        self._buffer = b""
        self._count = 0
        self.renderer_string = ""
        self.dead: str | None = None
        ready = self._receive(START_TIMEOUT)
        if ready is None or "ready" not in ready:
            self.dead = self.dead or "crashed"
        else:
            self.renderer_string = ready["ready"]

    def _receive(self, timeout: float) -> dict | None:
        """The next JSON line from the child, or None (and the group killed) if it ends or takes too long."""
        deadline = time.monotonic() + timeout
        with selectors.DefaultSelector() as sel:
            sel.register(self.proc.stdout, selectors.EVENT_READ)
            while b"\n" not in self._buffer:
                left = deadline - time.monotonic()
                if left <= 0 or not sel.select(left):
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

    def render(self, scene: Path, mode: str, size: tuple[int, int], terms: tuple[str, ...] | None = None,
               shaders: Path | None = None) -> Rendered:
        """One check's GPU image (of some terms alone, with `terms`; from another shader folder, with `shaders`)."""
        if self.dead:
            return Rendered(self.dead, message=self.death_message())
        self._count += 1
        name = f"r{self._count}"
        request = {"scene": str(scene), "mode": mode, "size": list(size), "terms": None if terms is None else
                   list(terms), "out": name, "shaders": None if shaders is None else str(shaders)}
        start = time.perf_counter()
        try:
            self.proc.stdin.write((json.dumps(request) + "\n").encode())
            self.proc.stdin.flush()
        except OSError:
            self.dead = "crashed"
            self.kill()
            return Rendered(self.dead, message=self.death_message())
        answer = self._receive(self.timeout)
        seconds = time.perf_counter() - start
        if answer is None:
            return Rendered(self.dead or "crashed", message=self.death_message(), seconds=seconds)
        if answer.get("status") != "ok":
            return Rendered(answer.get("status", "crashed"), message=answer.get("message", ""), seconds=seconds)
        path = self.out_dir / f"{name}.npz"
        with np.load(path) as data:
            image, coverage = data["image"], data["coverage"]
        path.unlink()
        return Rendered("ok", image, coverage, seconds=seconds)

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
