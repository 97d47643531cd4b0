"""The lecture gallery: every figure named in the comment at the top of a `scenes/lecture/*.toml` file.

A lecture scene's opening comment says which slide it reproduces and how it is drawn:

    # Slide: Specular Shading — size of the highlight for different values of p
    # Free text: what the figure shows and what to look for.
    # Figure: shading-lab grid scenes/lecture/highlight_p.toml --vary ... --size 160x120 -o docs/gallery/NAME.png

The `# Figure:` lines (one or more) are the commands, exactly as a user types them in the repository's root;
`shading-lab gallery OUTDIR` runs each of them with the output moved to OUTDIR/NAME.png. That comment is the one
source of each figure: docs/figures.md shows the same commands under the pictures (`markdown`, tested).
"""

from __future__ import annotations

import re
import shlex
from dataclasses import dataclass
from pathlib import Path

from ..errors import LabError
from ..paths import SCENE_DIR

LECTURE_DIR = SCENE_DIR / "lecture"
GALLERY_FOLDER = "docs/gallery"
"""Where the figures' commands write (relative to the repository's root) and where the gallery is committed."""
PROGRAM = "shading-lab"
SCENES_PREFIX = "scenes/"
_SLIDE = re.compile(r"#\s*Slide:\s*(?P<text>\S.*)")
_FIGURE = re.compile(r"#\s*Figure:\s*(?P<command>\S.*)")
_NAME = re.compile(r"[a-z0-9][a-z0-9-]*")
LINE_OPTIONS = {"--row": 1, "--column": 0}
"""The profile's line options and the index of the size (W, H) they count along."""


@dataclass(frozen=True)
class Figure:
    """One figure: the command that draws it, as its scene's comment writes it."""

    name: str
    """The output's stem: the command writes docs/gallery/NAME.png."""
    scene: Path
    """The lecture scene whose comment names it."""
    slide: str
    command: str
    """The command line as written (starting `shading-lab`)."""
    argv: tuple[str, ...]
    """The command's arguments after `shading-lab`."""


@dataclass(frozen=True)
class LectureScene:
    """A lecture scene's comment: the slide, what it shows, and its figures."""

    path: Path
    slide: str
    text: str
    figures: tuple[Figure, ...]


def _opening_comment(path: Path) -> list[str]:
    lines = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        lines.append(line)
    return lines


def _figure(path: Path, line_no: int, slide: str, command: str) -> Figure:
    where = f"{path}, line {line_no}"
    try:
        argv = shlex.split(command)
    except ValueError as exc:
        raise LabError(f"{where}: the figure's command cannot be split into words ({exc}).") from None
    if len(argv) < 2 or argv[0] != PROGRAM:
        raise LabError(f"{where}: a figure's command must start with '{PROGRAM} COMMAND', not {command!r}.")
    outputs = [argv[i + 1] for i, a in enumerate(argv[:-1]) if a in ("-o", "--output")]
    out = Path(outputs[0]) if len(outputs) == 1 else None
    if out is None or out.parent.as_posix() != GALLERY_FOLDER or out.suffix != ".png" or not _NAME.fullmatch(out.stem):
        raise LabError(f"{where}: a figure's command must write one '-o {GALLERY_FOLDER}/NAME.png' (NAME in lower case "
                       f"letters, digits and '-'), but it has {outputs or 'no -o'}.")
    return Figure(out.stem, path, slide, command, tuple(argv[1:]))


def read_lecture_scene(path: str | Path) -> LectureScene:
    """The slide, text and figures of one lecture scene's opening comment; a LabError when one is missing."""
    path = Path(path)
    slide, text, figures = None, [], []
    for i, line in enumerate(_opening_comment(path), start=1):
        if m := _SLIDE.fullmatch(line):
            slide = m["text"].strip()
        elif m := _FIGURE.fullmatch(line):
            if slide is None:
                raise LabError(f"{path}, line {i}: a '# Figure:' line before the '# Slide:' line; the comment must "
                               "name the slide first.")
            figures.append(_figure(path, i, slide, m["command"].strip()))
        else:
            text.append(line.lstrip("#").strip())
    if slide is None or not figures:
        raise LabError(f"{path}: the opening comment must name the slide ('# Slide: ...') and at least one command "
                       f"('# Figure: {PROGRAM} ... -o {GALLERY_FOLDER}/NAME.png'); it has "
                       f"{'no slide' if slide is None else 'no figure'}.")
    return LectureScene(path, slide, " ".join(t for t in text if t), tuple(figures))


def lecture_scenes(folder: Path = LECTURE_DIR) -> list[LectureScene]:
    """Every lecture scene in file-name order; two figures of one name are a LabError."""
    scenes = [read_lecture_scene(p) for p in sorted(folder.glob("*.toml"))]
    seen: dict[str, Path] = {}
    for f in (f for s in scenes for f in s.figures):
        if f.name in seen:
            raise LabError(f"{f.scene}: the figure {f.name!r} is also made by {seen[f.name]}; one name per figure.")
        seen[f.name] = f.scene
    return scenes


def figures(folder: Path = LECTURE_DIR) -> list[Figure]:
    return [f for s in lecture_scenes(folder) for f in s.figures]


def _size_of(argv: list[str]) -> tuple[int, int] | None:
    """The command's own --size, or None (also when it is malformed: the command's parser then says so)."""
    try:
        w, h = argv[argv.index("--size") + 1].lower().split("x")
        return int(w), int(h)
    except (ValueError, IndexError):
        return None


def arguments(figure: Figure, out_dir: Path, size: tuple[int, int] | None = None,
              scene_dir: Path = SCENE_DIR) -> list[str]:
    """The figure's arguments with its scene files found in `scene_dir`, its output at OUT_DIR/NAME.png and, given
    `size`, every `--size` replaced by it (a profile's --row or --column scaled to the new size, so that the line
    crosses the same part of the picture)."""
    argv = list(figure.argv)
    old = _size_of(argv)
    for i, a in enumerate(argv):
        if a.startswith(SCENES_PREFIX) and a.endswith(".toml"):
            argv[i] = str(scene_dir / a[len(SCENES_PREFIX):])
        elif i and argv[i - 1] in ("-o", "--output"):
            argv[i] = str(out_dir / f"{figure.name}.png")
        elif size is not None and old is not None and i and argv[i - 1] == "--size":
            argv[i] = f"{size[0]}x{size[1]}"
        elif size is not None and old is not None and i and argv[i - 1] in LINE_OPTIONS:
            axis = LINE_OPTIONS[argv[i - 1]]
            argv[i] = str(min(size[axis] - 1, int(a) * size[axis] // old[axis]))
    return argv


def markdown(scenes: list[LectureScene], gallery: str = "gallery") -> str:
    """The gallery section of docs/figures.md: per lecture scene its slide, text, and each figure with its command."""
    parts = []
    for s in scenes:
        parts.append(f"### {s.slide}\n\n{s.text} (`scenes/lecture/{s.path.name}`)\n")
        for f in s.figures:
            parts.append(f"![{f.name}]({gallery}/{f.name}.png)\n\n```\n{f.command}\n```\n")
    return "\n".join(parts)
