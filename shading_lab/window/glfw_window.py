"""Opening the glfw window: an OpenGL 3.3 core context with the pixel format `render`'s comparison needs, and the
one-paragraph message when there is no display."""

from __future__ import annotations

import sys

from ..errors import ContextError

try:
    import glfw
except ImportError as exc:  # the Python package is a dependency, but its shared library may be missing
    raise ContextError(f"the glfw library could not be loaded ({exc}); install it with 'pip install glfw'. "
                       "To render without a window use 'shading-lab render SCENE -o out.png'.") from None

NO_DISPLAY_HINT = ("To render without a window use 'shading-lab render SCENE -o out.png' "
                   "(headless, EGL or OSMesa), or run the window under a virtual display such as "
                   "'xvfb-run shading-lab view SCENE'.")


def say(text: str, err: bool = False) -> None:
    """The window's messages (it is a command, not library code: reloads, saves and errors are printed)."""
    print(text, file=sys.stderr if err else sys.stdout, flush=True)


def open_window(size: tuple[int, int], title: str, visible: bool = True):
    """A glfw window with a current OpenGL 3.3 core context: no MSAA, no sRGB, 8-bit RGB, 24-bit depth."""
    messages: list[str] = []
    glfw.set_error_callback(lambda code, text: messages.append(
        text.decode(errors="replace") if isinstance(text, bytes) else str(text)))
    if not glfw.init():
        detail = "; ".join(messages) or "no display could be opened"
        raise ContextError(f"shading-lab view needs a display, but the window system could not be started "
                           f"({detail}). {NO_DISPLAY_HINT}")
    hints = {
        glfw.CONTEXT_VERSION_MAJOR: 3, glfw.CONTEXT_VERSION_MINOR: 3,
        glfw.OPENGL_PROFILE: glfw.OPENGL_CORE_PROFILE, glfw.OPENGL_FORWARD_COMPAT: True,
        glfw.SAMPLES: 0, glfw.SRGB_CAPABLE: False, glfw.DOUBLEBUFFER: True,
        glfw.RED_BITS: 8, glfw.GREEN_BITS: 8, glfw.BLUE_BITS: 8, glfw.DEPTH_BITS: 24,
        glfw.VISIBLE: visible,
    }
    for hint, value in hints.items():
        glfw.window_hint(hint, value)
    window = glfw.create_window(size[0], size[1], title, None, None)
    if not window:
        detail = "; ".join(messages) or "unknown reason"
        glfw.terminate()
        raise ContextError(f"no OpenGL 3.3 core window could be opened ({detail}). {NO_DISPLAY_HINT}")
    glfw.make_context_current(window)
    return window


KEPT_FRAMES = 3
"""A frame may leave the panel as it was once this many frames in a row ended with the same panel on the screen:
a window system that rotates two or three buffers has then drawn it into each of them."""


def keeps_back_buffer(renderer: str) -> bool:
    """Whether a swap leaves the back buffer's pixels as they were. Mesa's software rasterizers on X11 (llvmpipe,
    softpipe; drisw) present by copying the back buffer into the window and keep it, so a frame may leave what
    did not change (the panel), where copying it again costs llvmpipe 2-4 ms a frame. Elsewhere a swap may exchange
    or discard buffers, and every frame draws everything (on a GPU the copy costs microseconds). The window checks
    the claim on the first frame that relies on it (`View.draw`)."""
    software = any(name in renderer.lower() for name in ("llvmpipe", "softpipe"))
    platform = getattr(glfw, "get_platform", None)  # GLFW 3.4; with 3.3 the window system is not known
    return software and platform is not None and platform() == glfw.PLATFORM_X11

