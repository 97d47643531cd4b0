"""Headless OpenGL 3.3 core contexts: EGL (Mesa's llvmpipe, NVIDIA), with OSMesa as the fallback.

OSMesa attaches through moderngl's public `create_context(context=loader)` with the ctypes loader in
`osmesa.py`; it is optional (Mesa 25.1 removed it). When no context can be made, the error says for each
backend what failed and which package or setting fixes it.

Two hazards are handled here because they kill or hang the process instead of raising:
- a driver that crashes (`crash_probe.py` refuses settings known to corrupt memory and tries in a child first);
- a process forked after it started a driver: Mesa's threads stay in the parent, so a context made or used in
  the child hangs. `_DRIVER_STARTED_IN` remembers which process started each backend's driver; it is the one
  piece of module state here, and it mirrors state the driver itself keeps for the life of the process.

Which libraries are loaded can be changed from the environment: glcontext reads
`GLCONTEXT_LINUX_LIBEGL` and `GLCONTEXT_LINUX_LIBGL` (EGL), and `osmesa.py` reads
`SHADING_LAB_LIBOSMESA` (OSMesa). The tests use them to simulate a machine without the libraries.
"""

from __future__ import annotations

import os
import re

import moderngl

from ..errors import ContextError, ForkError
from . import crash_probe
from .osmesa import LIBRARY_ENV as OSMESA_ENV
from .osmesa import OSMesaLoader, OSMesaMissing, load_library

REQUIRED_GL = 330
BACKENDS = ("auto", "egl", "osmesa")
LABELS = {"egl": "EGL", "osmesa": "OSMesa"}

_EGL_ERRORS = {0x3001: "EGL_NOT_INITIALIZED", 0x3003: "EGL_BAD_ALLOC", 0x3005: "EGL_BAD_CONFIG",
               0x3008: "EGL_BAD_DISPLAY", 0x3009: "EGL_BAD_MATCH", 0x300C: "EGL_BAD_PARAMETER"}
_ENV_SETTINGS = ("GLCONTEXT_LINUX_LIBEGL", "GLCONTEXT_LINUX_LIBGL", OSMESA_ENV, "LIBGL_ALWAYS_SOFTWARE",
                 "__EGL_VENDOR_LIBRARY_FILENAMES", "__EGL_VENDOR_LIBRARY_DIRS", "EGL_PLATFORM",
                 "GLCONTEXT_GLVERSION", "GLCONTEXT_DEVICE_INDEX")
_TOO_OLD = ("a driver with OpenGL 3.3 core is needed: update Mesa ('apt-get install libgl1-mesa-dri'), or on an "
            "old GPU use Mesa's software rasterizer (LIBGL_ALWAYS_SOFTWARE=1)")
_NO_OSMESA = ("install it with 'apt-get install libosmesa6' where the distribution has it; Mesa 25.1 removed "
              "OSMesa, so on newer systems use EGL (the default '--backend auto', or '--backend egl')")
_FORK_FIX = ("start worker processes with multiprocessing's 'spawn' or 'forkserver' method "
             "(multiprocessing.get_context('spawn').Pool(...)), or create the Renderer in each worker and none "
             "in the parent before it forks")

_DRIVER_STARTED_IN: dict[str, int] = {}


EGL_SONAMES = {"libgl": "libGL.so.1", "libegl": "libEGL.so.1"}


def _egl_libraries() -> dict[str, str]:
    """The sonames glcontext would find, where the dynamic loader opens them: glcontext's own lookup,
    `ctypes.util.find_library`, runs `ldconfig -p` twice (20-40 ms of a cold start on a quiet machine, 150 ms
    under load). Left to glcontext where one does not open (another layout) and where `GLCONTEXT_LINUX_LIBGL`
    or `GLCONTEXT_LINUX_LIBEGL` names a library (glcontext lets those win)."""
    import ctypes

    found = {}
    for key, soname in EGL_SONAMES.items():
        try:
            ctypes.CDLL(soname)
        except OSError:
            return {}
        found[key] = soname
    return found


