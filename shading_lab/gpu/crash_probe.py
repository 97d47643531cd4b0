"""Try to create a GL context and draw in a short-lived child process first, so that a driver that crashes cannot
take the lab's process down with it.

Mesa crashes instead of failing in some environments, measured with Mesa 22.3: `GALLIUM_DRIVER` naming a driver
OSMesa lacks (zink, swr, d3d12, i915, a typo) or `MESA_GLSL_VERSION_OVERRIDE=100` segfaults in
`OSMesaCreateContextAttribs`; `GALLIUM_DRIVER=virpipe` without a virgl server aborts EGL. `LP_NATIVE_VECTOR_WIDTH`
below 32 corrupts llvmpipe's heap on both, which a probe does not always trip, so `known_bad_setting` refuses it.
OSMesa is probed every time (it is the fallback, reached when something is off already); EGL only when the
environment sets one of the variables that choose or tune Mesa's driver, so the normal path costs nothing.
"""

from __future__ import annotations

import os
import signal
import sys
from pathlib import Path

PROBE_TIMEOUT_S = 30
MIN_VECTOR_BITS = 32
DRIVER_SETTINGS = ("GALLIUM_DRIVER", "MESA_LOADER_DRIVER_OVERRIDE", "MESA_GL_VERSION_OVERRIDE",
                   "MESA_GLSL_VERSION_OVERRIDE", "LIBGL_DRIVERS_PATH")
DRIVER_SETTING_PREFIXES = ("LP_", "GALLIVM_", "SOFTPIPE_")
HARMLESS_SETTINGS = ("LP_NUM_THREADS",)
"""Tuning that cannot crash llvmpipe (its thread count, clamped by Mesa, any text read as a number): no probe for it.
Machines and test runs set it often, and a probe costs each start a child process that makes a context."""
CHILD = "shading_lab.gpu.probe_child"
"""The module the child runs (`python -m`): it imports `context`, which imports this module, so it lives apart."""


def driver_settings() -> list[str]:
    """`NAME=value` for each variable in the environment that chooses or tunes Mesa's driver (HARMLESS_SETTINGS
    left out)."""
    return [f"{name}={value}" for name, value in sorted(os.environ.items())
            if value and name not in HARMLESS_SETTINGS
            and (name in DRIVER_SETTINGS or name.startswith(DRIVER_SETTING_PREFIXES))]


def known_bad_setting() -> str | None:
    """Why a setting is refused before any driver sees it, or None: these corrupt memory rather than crash at once,
    so a probe cannot be trusted to catch them (measured: LP_NATIVE_VECTOR_WIDTH from 0 to 31)."""
    width = os.environ.get("LP_NATIVE_VECTOR_WIDTH", "").strip()
    if width.isdigit() and int(width) < MIN_VECTOR_BITS:
        return (f"LP_NATIVE_VECTOR_WIDTH={width} is narrower than one 32-bit float, and llvmpipe crashes or "
                "corrupts its memory with it (so no driver was started): unset LP_NATIVE_VECTOR_WIDTH, or set it "
                "to 128 or 256")
    return None


def needs_probe(backend: str) -> bool:
    return backend == "osmesa" or bool(driver_settings())


def crash_in_child(backend: str) -> str | None:
    """How creating a `backend` context and drawing one triangle killed a child process, or None when the child
    ended normally (whether or not it got a context: the caller then tries in-process and reports a refusal in
    its own words). Drawing matters: some settings crash llvmpipe only when it compiles a shader."""
    import subprocess  # here, not at the top: a plain EGL start never probes

    root = str(Path(__file__).resolve().parents[2])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in (root, os.environ.get("PYTHONPATH")) if p)}
    command = [sys.executable, "-m", CHILD, backend]
    try:
        done = subprocess.run(command, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                              stderr=subprocess.PIPE, timeout=PROBE_TIMEOUT_S, env=env)
    except subprocess.TimeoutExpired:
        return (f"creating a context and drawing one triangle did not finish within {PROBE_TIMEOUT_S} s (tried in a "
                "child process)")
    except OSError:
        return None  # no child can be started (process limit): the in-process attempt is all there is
    if done.returncode == 0:
        return None
    if done.returncode < 0:
        try:
            how = f"killed by {signal.Signals(-done.returncode).name}"
        except ValueError:
            how = f"killed by signal {-done.returncode}"
    else:
        how = f"exit status {done.returncode}"
    said = [line.strip() for line in done.stderr.decode(errors="replace").splitlines() if line.strip()]
    last = f", after the driver printed {said[-1][:160]!r}" if said else ""
    return (f"creating a context and drawing one triangle crashed the driver ({how}{last}; it was tried in a child "
            "process, so only that died)")
