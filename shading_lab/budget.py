"""The memory a command will need, estimated from its image size before anything is allocated, and the limit.

A command's memory grows with its pixels: the driver's framebuffer, the read-backs, the panels it joins, the
NumPy reference's and the exact surfaces' float64 arrays. Each kind of work has a `Rate` in bytes per pixel,
`base` once and `each` per panel (a mode, a grid cell, an animation frame's panel); the rates are the peak
resident memory measured with Mesa llvmpipe (`shading-lab` commands at 1024² and 2048² minus the same command
at 8×8, an object filling the image for the reference), plus about 25 %, so an estimate is an upper bound of
what the command then uses (tests/test_hostile_limits.py measures it). A request beyond `memory_limit()` is
refused with a `BudgetError` saying the estimate, the limit and the largest size that fits, so no command
ends in `MemoryError` or in the kernel's out-of-memory killer.

The limit is `MEMORY_SHARE` of the memory available when the command starts (the smallest of the system's
`MemAvailable`, the cgroup's room and the address-space limit's room), or `$SHADING_LAB_MEMORY_LIMIT`
(bytes, or with a K, M, G or T suffix) where a user wants another.
"""

from __future__ import annotations

import math
import os
import resource
from dataclasses import dataclass
from pathlib import Path

from .errors import BudgetError

MEMORY_SHARE = 0.8
"""The share of the memory available at the start that a command may plan to use; the rest is the margin for
everything that does not grow with the image (Python, the driver, the meshes) and for the rest of the system."""
MEMORY_LIMIT_ENV = "SHADING_LAB_MEMORY_LIMIT"
_UNITS = {"": 1, "K": 2**10, "M": 2**20, "G": 2**30, "T": 2**40}


@dataclass(frozen=True, eq=False)
class Rate:
    """Bytes per pixel of the image size: `base` once, `each` per panel; `parts` names what they hold. Rates (this
    module's constants) and needs compare by identity (`eq=False`)."""

    base: float
    each: float
    parts: str


PNG = Rate(4, 20, "the framebuffer, an RGBA read-back per panel, the joined panels and the PNG encoder's copy")
PNG_FLOAT = Rate(24, 28, "a float32 framebuffer, a float32 read-back and its 8-bit conversion per panel, the "
                         "joined panels and the PNG encoder's copy")
NPY = Rate(5, 40, "a float32 framebuffer, a float32 RGBA read-back per panel and the panels joined")
REFERENCE = Rate(520, 40, "the GPU image and the float64 reference rasterizer's or exact surfaces' per-pixel "
                          "arrays, and the difference images per mode")
ANIMATION = Rate(8, 20, "the framebuffer and every frame's panels, held until the file is written, with the "
                        "encoder's copies")
PROFILE_PLOT = Rate(105, 28, "a float32 render per mode, their 8-bit copies, and matplotlib's resampled RGBA images "
                              "while it draws and encodes the plot")
"""`profile -o x.png`: measured (1, 3 and 4 modes at 1024² and 2048²: 83 bytes per pixel once and 22 per mode, the
peak while matplotlib draws one image), plus 25 %; `-o x.csv` draws no plot and needs `NPY`."""
BENCH = Rate(10, 60, "a float32 framebuffer and read-back per program, and the bare moderngl baseline's")
WINDOW = Rate(140, 0, "the window's framebuffer and depth, the X server's and the client's copies, the error "
                      "view's float32 images, heatmap, figures and depth buffers, the gamma pass's float32 target, the "
                      "panel's layer and a screenshot's read-back")
"""`view`: counted from what the window allocates per pixel (about 110 bytes) plus 25 %, not measured like the
rates above; the error view against the float64 reference checks `REFERENCE` when it starts."""


@dataclass(frozen=True, eq=False)
class Need:
    """What one command will allocate for its images: `rate` for `panels` panels of `size` pixels."""

    what: str
    size: tuple[int, int]
    rate: Rate
    panels: int = 1

    @property
    def per_pixel(self) -> float:
        return self.rate.base + self.rate.each * self.panels

    @property
    def bytes(self) -> int:
        return math.ceil(self.per_pixel * self.size[0] * self.size[1])

    def largest_size(self, limit: int) -> tuple[int, int] | None:
        """The largest size of this aspect ratio whose need fits in `limit` bytes (None: not even 1×1)."""
        w, h = self.size
        scale = math.sqrt(limit / self.per_pixel / (w * h))
        fit = (max(1, math.floor(w * scale)), max(1, math.floor(h * scale)))
        while fit != (1, 1) and self.per_pixel * fit[0] * fit[1] > limit:
            fit = (max(1, fit[0] - 1), max(1, fit[1] - 1))
        return fit if self.per_pixel * fit[0] * fit[1] <= limit else None


