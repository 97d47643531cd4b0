"""The real window driven under a private Xvfb: scenes written as text (so expected images never pass through the
window's code), the `shading-lab view` process with xdotool keys and mouse, Pillow screenshots compared with
headless renders within TOLERANCE, and the panel's rectangles (support/panel_rects.py). The fixtures that use
these (`xdisplay`, `launch`, `headless`) are in conftest.py."""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from shading_lab.scene import TERMS

PANEL_RECTS = Path(__file__).resolve().with_name("panel_rects.py")
TOLERANCE = 2
WAIT = 8.0

LIGHTS = (
    '[[lights]]\ntype = "directional"\ndirection = [-0.5, -0.6, -0.7]\ncolor = [0.9, 0.9, 0.85]\n',
    '[[lights]]\ntype = "point"\nposition = [2.0, 1.5, 2.0]\ncolor = [0.3, 0.5, 0.9]\n',
)


def scene_text(size=(160, 120), mode="phong", specular="phong", terms=TERMS, p=40.0, lights=LIGHTS,
               kd=(0.7, 0.45, 0.2), subdivisions=2, gamma=None, extra="") -> str:
    """A one-icosphere scene with two lights as TOML text, each setting a keyword."""
    terms_toml = "[" + ", ".join(f'"{t}"' for t in terms) + "]"
    return (
        f"[render]\nsize = [{size[0]}, {size[1]}]\nbackground = [0.1, 0.1, 0.12]\nmode = \"{mode}\"\n"
        f"specular = \"{specular}\"\nterms = {terms_toml}\n" + (f"gamma = {gamma}\n" if gamma else "")
        + "[camera]\nposition = [0.0, 0.5, 3.6]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 40.0\n"
        + "[ambient]\ncolor = [0.3, 0.3, 0.3]\n" + "".join(lights)
        + f"[[objects]]\nprimitive = \"icosphere\"\nsubdivisions = {subdivisions}\n"
        + f"[objects.material]\nka = [0.3, 0.2, 0.1]\nkd = [{kd[0]}, {kd[1]}, {kd[2]}]\nks = [0.6, 0.6, 0.6]\n"
        + f"shininess = {p}\n" + extra
    )


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def on_screen(draw_list, point, size) -> np.ndarray:
    """Where `draw_list`'s renderer projects the world `point`, in pixels (y down) of a `size` picture: the test's
    own projection, independent of the window's markers."""
    clip = draw_list.projection @ (draw_list.view @ np.array([*point, 1.0]))
    return np.array([(clip[0] / clip[3] + 1) / 2 * size[0], (1 - clip[1] / clip[3]) / 2 * size[1]])


def shading_lab_command() -> list[str]:
    """The installed `shading-lab` script beside this Python, or `python -m shading_lab.cli`."""
    script = Path(sys.executable).parent / "shading-lab"
    return [str(script)] if script.is_file() else [sys.executable, "-m", "shading_lab.cli"]


def require_window_tools() -> None:
    """Fail (not skip) with what to install when Xvfb, xdotool or Pillow's XCB grabber is missing."""
    missing = [f"{tool} (apt-get install {pkg})" for tool, pkg in (("Xvfb", "xvfb"), ("xdotool", "xdotool"))
               if shutil.which(tool) is None]
    from PIL import features

    if not features.check_feature("xcb"):
        missing.append("Pillow with XCB screen grabbing (pip install --force-reinstall Pillow; PyPI wheels have it)")
    if missing:
        pytest.fail("the window tests need " + ", ".join(missing) + "; ./lab installs them.", pytrace=False)


def largest_outside(shot: np.ndarray, expected: np.ndarray, rects: list) -> int:
    """The largest difference outside the rectangles (window units = pixels under Xvfb)."""
    mask = np.ones(shot.shape[:2], bool)
    for x0, y0, x1, y1 in rects:
        mask[int(y0):int(math.ceil(y1)) + 1, int(x0):int(math.ceil(x1)) + 1] = False
    assert mask.mean() > 0.3, "the rectangles cover most of the window"
    return int(np.abs(shot.astype(int) - expected)[mask].max())


class Rects:
    """The panel's rectangles as the window last wrote them (a window launched with `rects=`: support/panel_rects.py
    runs it), by name: "panel", "hud", "text input" while a field has the keyboard, and each control as its id
    path and label ("mode", "objects[0] p", "objects[0] p typed", "message" for the panel's refusal)."""

    def __init__(self, path: Path):
        self.path = path

    def get(self) -> dict:
        try:
            return json.loads(self.path.read_text())
        except (OSError, ValueError):
            return {}

    def centre(self, name: str, dx: float = 0.0) -> tuple[str, str]:
        x0, y0, x1, y1 = self.get()[name]
        return str(int(x0 + 8 + dx if dx else (x0 + x1) / 2)), str(int((y0 + y1) / 2))


