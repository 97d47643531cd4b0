"""OSMesa (Mesa's off-screen OpenGL) through ctypes, as an object moderngl can attach to.

moderngl has no OSMesa backend, but its public `moderngl.create_context(context=...)` takes any object with
glcontext's interface (`load_opengl_function`, `__enter__`, `__exit__`, `release`); `OSMesaLoader` is one.
OSMesa is optional: Mesa 25.1 removed it, so there `load_library` raises `OSMesaMissing` and the lab runs on EGL.

`crash_probe` creates one of these in a short-lived child before the lab's process does, because with some
Mesa settings (GALLIUM_DRIVER naming a driver OSMesa lacks) `OSMesaCreateContextAttribs` crashes the process.
"""

from __future__ import annotations

import ctypes
import os

LIBRARY_ENV = "SHADING_LAB_LIBOSMESA"
LIBRARY_NAMES = ("libOSMesa.so.8", "libOSMesa.so.6")

_FORMAT, _RGBA = 0x22, 0x1908
_DEPTH_BITS, _PROFILE, _CORE_PROFILE = 0x30, 0x33, 0x34
_MAJOR, _MINOR = 0x36, 0x37
_GL_UNSIGNED_BYTE = 0x1401
_DEPTH = 24
_VERSION = (3, 3)


class OSMesaError(Exception):
    """OSMesa is present but gave no usable context; the text says what failed."""


class OSMesaMissing(OSMesaError):
    """libOSMesa cannot be loaded (not installed, or a Mesa of 25.1 or later, which dropped it)."""


def load_library() -> ctypes.CDLL:
    """libOSMesa from `$SHADING_LAB_LIBOSMESA` when set (the tests simulate a missing one with it), else by soname."""
    names = [os.environ[LIBRARY_ENV]] if os.environ.get(LIBRARY_ENV) else list(LIBRARY_NAMES)
    problems = []
    for name in names:
        try:
            lib = ctypes.CDLL(name)
        except OSError as exc:
            problems.append(str(exc))
            continue
        try:
            lib.OSMesaCreateContextAttribs.restype = ctypes.c_void_p
            lib.OSMesaCreateContextAttribs.argtypes = [ctypes.POINTER(ctypes.c_int), ctypes.c_void_p]
            lib.OSMesaMakeCurrent.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_uint, ctypes.c_int,
                                              ctypes.c_int]
            lib.OSMesaGetProcAddress.restype = ctypes.c_void_p
            lib.OSMesaGetProcAddress.argtypes = [ctypes.c_char_p]
            lib.OSMesaDestroyContext.argtypes = [ctypes.c_void_p]
        except AttributeError as exc:
            raise OSMesaError(f"{name} is not a usable libOSMesa ({exc})") from None
        return lib
    raise OSMesaMissing(f"libOSMesa could not be loaded ({'; '.join(problems)})")


def unavailable() -> str | None:
    """Why OSMesa cannot be used on this machine (its library cannot be loaded), or None; starts no driver."""
    try:
        load_library()
    except OSMesaError as exc:
        return str(exc)
    return None


class OSMesaLoader:
    """An OpenGL 3.3 core OSMesa context rendering to a 1x1 buffer (the lab draws into its own framebuffers)."""

    def __init__(self) -> None:
        self.lib = load_library()
        attrs = (ctypes.c_int * 11)(_FORMAT, _RGBA, _DEPTH_BITS, _DEPTH, _PROFILE, _CORE_PROFILE,
                                    _MAJOR, _VERSION[0], _MINOR, _VERSION[1], 0)
        self.handle = self.lib.OSMesaCreateContextAttribs(attrs, None)
        if not self.handle:
            raise OSMesaError("OSMesaCreateContextAttribs returned no OpenGL 3.3 core context")
        self.buffer = (ctypes.c_ubyte * 4)()
        if not self._make_current():
            self.release()
            raise OSMesaError("OSMesaMakeCurrent failed")

    def _make_current(self) -> bool:
        return bool(self.lib.OSMesaMakeCurrent(self.handle, self.buffer, _GL_UNSIGNED_BYTE, 1, 1))

    def load_opengl_function(self, name: str) -> int:
        return self.lib.OSMesaGetProcAddress(name.encode()) or 0

    def __enter__(self) -> None:
        self._make_current()

    def __exit__(self, *args: object) -> None:
        pass

    def release(self) -> None:
        if self.handle:
            self.lib.OSMesaDestroyContext(self.handle)
            self.handle = None