_GLCONTEXT_EGL_ENV = ("GLCONTEXT_LINUX_LIBEGL", "GLCONTEXT_LINUX_LIBGL", "GLCONTEXT_GLVERSION", "GLCONTEXT_DEVICE_INDEX")
"""The settings glcontext's EGL backend reads from the environment, over what it is given."""


def open_context(backend: str) -> moderngl.Context:
    """One backend's context, as the library gives it: no probe, no fork check, no diagnosis. moderngl refuses
    (ValueError "got version ...") a context below OpenGL 3.3.

    With the EGL libraries named and none of glcontext's settings in the environment, the context comes from
    glcontext's EGL module itself, with the arguments glcontext's `get_backend_by_name("egl")` would pass it: that
    wrapper imports `ctypes.util` for a lookup the names make needless, and with it `shutil`, `subprocess` and
    `tempfile` (about 10 ms of a cold render). Otherwise the wrapper does it all, the environment included."""
    if backend == "egl":
        libraries = _egl_libraries()
        if libraries and not any(os.environ.get(name) for name in _GLCONTEXT_EGL_ENV):
            from glcontext import egl

            context = egl.create_context(mode="standalone", glversion=REQUIRED_GL, device_index=0, **libraries)
            return moderngl.create_context(require=REQUIRED_GL, standalone=True, context=context)
        return moderngl.create_context(require=REQUIRED_GL, standalone=True, backend="egl", **libraries)
    loader = OSMesaLoader()
    try:
        return moderngl.create_context(require=REQUIRED_GL, standalone=True, context=loader)
    except BaseException:
        loader.release()
        raise


def _egl_code(text: str) -> str:
    m = re.search(r"\(0x([0-9a-fA-F]+)\)", text)
    return _EGL_ERRORS.get(int(m.group(1), 16), f"0x{m.group(1)}") if m else ""


def _diagnose(backend: str, exc: BaseException) -> str:
    """What failed in one backend, in words, and what to install or change."""
    text = str(exc).strip() or type(exc).__name__
    got = re.search(r"got version (\d+)", text)
    if got:
        version = int(got.group(1))
        return f"{LABELS[backend]} gave OpenGL {version // 100}.{version % 100 // 10}; {_TOO_OLD}"
    if backend == "osmesa":
        if isinstance(exc, OSMesaMissing):
            return f"{text}; {_NO_OSMESA}"
        if "OpenGL 3.3" in text:
            return f"OSMesa offers no OpenGL 3.3 core context; {_TOO_OLD}"
        return f"{text}; reinstall Mesa's OSMesa ('apt-get install libosmesa6')"
    missing = re.match(r"^(.*) not loaded$", text)
    if missing:
        lib = missing.group(1)
        package = "libgl1" if "libGL" in lib and "EGL" not in lib else "libegl1"
        return f"the library {lib} could not be loaded; install it with 'apt-get install {package}'"
    if "found 0 devices" in text or "eglQueryDevicesEXT" in text or "eglGetPlatformDisplay" in text:
        return (f"EGL found no device to render on ({text}): libEGL has no driver; install Mesa's "
                "('apt-get install libegl-mesa0 libgl1-mesa-dri') or your GPU vendor's EGL driver")
    if "eglInitialize" in text:
        return (f"the EGL driver could not start ({text}, {_egl_code(text)}); install Mesa's drivers "
                "('apt-get install libegl-mesa0 libgl1-mesa-dri')")
    if "eglCreateContext" in text or "eglChooseConfig" in text:
        return f"the EGL driver refused an OpenGL 3.3 core context ({text}, {_egl_code(text)}); {_TOO_OLD}"
    return f"{text}; install Mesa's EGL ('apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri')"


def _crash_advice() -> str:
    """What to change after a driver crashed in the probe: the settings that chose it, or Mesa itself."""
    driver = os.environ.get("GALLIUM_DRIVER")
    if driver:
        return (f"GALLIUM_DRIVER={driver} names a Gallium driver Mesa cannot start here (OSMesa renders only with "
                "llvmpipe or softpipe; EGL needs the driver's hardware or service): unset GALLIUM_DRIVER, or set "
                "it to llvmpipe")
    if crash_probe.driver_settings():
        return "unset the Mesa settings named below to get Mesa's default driver (llvmpipe)"
    return "Mesa's driver is broken: reinstall it ('apt-get install --reinstall libgl1-mesa-dri libosmesa6')"