class Window:
    """A running `shading-lab view` on the test's display, with keys, title and screenshots; with `rects`, the same
    view under support/panel_rects.py, which writes the panel's rectangles to `rects.path`."""

    def __init__(self, display: str, args: list[str], cwd: Path, artifacts: Path, env: dict | None = None,
                 panel: bool = False, rects: Rects | None = None):
        self.display, self.cwd, self.artifacts = display, cwd, artifacts
        self.env = {k: v for k, v in os.environ.items() if k != "WAYLAND_DISPLAY"} | {"DISPLAY": display} | (env or {})
        self.out, self.err = open(cwd / "view.out", "w+"), open(cwd / "view.err", "w+")
        command = shading_lab_command() if rects is None else [sys.executable, str(PANEL_RECTS), str(rects.path)]
        self.proc = subprocess.Popen(command + ["view", *args, *([] if panel else ["--no-panel"])], cwd=cwd,
                                     env=self.env, stdout=self.out, stderr=self.err)
        self.wid = self.wait_for(self._find, "the window to appear", timeout=30)
        self.wait_for(lambda: " fps" in self.title(), "the first frame (a title with fps)", timeout=30)

    def xdotool(self, *args: str) -> str:
        proc = subprocess.run(["xdotool", *args], env=self.env, capture_output=True, text=True, timeout=15)
        return proc.stdout if proc.returncode == 0 else ""

    def _find(self) -> str | None:
        if self.proc.poll() is not None:
            pytest.fail(f"view exited with {self.proc.returncode}:\n{self.stderr()}", pytrace=False)
        found = self.xdotool("search", "--pid", str(self.proc.pid), "--name", "shading-lab").split()
        return found[0] if found else None

    def wait_for(self, probe, what: str, timeout: float = WAIT):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            value = probe()
            if value:
                return value
            time.sleep(0.05)
        pytest.fail(f"timed out after {timeout:g} s waiting for {what}; title {self.title()!r}\n"
                    f"stderr:\n{self.stderr()}", pytrace=False)

    def title(self) -> str:
        return self.xdotool("getwindowname", self.wid).strip() if getattr(self, "wid", None) else ""

    def stdout(self) -> str:
        return (self.cwd / "view.out").read_text()

    def stderr(self) -> str:
        return (self.cwd / "view.err").read_text()

    def key(self, *keys: str) -> None:
        self.xdotool("windowfocus", self.wid, "key", *keys)

    def mouse(self, *args: str) -> None:
        self.xdotool("windowfocus", self.wid, *args)

    def shot(self) -> np.ndarray:
        from PIL import ImageGrab

        geo = dict(line.split("=") for line in self.xdotool("getwindowgeometry", "--shell", self.wid).split())
        x, y, w, h = (int(geo[k]) for k in ("X", "Y", "WIDTH", "HEIGHT"))
        return np.asarray(ImageGrab.grab(bbox=(x, y, x + w, y + h), xdisplay=self.display).convert("RGB"))

    def wait_image(self, expected: np.ndarray, what: str, timeout: float = WAIT, ignore: list = ()) -> float:
        """Poll screenshots until one matches `expected` within TOLERANCE, outside the `ignore` rectangles
        ((x0, y0, x1, y1) in window units = pixels under Xvfb: the panel, the HUD); the seconds it took."""
        start = time.monotonic()
        shot = self.shot()
        while time.monotonic() - start < timeout:
            if shot.shape == expected.shape and largest_outside(shot, expected, ignore) <= TOLERANCE:
                return time.monotonic() - start
            time.sleep(0.03)
            shot = self.shot()
        self.fail_image(shot, expected, what)

    def wait_change(self, base: np.ndarray, what: str, by: int = 0, settle: float = 0.3) -> np.ndarray:
        """Poll until the window differs from `base` by more than `by`, then let it settle; the screenshot."""
        def changed() -> bool:
            shot = self.shot()
            return shot.shape != base.shape or np.abs(shot.astype(int) - base).max() > by
        self.wait_for(changed, what)
        time.sleep(settle)
        return self.shot()

    def fail_image(self, shot: np.ndarray, expected: np.ndarray, what: str):
        from shading_lab.image import save_png

        self.artifacts.mkdir(parents=True, exist_ok=True)
        name = re.sub(r"\W+", "_", what)[:60]
        save_png(self.artifacts / f"{name}-window.png", shot)
        save_png(self.artifacts / f"{name}-expected.png", expected)
        detail = f"window {shot.shape}, expected {expected.shape}"
        if shot.shape == expected.shape:
            diff = np.abs(shot.astype(int) - expected)
            save_png(self.artifacts / f"{name}-diff.png", np.clip(diff * 16, 0, 255).astype(np.uint8))
            detail += f"; max diff {diff.max()}, {int((diff.max(axis=2) > TOLERANCE).sum())} pixels over {TOLERANCE}"
        pytest.fail(f"{what}: the window does not show the expected image ({detail}); images in {self.artifacts}\n"
                    f"title {self.title()!r}\nstderr:\n{self.stderr()}", pytrace=False)

    def quit(self, key: str = "Escape") -> int:
        self.key(key)
        try:
            return self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            pytest.fail(f"view did not exit after {key}", pytrace=False)

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        self.out.close()
        self.err.close()


def beside(headless, text: str, left: int, size: tuple[int, int], mode: str | None = None) -> np.ndarray:
    """What a window of `size` shows with a panel `left` pixels wide (window units are pixels under Xvfb): the
    scene's background under the panel and, right of it, the headless render at the free area's size."""
    import tomllib

    from shading_lab.image import to_8bit
    from shading_lab.scene import parse_scene

    scene = parse_scene(tomllib.loads(text), Path("beside.toml"))
    out = np.empty((size[1], size[0], 3), np.uint8)
    out[:] = to_8bit(np.array(scene.render.background, np.float32)[None, None], scene.render.gamma)
    out[:, left:] = headless(text, mode, size=(size[0] - left, size[1]))
    return out
