"""Turntables: the camera orbits its target about `up`, one frame per step, all drawn by one `Renderer`.

Frame k is exactly what `render` draws with the camera position turned by k·degrees/frames about the axis
through the target along `up` (right-hand rule: positive degrees move the camera counter-clockwise seen
from above). Frames are kept in memory and the file is written atomically at the end, so an interrupted
run leaves no file. Animated PNG and lossless WebP keep every colour; GIF has 256 per frame; MP4 needs
the `video` extra (imageio with imageio-ffmpeg) and is lossy.
"""

from __future__ import annotations

import math
import shutil
import tempfile
import warnings
from dataclasses import replace
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import pyrr

from .. import budget
from ..atomic_io import atomic_write
from ..draw_list import prepare
from ..errors import LabError
from ..paths import SHADER_DIR
from ..scene import Scene
from .labels import mode_sheet, variant_note

FORMATS = (".png", ".webp", ".gif", ".mp4")
GIF_WARNING = ("a GIF has 256 colours per frame, so the smooth gradients that tell Gouraud from Phong come out "
               "banded; .png (animated PNG) or .webp (lossless WebP) keeps every colour.")
VIDEO_MISSING = ("writing .mp4 needs imageio with its ffmpeg plugin, the 'video' extra: "
                 "pip install 'shading-lab[video]'. An animated PNG (.png) or a lossless WebP (.webp) needs nothing "
                 "more and keeps the exact colours.")
MP4_CRF = "12"
"""libx264's constant rate factor: visually lossless; 0 would be lossless but few players accept it."""


class Steps(Protocol):
    def step(self, what: str = "") -> None: ...


def orbit(scene: Scene, degrees: float) -> Scene:
    """The scene with its camera position turned by `degrees` about the line through the target along `up`."""
    cam = scene.camera
    axis = np.array(cam.up, np.float64)
    axis /= np.linalg.norm(axis)
    target = np.array(cam.target, np.float64)
    offset = np.array(cam.position, np.float64) - target
    turned = offset @ pyrr.matrix33.create_from_axis_rotation(axis, math.radians(degrees), dtype=np.float64)
    return replace(scene, camera=replace(cam, position=tuple(float(c) for c in target + turned)))


def check_format(path: Path) -> None:
    """A LabError for an unknown extension or a missing video extra, before anything is drawn; a warning for GIF."""
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise LabError(f"{path}: the output file must end in .png (animated PNG), .webp (lossless WebP), .gif or "
                       ".mp4 (the 'video' extra).")
    if suffix == ".gif":
        warnings.warn(GIF_WARNING, UserWarning, stacklevel=2)
    if suffix == ".mp4":
        try:
            import imageio  # noqa: F401
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise LabError(VIDEO_MISSING) from None


WEBP_MAX_TOTAL_MS = 2**31 - 1
"""libwebp counts the frames' start times in int milliseconds: the whole animation must fit."""


def check_timing(path: Path, frames: int, fps: float) -> None:
    """A LabError, before anything is drawn, for a frame duration the format cannot store (a GIF frame lasts at most
    655.35 s: 16 bits of 1/100 s): two 1x1 frames are encoded with the real duration as a trial."""
    import io

    from PIL import Image

    suffix = path.suffix.lower()
    if suffix == ".mp4":
        return
    duration = 1000.0 / fps
    fmt = {".png": "PNG", ".webp": "WEBP", ".gif": "GIF"}[suffix]
    pixels = [Image.new("RGB", (1, 1), (k, 0, 0)) for k in (0, 255)]
    try:
        pixels[0].save(io.BytesIO(), format=fmt, save_all=True, append_images=pixels[1:], duration=duration, loop=0)
        fits = suffix != ".webp" or frames * duration <= WEBP_MAX_TOTAL_MS
    except (OverflowError, ValueError, RuntimeError, OSError):
        fits = False
    if not fits:
        why = "a GIF frame lasts at most 655.35 s" if suffix == ".gif" else "its encoder refuses it"
        raise LabError(f"{path}: --fps {fps:g} makes each frame last {duration / 1000:g} s, which a {suffix} file "
                       f"cannot store ({why}); a higher --fps was expected. Nothing was drawn.")


