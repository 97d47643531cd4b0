"""The lecture gallery: every scenes/lecture/*.toml loads and names its slide and the commands
that draw it; `shading-lab gallery` runs those very commands (at a tiny size here) and makes every figure; the
committed docs/gallery and docs/figures.md are the ones the commands make."""

from __future__ import annotations

import shlex
import shutil
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from shading_lab.cli import COMMANDS, main
from shading_lab.errors import LabError
from shading_lab.figures.gallery import (GALLERY_FOLDER, LECTURE_DIR, arguments, figures, lecture_scenes, markdown,
                                         read_lecture_scene)
from shading_lab.scene import load_scene

# one xdist worker runs the whole module (./lab test: --dist loadgroup), so its shared fixtures are built once
pytestmark = pytest.mark.xdist_group("gallery")

ROOT = Path(__file__).resolve().parent.parent
GALLERY = ROOT / GALLERY_FOLDER
TINY = (48, 36)
SCENE_COMMANDS = {"render", "grid", "profile", "turntable", "compare"}


@pytest.fixture(scope="module")
def drawn(tmp_path_factory) -> Path:
    """The whole gallery drawn once, at a tiny size, into a fresh folder."""
    out = tmp_path_factory.mktemp("gallery")
    assert main(["gallery", str(out), "--size", f"{TINY[0]}x{TINY[1]}"]) == 0
    return out


def test_every_lecture_scene_loads_and_names_its_slide_and_commands():
    paths = sorted(LECTURE_DIR.glob("*.toml"))
    assert len(paths) >= 12
    for path in paths:
        load_scene(path)
        s = read_lecture_scene(path)
        assert len(s.slide) > 10 and len(s.text) > 40, path.name
        for f in s.figures:
            argv = shlex.split(f.command)
            assert argv[0] == "shading-lab" and argv[1] in COMMANDS, f.command
            if argv[1] in SCENE_COMMANDS:
                assert argv[2] == f"scenes/lecture/{path.name}", "a figure draws the scene whose comment names it"
            assert argv[argv.index("-o") + 1] == f"{GALLERY_FOLDER}/{f.name}.png"


def test_the_lecture_pictures_are_all_there():
    names = {f.name for f in figures()}
    assert {"terms", "dark-side", "diffuse-light", "lobe", "leaving-light", "highlight-p", "highlight-light",
            "light-point", "light-directional", "light-spot", "spot-cone", "normals", "flat-accuracy", "four-modes",
            "mach-bands", "mach-bands-profile", "missed-highlight", "missed-highlight-profile",
            "gouraud-phong", "colour"} <= names


def test_the_gallery_makes_every_figure_as_a_valid_non_blank_png(drawn: Path):
    made = {p.stem for p in drawn.glob("*.png")}
    assert made == {f.name for f in figures()}
    for name in made:
        with Image.open(drawn / f"{name}.png") as im:
            im.verify()
        pixels = np.asarray(Image.open(drawn / f"{name}.png").convert("RGB")).astype(np.int32)
        colours = np.unique(pixels[..., 0] << 16 | pixels[..., 1] << 8 | pixels[..., 2])
        assert pixels.std() > 5 and len(colours) > 20, name


def test_the_tiny_size_reached_every_scene_command(drawn: Path):
    """Each command ran with --size: a single render is exactly the tiny size, a mode sheet as wide as its panels."""
    with Image.open(drawn / "light-point.png") as im:
        assert im.size == TINY
    with Image.open(drawn / "four-modes.png") as im:
        assert im.size[0] == 4 * TINY[0] + 3 * 4


