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

from ..atomic_io import atomic_write

PREFIX = "shading-lab-"
SCENE_KEY = "shading-lab:scene"
"""The PNG text chunk holding the shown scene as TOML (`render` of that text gives the screenshot)."""


def claim_numbered(folder: Path, prefix: str, suffix: str, width: int = 1) -> Path:
    """Create `folder/prefix + N + suffix`, N one more than the highest taken (zero-padded to `width`), exclusively."""
    numbered = re.compile(rf"^{re.escape(prefix)}(\d+){re.escape(suffix)}$")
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
    return write_new(scene_path.parent, f"{scene_path.stem}-edited-", ".toml",
                     lambda fh: fh.write(toml_text.encode("utf-8")))
