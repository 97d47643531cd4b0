"""Arguments shared by several commands."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from .. import modes
from ..errors import LabError
from ..scene import MAX_SIZE

SHADER_DIR_ENV = "SHADING_LAB_SHADER_DIR"


def parse_size(text: str) -> tuple[int, int]:
    """'640x480' -> (640, 480), within the GL limits the scene loader also enforces."""
    try:
        w, h = (int(p) for p in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size {text!r} is not of the form WxH, e.g. 640x480") from None
    if not (1 <= w <= MAX_SIZE and 1 <= h <= MAX_SIZE):
        raise argparse.ArgumentTypeError(f"size {text!r}: width and height must lie in 1..{MAX_SIZE}")
    return (w, h)


def add_scene(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", type=Path, help="scene file (TOML); see docs/scenes.md")


def add_variant(p: argparse.ArgumentParser, allow_all: bool = True) -> None:
    p.add_argument("--mode", choices=modes.names() + (("all",) if allow_all else ()),
                   help="surface rendering mode (default: the scene's [render] mode)"
                        + ("; 'all' renders every mode side by side" if allow_all else ""))
    p.add_argument("--specular", choices=("phong", "blinn"),
                   help="specular term: reflection vector e.r (phong) or half vector n.h (blinn)")
    p.add_argument("--size", type=parse_size, metavar="WxH", help="image size, overriding [render] size")


def add_backend(p: argparse.ArgumentParser) -> None:
    p.add_argument("--backend", choices=("auto", "egl", "osmesa"), default="auto",
                   help="headless OpenGL backend (default auto: EGL, falling back to OSMesa)")


def mode_label(mode: str) -> str:
    return modes.mode(mode).label


def scene_inputs(scene, shader_dir: Path | None = None) -> list[Path]:
    """Every file a command reads for this scene: the scene, its mesh files and the shader files."""
    from ..paths import SHADER_DIR

    files = [scene.path] if scene.path is not None else []
    files += [obj.mesh for obj in scene.objects if obj.mesh is not None]
    folder = shader_dir or SHADER_DIR
    files += sorted(p for p in folder.iterdir() if p.is_file()) if folder.is_dir() else []
    return files


def check_output(out: Path, scene, shader_dir: Path | None = None) -> None:
    """Refuse, before anything is drawn, an output that is a special file or one of the command's inputs."""
    from ..image import output_target, refuse_inputs

    output_target(out)
    refuse_inputs(out, scene_inputs(scene, shader_dir))


def add_shaders(p: argparse.ArgumentParser) -> None:
    p.add_argument("--shaders", type=Path, metavar="DIR",
                   help=f"use the GLSL in DIR (an edited copy of shaders/) instead of the shipped shaders "
                        f"(default: ${SHADER_DIR_ENV} if set, else the package's shaders/)")


def shader_dir(args: argparse.Namespace) -> Path:
    """--shaders, else $SHADING_LAB_SHADER_DIR, else the shipped shaders; it must hold every mode's files.

    Compiler messages then name the files of this folder (DIR/lighting.glsl:99), as the window does."""
    from ..paths import SHADER_DIR

    given = getattr(args, "shaders", None)
    chosen = given or (Path(os.environ[SHADER_DIR_ENV]) if os.environ.get(SHADER_DIR_ENV) else SHADER_DIR)
    source = "--shaders" if given else (f"${SHADER_DIR_ENV}" if chosen != SHADER_DIR else "the shipped shaders")
    expected = (f"a shader folder holding the files of shaders/ (copy it with 'cp -r {SHADER_DIR} DIR') "
                f"was expected ({source}).")
    if not chosen.is_dir():
        raise LabError(f"{chosen}: is not a folder; {expected}")
    missing = sorted(f for f in modes.stage_files() if not (chosen / f).is_file())
    if missing:
        raise LabError(f"{chosen}: lacks {', '.join(missing)}; {expected}")
    return chosen.resolve()
