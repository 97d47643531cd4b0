"""`P` and Ctrl+S: new numbered files that never replace an existing one.

The name is claimed with an exclusive create (`O_EXCL`) before the content is written (atomically,
through `atomic_io.atomic_write`), so two windows saving into one folder at once cannot pick the same
number. `P` writes the window's frame as `shading-lab-NNNN.png` with the shown scene in PNG text chunks;
Ctrl+S writes the scene as `NAME-edited-N.toml` next to the scene file.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Callable, Mapping

import numpy as np

from ..atomic_io import NAME_MAX, atomic_write
from ..errors import LabError

PREFIX = "shading-lab-"
SCENE_KEY = "shading-lab:scene"
"""The PNG text chunk holding the shown scene as TOML (`render` of that text gives the screenshot)."""


NUMBER_ROOM = 6
"""Bytes of a file name kept for the number: a prefix is shortened so that NAME-edited-999999.toml still fits."""


def fitting_prefix(prefix: str, suffix: str, keep: str = "") -> str:
    """`prefix`, shortened at a character boundary (before its ending `keep`, e.g. '-edited-') so that the prefix,
    a number and `suffix` fit in a file name (NAME_MAX bytes): a legal scene name always gets an edited copy."""
    room = NAME_MAX - NUMBER_ROOM - len(os.fsencode(suffix))
    if len(os.fsencode(prefix)) <= room:
        return prefix
    stem = prefix[:len(prefix) - len(keep)] if keep and prefix.endswith(keep) else prefix
    tail = prefix[len(stem):]
    cut = os.fsencode(stem)[:room - len(os.fsencode(tail))].decode("utf-8", "ignore")
    return cut + tail


def claim_numbered(folder: Path, prefix: str, suffix: str, width: int = 1) -> Path:
    """Create `folder/prefix + N + suffix`, N one more than the highest taken (zero-padded to `width`), exclusively.

    A folder that cannot be listed or written is a LabError naming it and the system's reason."""
    numbered = re.compile(rf"^{re.escape(prefix)}(\d+){re.escape(suffix)}$")
    try:
        taken = [int(m.group(1)) for p in folder.iterdir() if (m := numbered.match(p.name))]
        number = max(taken, default=0) + 1
        while True:
            path = folder / f"{prefix}{number:0{width}d}{suffix}"
            try:
                os.close(os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644))
            except FileExistsError:
                number += 1
                continue
            return path
    except OSError as exc:
        raise LabError(f"{folder}: a new file cannot be made there ({exc.strerror or exc}).") from None


def write_new(folder: Path, prefix: str, suffix: str, write: Callable, width: int = 1) -> Path:
    """Claim the next numbered name and write it atomically; the claim is removed if writing fails."""
    path = claim_numbered(folder, prefix, suffix, width)
    try:
        return atomic_write(path, write)
    except BaseException:
        path.unlink(missing_ok=True)
        raise


def save_screenshot(folder: Path, rgb8: np.ndarray, text: Mapping[str, str] | None = None) -> Path:
    """Write `rgb8` (H, W, 3, row 0 at the top) as the next shading-lab-NNNN.png in `folder`, with `text` chunks."""
    from PIL import Image
    from PIL.PngImagePlugin import PngInfo

    info = PngInfo()
    for key, value in (text or {}).items():
        info.add_itxt(key, value)
    image = Image.fromarray(np.ascontiguousarray(rgb8), "RGB")
    return write_new(folder, PREFIX, ".png", lambda fh: image.save(fh, format="PNG", pnginfo=info), width=4)


def save_scene_as(scene_path: Path, toml_text: str) -> Path:
    """Ctrl+S: the text as `NAME-edited-N.toml` beside the scene file."""
    return save_scene_in(scene_path.parent, scene_path, toml_text)


def save_scene_in(folder: Path, scene_path: Path, toml_text: str) -> Path:
    """The text as the next `NAME-edited-N.toml` in `folder` (NAME shortened where the whole name would not fit)."""
    return write_new(folder, fitting_prefix(f"{scene_path.stem}-edited-", ".toml", "-edited-"), ".toml",
                     lambda fh: fh.write(toml_text.encode("utf-8")))


def fallback_folders(first: Path) -> list[Path]:
    """Where a save goes when `first` cannot take it: `first`, the current folder, then $XDG_DATA_HOME/shading-lab
    (~/.local/share/shading-lab where it is not set); each once."""
    data = Path(os.environ.get("XDG_DATA_HOME") or Path.home() / ".local" / "share") / "shading-lab"
    out: list[Path] = []
    for folder in (first, Path.cwd(), data):
        if not any(_same(folder, f) for f in out):
            out.append(folder)
    return out


def _same(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return os.path.abspath(a) == os.path.abspath(b)
