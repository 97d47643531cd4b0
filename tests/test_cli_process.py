"""The CLI's error handling covers the whole process: Ctrl-C during the imports, output
names the file system refuses, output folders that are files, a standard output that cannot be written or
was closed, and names the terminal cannot encode. Never a traceback."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest

SCENE = """\
[render]
size = [24, 16]
[[lights]]
type = "directional"
direction = [0.0, 0.0, -1.0]
[[objects]]
primitive = "icosphere"
subdivisions = 1
"""

INTERRUPT_IMPORT = """\
import builtins, sys
from shading_lab.cli import main


def interrupting(name, *args, **kwargs):
    raise KeyboardInterrupt


builtins.__import__ = interrupting  # the first import after this point: the chosen command, while parsing
sys.exit(main(sys.argv[1:]))
"""


def _cli(*args: str, cwd: Path, **kwargs) -> subprocess.CompletedProcess:
    """The command line, with a text stderr's paragraph unwrapped (messages are filled to 100 columns)."""
    result = subprocess.run([sys.executable, "-m", "shading_lab.cli", *args], cwd=cwd, capture_output=True,
                            timeout=120, **kwargs)
    if isinstance(result.stderr, str):
        result.stderr = " ".join(result.stderr.split())
    return result


@pytest.fixture
def scene(tmp_path: Path) -> Path:
    path = tmp_path / "scene.toml"
    path.write_text(SCENE)
    return path


def test_ctrl_c_while_the_command_is_imported_is_one_line(tmp_path: Path, scene: Path):
    result = subprocess.run([sys.executable, "-c", INTERRUPT_IMPORT, "render", str(scene), "-o", "out.png"],
                            cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert result.returncode == 130, result.stderr
    assert result.stderr.strip() == "shading-lab: interrupted; no output was left half-written."
    assert not (tmp_path / "out.png").exists()


def test_a_name_too_long_for_the_file_system_is_a_paragraph(tmp_path: Path, scene: Path):
    result = _cli("render", str(scene), "-o", "a" * 300 + ".png", cwd=tmp_path, text=True)
    assert result.returncode == 2 and "Traceback" not in result.stderr, result.stderr
    assert "File name too long" in result.stderr and result.stderr.startswith("shading-lab: error: ")


@pytest.mark.parametrize("study", ["error-vs-time", "stability"])
def test_a_study_folder_that_is_a_file_is_a_paragraph(tmp_path: Path, study: str):
    (tmp_path / "taken").write_text("keep me")
    result = _cli("study", study, "--out", "taken", cwd=tmp_path, text=True)
    assert result.returncode == 2 and "Traceback" not in result.stderr, result.stderr
    assert "taken: exists and is not a folder" in result.stderr
    assert (tmp_path / "taken").read_text() == "keep me"


def test_a_compare_folder_below_a_file_is_a_paragraph(tmp_path: Path, scene: Path):
    (tmp_path / "taken").write_text("keep me")
    result = _cli("compare", str(scene), "--out", "taken/sub", cwd=tmp_path, text=True)
    assert result.returncode == 2 and "Traceback" not in result.stderr, result.stderr
    assert "taken/sub: cannot be made as the output folder (Not a directory)" in result.stderr


def test_a_full_standard_output_is_a_paragraph(tmp_path: Path, scene: Path):
    with open("/dev/full", "w") as full:
        result = subprocess.run([sys.executable, "-m", "shading_lab.cli", "render", str(scene), "-o", "out.png"],
                                cwd=tmp_path, stdout=full, stderr=subprocess.PIPE, text=True, timeout=120)
    assert result.returncode == 2 and "Traceback" not in result.stderr, result.stderr
    assert "standard output cannot be written (No space left on device)" in " ".join(result.stderr.split())
    assert (tmp_path / "out.png").stat().st_size > 0


def test_a_closed_pipe_is_a_quiet_exit(tmp_path: Path, scene: Path):
    """`shading-lab shader ... | head -c 1`, with the reader gone before the lab writes."""
    reader, writer = os.pipe()
    os.close(reader)
    try:
        result = subprocess.run([sys.executable, "-m", "shading_lab.cli", "shader", str(scene)], cwd=tmp_path,
                                stdout=writer, stderr=subprocess.PIPE, text=True, timeout=120)
    finally:
        os.close(writer)
    assert result.stderr == "", result.stderr
    assert result.returncode == 128 + signal.SIGPIPE


def test_a_name_the_terminal_cannot_encode_is_printed_escaped(tmp_path: Path, scene: Path):
    name = os.fsdecode(b"\xff.png")
    env = {**os.environ, "PYTHONIOENCODING": "ascii:strict"}
    result = _cli("render", str(scene), "-o", name, cwd=tmp_path, env=env)
    assert result.returncode == 0 and b"Traceback" not in result.stderr, result.stderr
    assert result.stdout.strip() == b"wrote \\udcff.png"
    assert (tmp_path / name).stat().st_size > 0


def test_a_line_that_starts_with_its_command_builds_only_that_parser_and_help_still_lists_all(tmp_path: Path):
    """`render ...` builds the parser of `render` alone (each command's parser costs a cold start ~0.4 ms); the
    list of commands is still whole wherever it can be asked for: `-h`, `-h render`, an unknown command."""
    from shading_lab.cli import COMMANDS, build_parser

    def commands(parser) -> list[str]:
        return list(next(a for a in parser._actions if a.dest == "command").choices)

    assert commands(build_parser("render", listing=False)) == ["render"]
    assert commands(build_parser("render")) == list(COMMANDS)
    assert commands(build_parser(None, listing=False)) == list(COMMANDS)
    for line in (["-h"], ["-h", "render"], ["--he", "render"]):
        shown = _cli(*line, cwd=tmp_path, text=True).stdout
        assert [name for name in COMMANDS if re.search(rf"^    {name}\b", shown, re.M)] == list(COMMANDS), (line, shown)
    wrong = _cli("rendr", "x", cwd=tmp_path, text=True)
    assert wrong.returncode == 2 and all(repr(name) in wrong.stderr for name in COMMANDS), wrong.stderr