def test_the_gallery_runs_the_written_command_with_only_the_output_size_and_scene_folder_changed(tmp_path: Path):
    f = next(f for f in figures() if f.name == "mach-bands-profile")
    written = list(f.argv)
    argv = arguments(f, tmp_path, size=(64, 64))
    assert len(argv) == len(written)
    changed = {written[i - 1]: (written[i], argv[i]) for i in range(1, len(argv)) if argv[i] != written[i]}
    assert changed.pop("profile") == ("scenes/lecture/12_mach_bands.toml", str(LECTURE_DIR / "12_mach_bands.toml"))
    assert changed.pop("-o") == ("docs/gallery/mach-bands-profile.png", str(tmp_path / "mach-bands-profile.png"))
    assert changed.pop("--size") == ("256x256", "64x64")
    assert changed.pop("--row") == ("110", str(110 * 64 // 256)), "the profile's row follows the new size"
    assert not changed
    assert arguments(f, tmp_path)[argv.index("--size") + 1] == "256x256", "without --size the command's own size"


def test_committed_gallery_is_the_set_of_figures():
    committed = {p.stem for p in GALLERY.glob("*.png")}
    assert committed == {f.name for f in figures()}
    for p in GALLERY.glob("*.png"):
        assert p.stat().st_size < 120_000, f"{p.name} is large for a docs picture"


@pytest.mark.parametrize("name", ["four-modes", "highlight-p"])
def test_committed_figures_are_what_their_commands_draw(tmp_path: Path, name: str):
    assert main(["gallery", str(tmp_path), "--only", name]) == 0
    fresh = np.asarray(Image.open(tmp_path / f"{name}.png").convert("RGB"))
    committed = np.asarray(Image.open(GALLERY / f"{name}.png").convert("RGB"))
    np.testing.assert_array_equal(fresh, committed)


def test_figures_md_shows_every_figure_with_its_command():
    text = (ROOT / "docs" / "figures.md").read_text(encoding="utf-8")
    assert markdown(lecture_scenes()) in text, "docs/figures.md's gallery is not what `shading-lab gallery --list` prints"
    for f in figures():
        assert f"![{f.name}](gallery/{f.name}.png)\n\n```\n{f.command}\n```" in text


def test_list_prints_the_markdown(capsys):
    assert main(["gallery", "--list"]) == 0
    assert capsys.readouterr().out == markdown(lecture_scenes())


def test_a_lecture_scene_without_slide_or_command_is_refused(tmp_path: Path):
    body = (LECTURE_DIR / "06_terms.toml").read_text(encoding="utf-8").split("\n\n", 1)[1]
    (tmp_path / "bare.toml").write_text("# A sphere.\n\n" + body)
    with pytest.raises(LabError, match=r"bare\.toml: the opening comment must name the slide"):
        read_lecture_scene(tmp_path / "bare.toml")
    (tmp_path / "bad.toml").write_text("# Slide: X\n# Figure: shading-lab render scenes/x.toml -o out.png\n\n" + body)
    with pytest.raises(LabError, match=r"bad\.toml, line 2: .*-o docs/gallery/NAME\.png"):
        read_lecture_scene(tmp_path / "bad.toml")


def test_unknown_figure_name_exits_2(tmp_path: Path, capsys):
    assert main(["gallery", str(tmp_path), "--only", "no-such-figure"]) == 2
    assert "no figure is named no-such-figure" in capsys.readouterr().err


def test_commands_are_written_shell_safe():
    """Quoted where the shell would read a bracket as a pattern: exactly as shlex.join writes them."""
    for f in figures():
        assert shlex.join(shlex.split(f.command)) == f.command, f.command


def test_readme_gallery_commands_are_the_figures_commands():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    shown = [line for line in text.splitlines() if line.startswith("shading-lab ") and f"{GALLERY_FOLDER}/" in line]
    assert shown, "the README's lecture gallery shows no command"
    commands = {f.command for f in figures()}
    assert set(shown) <= commands
    for line in shown:
        name = line.rsplit("/", 1)[1]
        assert f"({GALLERY_FOLDER}/{name})" in text, f"the README shows {name}'s command without the picture"


def test_shaders_reach_every_command_that_draws(tmp_path: Path):
    planted = tmp_path / "planted"
    shutil.copytree(ROOT / "shaders", planted)
    source = (planted / "lighting.glsl").read_text(encoding="utf-8")
    assert "max(0.0, n_dot_l)" in source
    (planted / "lighting.glsl").write_text(source.replace("max(0.0, n_dot_l)", "abs(n_dot_l)"), encoding="utf-8")
    for name, shaders in (("shipped", ()), ("planted", ("--shaders", str(planted)))):
        assert main(["gallery", str(tmp_path / name), "--only", "dark-side", "--size", "32x24", *shaders]) == 0
    png = lambda folder, name: np.asarray(Image.open(tmp_path / folder / f"{name}.png"))  # noqa: E731
    assert not np.array_equal(png("shipped", "dark-side"), png("planted", "dark-side"))
