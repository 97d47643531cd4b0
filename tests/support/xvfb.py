"""A private virtual X display (Xvfb) for driving the window without a screen: tests and benchmarks."""

from __future__ import annotations

import os
import select
import subprocess
import time

START_TIMEOUT_S = 20


class XvfbError(RuntimeError):
    """Xvfb is missing or did not start; the message says which."""


def start_xvfb(size: tuple[int, int] = (1280, 1024)) -> tuple[subprocess.Popen, str]:
    """Start Xvfb with a 24-bit screen at least `size`, on a display number it picks itself (-displayfd).

    `-noreset`: by default the server resets when its last client leaves, and a window launched during
    that reset cannot connect. Returns the process and the DISPLAY value; the caller terminates it.
    """
    read_fd, write_fd = os.pipe()
    screen = f"{max(1280, size[0])}x{max(1024, size[1])}x24"
    command = ["Xvfb", "-displayfd", str(write_fd), "-screen", "0", screen, "-nolisten", "tcp", "-noreset"]
    try:
        proc = subprocess.Popen(command, pass_fds=(write_fd,), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    except FileNotFoundError:
        os.close(read_fd)
        os.close(write_fd)
        raise XvfbError("Xvfb is not installed ('apt-get install xvfb'; ./lab installs it).") from None
    os.close(write_fd)
    number = b""
    deadline = time.monotonic() + START_TIMEOUT_S
    while not number.endswith(b"\n") and time.monotonic() < deadline:
        if select.select([read_fd], [], [], 0.5)[0]:
            chunk = os.read(read_fd, 16)
            if not chunk:
                break
            number += chunk
    os.close(read_fd)
    if not number.strip().isdigit():
        proc.kill()
        error = proc.stderr.read().decode(errors="replace")[-500:] if proc.stderr else ""
        raise XvfbError(f"Xvfb did not start: {error}")
    return proc, f":{number.decode().strip()}"


def stop_process(proc: subprocess.Popen, timeout: float = 5.0) -> None:
    """Terminate a helper process (Xvfb, a test's server), killing it if it has not gone within `timeout` s."""
    proc.terminate()
    try:
        proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def stop_xvfb(proc: subprocess.Popen) -> None:
    stop_process(proc)