def _environment_note() -> str:
    """Settings in the environment that change which GL stack loads, since they are a likely cause."""
    found = [f"{name}={os.environ[name]}" for name in _ENV_SETTINGS if os.environ.get(name)]
    found += crash_probe.driver_settings()
    if not found:
        return ""
    return (f" Note: the environment sets {', '.join(found)}; these settings change which GL libraries and "
            "driver load and what they offer.")


def _refuse_after_fork(backend: str) -> None:
    """Raise ForkError when this process is a fork of the one that started `backend`'s driver."""
    started_in = _DRIVER_STARTED_IN.get(backend)
    if started_in is not None and started_in != os.getpid():
        raise ForkError(
            f"no {LABELS[backend]} context can be made in this process ({os.getpid()}): it was forked from "
            f"process {started_in} after that one had started Mesa's {LABELS[backend]} driver, whose threads do "
            f"not survive fork, so rendering here would hang. To render in parallel, {_FORK_FIX}.")


def check_same_process(created_in: int, backend: str) -> None:
    """Raise ForkError when a context made in process `created_in` is used in a forked child of it."""
    if os.getpid() != created_in:
        raise ForkError(
            f"this Renderer's {LABELS.get(backend, backend)} context was made in process {created_in}, and this "
            f"process ({os.getpid()}) is a fork of it: a GL context does not survive fork, so using it would "
            f"hang. To render in parallel, {_FORK_FIX}.")


def _attempt(backend: str) -> moderngl.Context:
    """One backend's context, in-process once a child has shown that trying does not crash."""
    bad = crash_probe.known_bad_setting()
    if bad is not None:
        raise ContextError(bad)
    if backend == "osmesa":
        load_library()  # a missing libOSMesa (Mesa 25.1 and later) is answered without starting a probe
    if crash_probe.needs_probe(backend):
        crash = crash_probe.crash_in_child(backend)
        if crash is not None:
            raise ContextError(f"{crash}; {_crash_advice()}")
    _DRIVER_STARTED_IN.setdefault(backend, os.getpid())
    return open_context(backend)


def create_context(backend: str = "auto") -> tuple[moderngl.Context, str]:
    """A headless context and the name of the backend that made it; `auto` tries EGL, then OSMesa."""
    if backend not in BACKENDS:
        raise ContextError(f"unknown backend {backend!r}; one of {', '.join(BACKENDS)} was expected.")
    order = ("egl", "osmesa") if backend == "auto" else (backend,)
    problems = []
    for name in order:
        _refuse_after_fork(name)
        try:
            ctx = _attempt(name)
        except ContextError as exc:
            problems.append(f"{LABELS[name]}: {exc}")
            continue
        except Exception as exc:  # each backend fails in its own way (OSError, moderngl.Error, glcontext's Exception)
            problems.append(f"{LABELS[name]}: {_diagnose(name, exc)}")
            continue
        return ctx, name
    tried = " or ".join(LABELS[name] for name in order)
    raise ContextError(f"no headless OpenGL 3.3 core context could be created with {tried}. " + ". ".join(problems)
                       + "." + _environment_note())


def check_target_size(ctx: moderngl.Context, size: tuple[int, int]) -> None:
    """Refuse a framebuffer larger than this GL implementation allows, naming its limits."""
    w, h = size
    renderbuffer = int(ctx.info["GL_MAX_RENDERBUFFER_SIZE"])
    view_w, view_h = (int(v) for v in ctx.info["GL_MAX_VIEWPORT_DIMS"])
    limit = (min(renderbuffer, view_w), min(renderbuffer, view_h))
    if w > limit[0] or h > limit[1]:
        raise ContextError(
            f"an image of {w}x{h} pixels is larger than this OpenGL ({ctx.info.get('GL_RENDERER', '?')}) can render "
            f"(GL_MAX_RENDERBUFFER_SIZE = {renderbuffer}, GL_MAX_VIEWPORT_DIMS = {view_w}x{view_h}); "
            f"a size of at most {limit[0]}x{limit[1]} was expected.")
