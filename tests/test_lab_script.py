"""`./lab`'s system_deps with apt, dpkg and id replaced by fakes: libosmesa6 is installed where the distribution has
it and skipped with a note where it does not (Mesa 25.1 removed OSMesa), and the rest is still installed."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
REQUIRED = ("libegl1", "libegl-mesa0", "libgl1-mesa-dri", "xvfb", "xdotool", "xauth")

FAKES = {
    "id": 'echo 0',
    "python3": 'exit 0',
    "dpkg-query": 'p="${@: -1}"; for i in $FAKE_INSTALLED; do [ "$i" = "$p" ] && { echo -n "install ok installed"; '
                  'exit 0; }; done; exit 1',
    "apt-cache": 'p="${@: -1}"; [ -f "$FAKE_DIR/updated" ] || [ -z "$FAKE_NEEDS_UPDATE" ] || exit 0; '
                 'for c in $FAKE_CANDIDATES; do [ "$c" = "$p" ] && { printf "%s:\\n  Installed: (none)\\n'
                 '  Candidate: 1.0\\n" "$p"; exit 0; }; done; printf "%s:\\n  Installed: (none)\\n'
                 '  Candidate: (none)\\n" "$p"',
    "apt-get": 'echo "$*" >> "$FAKE_DIR/apt-get.log"; [ "$1" = update ] && touch "$FAKE_DIR/updated"; exit 0',
}


def _system_deps(tmp_path: Path, installed: str, candidates: str, needs_update: bool = False,
                 function: str = "system_deps"):
    for name, body in FAKES.items():
        fake = tmp_path / name
        fake.write_text(f"#!/usr/bin/env bash\n{body}\n")
        fake.chmod(0o755)
    script = (ROOT / "lab").read_text()
    functions = script[script.index("log() {"):script.index("python_env() {")]
    env = {**os.environ, "PATH": f"{tmp_path}:{os.environ['PATH']}", "FAKE_DIR": str(tmp_path),
           "FAKE_INSTALLED": installed, "FAKE_CANDIDATES": candidates,
           "FAKE_NEEDS_UPDATE": "1" if needs_update else ""}
    result = subprocess.run(["bash", "-c", f"set -euo pipefail\n{functions}\n{function}"], env=env,
                            capture_output=True, text=True, timeout=60)
    log = tmp_path / "apt-get.log"
    return result, log.read_text().splitlines() if log.exists() else []


def test_libosmesa6_is_installed_where_the_distribution_has_it(tmp_path: Path):
    result, calls = _system_deps(tmp_path, installed=" ".join(REQUIRED), candidates=" ".join(REQUIRED) + " libosmesa6")
    assert result.returncode == 0, result.stderr
    assert any(call.startswith("install") and call.endswith(" libosmesa6") for call in calls), calls


def test_without_libosmesa6_the_rest_is_installed_and_a_note_says_why_osmesa_is_not(tmp_path: Path):
    result, calls = _system_deps(tmp_path, installed="", candidates=" ".join(REQUIRED))
    assert result.returncode == 0, result.stderr
    installs = [call for call in calls if call.startswith("install")]
    assert installs and all(p in installs[0].split() for p in REQUIRED), calls
    assert not any("libosmesa6" in call for call in calls), calls
    assert "libosmesa6 is not in this distribution (Mesa 25.1 removed OSMesa)" in result.stderr, result.stderr


@pytest.mark.parametrize("osmesa", [True, False], ids=["osmesa-in-lists", "no-osmesa"])
def test_package_lists_never_fetched_are_fetched_before_deciding(tmp_path: Path, osmesa: bool):
    candidates = " ".join(REQUIRED) + (" libosmesa6" if osmesa else "")
    result, calls = _system_deps(tmp_path, installed=" ".join(REQUIRED), candidates=candidates, needs_update=True)
    assert result.returncode == 0, result.stderr
    assert calls[:1] == ["update -q"], calls
    assert any(call.endswith(" libosmesa6") for call in calls) == osmesa, calls
