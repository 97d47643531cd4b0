"""The README and docs point only at files and headings that exist, name only commands and scenes that exist,
and the README's examples run as written."""

from __future__ import annotations

import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from shading_lab.cli import COMMANDS, main
from shading_lab.scene import load_scene

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
DOCS = [README, *sorted((ROOT / "docs").glob("*.md"))]
README_MAX_LINES = 170
"""The README is one page (the anchors it was measured against, pygfx's and glslViewer's, are 100-150 lines)."""

FENCE = re.compile(r"^(```|~~~).*?^\1[^\n]*$", re.MULTILINE | re.DOTALL)
LINK = re.compile(r"\]\(([^)\s]+)\)")


def without_code(text: str) -> str:
    """The text with fenced code blocks removed (a `# comment` in a shell block is not a heading)."""
    return FENCE.sub("", text)


def anchors(doc: Path) -> set[str]:
    """The anchors GitHub gives the headings of a Markdown file: lower case, punctuation but - and _ dropped,
    spaces as hyphens, a repeated slug numbered -1, -2, ..."""
    seen: dict[str, int] = {}
    out: set[str] = set()
    for heading in re.findall(r"^#{1,6}\s+(.+?)\s*#*\s*$", without_code(doc.read_text(encoding="utf-8")), re.MULTILINE):
        slug = re.sub(r"[^\w\- ]", "", heading.lower()).replace(" ", "-")
        n = seen.get(slug, 0)
        seen[slug] = n + 1
        out.add(slug if n == 0 else f"{slug}-{n}")
    return out


def section(text: str, heading: str) -> str:
    """The body of the `## heading` section, up to the next heading of level 2."""
    start = text.index(f"\n## {heading}\n")
    end = text.find("\n## ", start + 1)
    return text[start:end if end != -1 else len(text)]


def code_blocks(text: str, language: str) -> list[str]:
    return re.findall(rf"^```{language}\n(.*?)^```$", text, re.MULTILINE | re.DOTALL)


def test_anchors_follow_github_slugs(tmp_path: Path):
    doc = tmp_path / "x.md"
    doc.write_text("# Top\n## `[render]`: how the image is made\n```bash\n# not a heading\n```\n## 6. The catalogue\n"
                   "## Tests (`tests/test_window.py`, `x`)\n## Top\n")
    assert anchors(doc) == {"top", "render-how-the-image-is-made", "6-the-catalogue",
                            "tests-teststest_windowpy-x", "top-1"}


@pytest.mark.parametrize("doc", DOCS, ids=[d.name for d in DOCS])
def test_relative_links_and_images_exist(doc: Path):
    missing = []
    for target in LINK.findall(without_code(doc.read_text(encoding="utf-8"))):
        if "://" in target or target.startswith("mailto:"):
            continue
        path, _, anchor = target.partition("#")
        linked = (doc.parent / path) if path else doc
        if not linked.exists():
            missing.append(target)
        elif anchor and linked.suffix == ".md" and anchor not in anchors(linked):
            missing.append(f"{target} (no such heading)")
    assert not missing, f"{doc.name} links to missing files or headings: {missing}"


@pytest.mark.parametrize("doc", DOCS, ids=[d.name for d in DOCS])
def test_docs_name_real_commands_and_scenes(doc: Path):
    text = doc.read_text(encoding="utf-8")
    unknown = {c for c in re.findall(r"`shading-lab ([a-z][a-z-]*)", text) if c not in COMMANDS}
    assert not unknown, f"{doc.name} names commands that do not exist: {sorted(unknown)}"
    outside_toml = re.sub(r"^```toml\n.*?^```$", "", text, flags=re.MULTILINE | re.DOTALL)  # its paths are the file's
    paths = re.findall(r"(?<![\w/.-])((?:[\w.-]+/)*scenes/[\w/]+\.toml)", outside_toml)
    missing = {s for s in paths if not (ROOT / s).is_file()}
    assert not missing, f"{doc.name} names scenes that do not exist: {sorted(missing)}"


def test_readme_quick_start_is_the_two_fresh_machine_commands():
    """CI (.ci/run) runs `./lab test`; a fresh clone needs nothing but these two lines."""
    blocks = code_blocks(section(README.read_text(encoding="utf-8"), "Quick start"), "bash")
    assert blocks and blocks[0].splitlines() == ["./lab render", "./lab test"], blocks[:1]
    assert "./lab test" in (ROOT / ".ci" / "run").read_text(encoding="utf-8")


def test_readme_fits_a_page():
    lines = README.read_text(encoding="utf-8").count("\n")
    assert lines <= README_MAX_LINES, f"README.md has {lines} lines; it is one page (at most {README_MAX_LINES}): " \
                                      "put the detail in a page of docs/ and link it"


def command_rows(doc: Path) -> list[str]:
    """The command names of a doc's table rows that start with `shading-lab NAME ...`."""
    return re.findall(r"^\| `shading-lab ([\w-]+)", doc.read_text(encoding="utf-8"), re.MULTILINE)


def test_every_command_has_a_row_in_docs_cli():
    """The command table (cli.COMMANDS) and docs/cli.md's table name the same commands: a command added without
    its row fails here."""
    rows = command_rows(ROOT / "docs" / "cli.md")
    assert set(rows) == set(COMMANDS), (f"docs/cli.md documents {sorted(set(rows))}, the command table has "
                                        f"{sorted(COMMANDS)}")


def test_readme_scene_loads_and_draws(tmp_path: Path, capsys):
    """The README's scene is a whole scene file: it loads without a warning and draws something lit."""
    (toml,) = code_blocks(section(README.read_text(encoding="utf-8"), "A scene"), "toml")
    path = tmp_path / "sphere.toml"
    path.write_text(toml, encoding="utf-8")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_scene(path)
    assert main(["render", str(path), "--size", "64x48", "-o", str(tmp_path / "sphere.png")]) == 0
    assert "warning" not in capsys.readouterr().err
    assert np.asarray(Image.open(tmp_path / "sphere.png")).max() > 128


def test_readme_python_example_writes_the_pngs_render_writes(tmp_path: Path):
    """The README's Python block, run as written in a fresh interpreter, writes the PNGs the command line writes."""
    (block,) = code_blocks(section(README.read_text(encoding="utf-8"), "From Python"), "python")
    (tmp_path / "scenes").symlink_to(ROOT / "scenes")
    (tmp_path / "example.py").write_text(block, encoding="utf-8")
    done = subprocess.run([sys.executable, "example.py"], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    expected = tmp_path / "expected"
    expected.mkdir()
    teapot = str(ROOT / "scenes" / "teapot.toml")
    assert main(["render", teapot, "--mode", "gouraud", "-o", str(expected / "teapot.png")]) == 0
    assert main(["render", teapot, "--mode", "all", "--set", "objects[0].material.shininess=10",
                 "-o", str(expected / "p10.png")]) == 0
    for name in ("teapot.png", "p10.png"):
        got, want = (np.asarray(Image.open(folder / name)) for folder in (tmp_path, expected))
        assert got.shape == want.shape and np.array_equal(got, want), name
