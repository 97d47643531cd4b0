"""Arguments shared by several commands: the scene and its `--set` overrides, the variant, the backend."""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import TYPE_CHECKING, Callable

from .. import modes
from ..errors import LabError, SceneError
from ..scene import MAX_SIZE, parse_modes
from ..scene.edit import brief, parse_set

if TYPE_CHECKING:
    from ..scene import Scene

SHADER_DIR_ENV = "SHADING_LAB_SHADER_DIR"
SET_HELP = ("change one value of the scene, e.g. --set objects[0].material.shininess=10, --set render.mode=gouraud, "
            "--set 'lights[0].color=[1, 0.2, 0.2]'; repeatable. VALUE is a TOML value; a word that is not TOML "
            "(gouraud, meshes/bunny.obj) is read as a string. Checked like the scene file (docs/scenes.md)")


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


def add_set(p: argparse.ArgumentParser) -> None:
    p.add_argument("--set", action="append", default=[], metavar="PATH=VALUE", help=SET_HELP)


def apply_sets(scene: "Scene", arguments: list[str]) -> "Scene":
    """The scene with each `--set PATH=VALUE` applied by `Scene.with_values`, validated like the file."""
    if not arguments:
        return scene
    values, origins = {}, {}
    for argument in arguments:
        path, value = parse_set(argument)
        values[path], origins[path] = value, f"--set {brief(argument)}"
    return scene.with_values(values, origins)


def scene_of(args: argparse.Namespace) -> "Scene":
    """The command's scene file, loaded and with its `--set` values applied."""
    from ..scene import load_scene

    return apply_sets(load_scene(args.scene), args.set)


def scene_loader(args: argparse.Namespace) -> "Callable[[Path], Scene]":
    """What the window loads (and reloads) its scene file with: load_scene, then the `--set` values."""
    from ..scene import load_scene

    return lambda path: apply_sets(load_scene(path), args.set)


class _ModeChoices(tuple):
    """The registered modes as argparse choices (for help and introspection); a parsed list of them is one too."""

    def __contains__(self, value: object) -> bool:
        values = value if isinstance(value, list) else [value]
        return all(tuple.__contains__(self, v) for v in values)


def _mode_list(text: str) -> list[str]:
    """The modes as written ('all' kept, for the command to expand); each checked against the registry."""
    try:
        parse_modes(text, every=modes.names(), known=modes.names())
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return [m.strip() for m in text.split(",")]


def _one_mode(text: str) -> str:
    if text.strip() == "all":
        raise argparse.ArgumentTypeError("the window shows one mode at a time; press C for the four side by side")
    return _mode_list(text)[0]


def add_variant(p: argparse.ArgumentParser, allow_all: bool = True, default: str = "the scene's [render] mode",
                several: str = "render draws them side by side in that order, compare checks each in turn") -> None:
    """--mode, --specular, --size and --set; with allow_all=False --mode is one mode (a list: its first)."""
    if allow_all:
        p.add_argument("--mode", type=_mode_list, metavar="MODE[,MODE...]|all",
                       choices=_ModeChoices((*modes.names(), "all")),
                       help=f"surface rendering mode, one of {', '.join(modes.names())} (default: {default}); "
                            f"several, comma-separated (gouraud,phong), or 'all' for every mode: {several}")
    else:
        p.add_argument("--mode", type=_one_mode, metavar="MODE", choices=_ModeChoices(modes.names()),
                       help=f"the mode to start in, one of {', '.join(modes.names())} (default: the scene's [render] "
                            "mode); of a comma-separated list, the first")
    p.add_argument("--specular", choices=("phong", "blinn"),
                   help="specular term: reflection vector e.r (phong) or half vector n.h (blinn)")
    p.add_argument("--size", type=parse_size, metavar="WxH", help="image size, overriding [render] size")
    add_set(p)


def modes_of(args: argparse.Namespace, scene: "Scene", every: tuple[str, ...] | None = None) -> list[str]:
    """The modes --mode asked for ('all': `every`, by default every registered mode), else the scene's own."""
    return parse_modes(args.mode, every=every or modes.names(), known=modes.names()) if args.mode \
        else [scene.render.mode]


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
    from ..atomic_io import output_target, refuse_inputs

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