def check_memory(frames: int, panel_size: tuple[int, int], panels: int) -> None:
    """All frames are held in memory until the file is written: refuse, before drawing, what would not fit."""
    budget.check(budget.Need(f"turntable of {frames} frames", panel_size, budget.ANIMATION, frames * panels))


def frame_angles(frames: int, degrees: float) -> list[float]:
    """k·degrees/frames for k = 0 .. frames−1 (a full turn does not repeat its first frame)."""
    return [k * degrees / frames for k in range(frames)]


def render_turntable(scene: Scene, modes: list[str], frames: int, degrees: float = 360.0,
                     specular: str | None = None, size: tuple[int, int] | None = None, backend: str = "auto",
                     progress: Steps | None = None, labels: list[str] | None = None,
                     shader_dir: Path = SHADER_DIR) -> list[np.ndarray]:
    """uint8 (H, W, 3) frames as `render` writes them to PNG; several modes side by side, labelled (`labels`,
    default the mode names)."""
    from ..gpu.renderer import Renderer, eight_bit_target
    from ..nonfinite import warn_drawn

    check_memory(frames, size or scene.render.size, len(modes))
    gamma = scene.render.gamma
    out = []
    with Renderer(backend=backend, target=eight_bit_target(gamma, shader_dir), shader_dir=shader_dir) as renderer:
        for k, angle in enumerate(frame_angles(frames, degrees)):
            turned = orbit(scene, angle)
            panels = []
            for mode in modes:
                renderer.draw(prepare(turned, mode=mode, specular=specular, size=size))
                panels.append(np.ascontiguousarray(renderer.read_rgb8(gamma)))
            out.append(panels[0] if len(panels) == 1 else mode_sheet(panels, labels or modes, variant_note(scene, specular)))
            if progress is not None:
                progress.step(f"frame {k + 1} at {angle:g}°")
        warn_drawn(renderer.nonfinite_pixels, f"the {frames} frames")
    return out


def _pillow_frames(frames: list[np.ndarray]) -> list[Any]:
    from PIL import Image

    return [Image.fromarray(f, "RGB") for f in frames]


def save_animation(path: str | Path, frames: list[np.ndarray], fps: float) -> Path:
    """Write the frames by the path's extension, atomically (nothing at `path` until the file is complete).

    `check_format` tells what is wrong with a path (and warns about GIF) before any frame is drawn."""
    path = Path(path)
    suffix = path.suffix.lower()
    duration = 1000.0 / fps
    if suffix == ".mp4":
        return atomic_write(path, lambda fh: _write_mp4(fh, frames, fps))
    images = _pillow_frames(frames)
    options: dict[str, Any] = {"save_all": True, "append_images": images[1:], "duration": duration, "loop": 0}
    if suffix == ".webp":
        options.update(lossless=True, quality=100, method=4, exact=True)
    fmt = {".png": "PNG", ".webp": "WEBP", ".gif": "GIF"}[suffix]
    return atomic_write(path, lambda fh: images[0].save(fh, format=fmt, **options))


def _even(frame: np.ndarray) -> np.ndarray:
    """H.264 in yuv420p needs even sides: repeat the last row or column where one is odd."""
    h, w = frame.shape[:2]
    return np.pad(frame, ((0, h % 2), (0, w % 2), (0, 0)), mode="edge")


def _write_mp4(fh: Any, frames: list[np.ndarray], fps: float) -> None:
    import imageio.v2 as imageio

    with tempfile.TemporaryDirectory(prefix="shading-lab-") as folder:
        video = Path(folder) / "turntable.mp4"
        writer = imageio.get_writer(video, format="FFMPEG", mode="I", fps=fps, codec="libx264", quality=None,
                                    pixelformat="yuv420p", macro_block_size=2, ffmpeg_params=["-crf", MP4_CRF])
        try:
            for frame in frames:
                writer.append_data(_even(frame))
        finally:
            writer.close()
        with open(video, "rb") as src:
            shutil.copyfileobj(src, fh)