def _meminfo_available() -> int | None:
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def _cgroup_room() -> int | None:
    """memory.max − memory.current of this process's cgroup (v2), or None where there is no such limit."""
    try:
        entry = Path("/proc/self/cgroup").read_text().splitlines()[0]
        folder = Path("/sys/fs/cgroup") / entry.split("::", 1)[1].lstrip("/")
        limit = (folder / "memory.max").read_text().strip()
        if limit == "max":
            return None
        return int(limit) - int((folder / "memory.current").read_text())
    except (OSError, ValueError, IndexError):
        return None


def _address_space_room() -> int | None:
    """RLIMIT_AS (ulimit -v) minus this process's address space, or None where it is unlimited."""
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft == resource.RLIM_INFINITY:
        return None
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmSize:"):
                return soft - int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return soft


def available_memory() -> int:
    """The bytes this process could still allocate now: the smallest of what the system, the cgroup and the
    address-space limit leave (the system's free pages where /proc/meminfo is missing)."""
    rooms = [r for r in (_meminfo_available(), _cgroup_room(), _address_space_room()) if r is not None]
    if not rooms:
        rooms = [os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")]
    return max(0, min(rooms))


def parse_bytes(text: str) -> int:
    """'2G' -> 2147483648; a number of bytes with an optional K, M, G or T (powers of 1024)."""
    cleaned = text.strip().upper().removesuffix("IB").removesuffix("B")
    unit = cleaned[-1:] if cleaned[-1:] in _UNITS and cleaned[-1:] else ""
    try:
        value = float(cleaned[:-1] if unit else cleaned)
    except ValueError:
        value = math.nan
    if not math.isfinite(value) or value <= 0:
        raise BudgetError(f"${MEMORY_LIMIT_ENV}={text!r}: a number of bytes above 0, optionally with K, M, G or T "
                          "(e.g. 4G), was expected.")
    return int(value * _UNITS[unit])


def memory_limit() -> tuple[int, str]:
    """The bytes a command may plan to use and where that number comes from (for the message)."""
    given = os.environ.get(MEMORY_LIMIT_ENV)
    if given:
        return parse_bytes(given), f"${MEMORY_LIMIT_ENV}={given}"
    available = available_memory()
    return int(MEMORY_SHARE * available), (f"{MEMORY_SHARE:.0%} of the {_gib(available)} available now; "
                                           f"${MEMORY_LIMIT_ENV} sets another limit")


def _gib(n: float) -> str:
    return f"{n / 2**30:.1f} GiB" if n >= 2**30 else f"{n / 2**20:.0f} MiB"


def check(need: Need) -> None:
    """Refuse, before anything is allocated, a command whose images would need more than `memory_limit()`."""
    limit, source = memory_limit()
    if need.bytes <= limit:
        return
    w, h = need.size
    fit = need.largest_size(limit)
    advice = (f"the largest size of this shape that fits is {fit[0]}x{fit[1]}, so a smaller --size (or [render] "
              "size) was expected" if fit is not None else "not even 1x1 fits, so fewer panels were expected")
    panels = f" ({need.panels} panels)" if need.panels > 1 else ""
    raise BudgetError(f"{need.what}{panels} at {w}x{h} would need about {_gib(need.bytes)} of memory ({need.rate.parts}: "
                      f"{need.per_pixel:g} bytes per pixel); the limit is {_gib(limit)} ({source}); {advice}. "
                      "Nothing was drawn.")


def profile_need(size: tuple[int, int], modes: int, plot: bool) -> Need:
    """`profile`: one float32 image per mode, and matplotlib's copies when it draws the plot (`PROFILE_PLOT`)."""
    return Need("profile", size, PROFILE_PLOT if plot else NPY, modes)


def image_need(what: str, size: tuple[int, int], panels: int, npy: bool, float_target: bool = False) -> Need:
    """`render` and `grid`: `panels` images of `size`, to NPY (float32) or PNG (8-bit; `float_target`: a gamma)."""
    return Need(what, size, NPY if npy else PNG_FLOAT if float_target else PNG, panels)
