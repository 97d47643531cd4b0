"""`./lab`'s own functions, sourced into bash under the script's own `set -euo pipefail`, with apt, dpkg and id
replaced by fakes on PATH that log what they were asked."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
LAB = ROOT / "lab"

# The fakes exit as the real tools would: with SIGPIPE's 141 when their reader stops early.
# A policy as long as a real one with many mirrors: well over a pipe's 64 KiB after the Candidate line, so a reader
# that stops at its first match (grep -q) makes apt-cache die of SIGPIPE
POLICY_TAIL_LINES = 4000
POLICY_TAIL = "        500 http://deb.debian.org/debian bookworm/main amd64 Packages"

FAKES = {
    "id": 'echo 0',
    "python3": 'exit 0',
    "dpkg-query": 'p="${@: -1}"; for i in $FAKE_INSTALLED; do [ "$i" = "$p" ] && { echo "install ok installed"; '
                  '[ -z "$FAKE_LONG" ] || yes "$FAKE_TAIL" | head -n "$FAKE_LONG" || exit; exit 0; }; '
                  'done; exit 1',
    "apt-cache": 'p="${@: -1}"; [ -f "$FAKE_DIR/updated" ] || [ -z "$FAKE_NEEDS_UPDATE" ] || exit 0; c="(none)"; '
                 'for i in $FAKE_CANDIDATES; do [ "$i" = "$p" ] && c="22.3.6-1+deb12u2"; done; '
                 'printf "%s:\\n  Installed: (none)\\n  Candidate: %s\\n  Version table:\\n" "$p" "$c"; '
                 '[ -z "$FAKE_LONG" ] || yes "$FAKE_TAIL" | head -n "$FAKE_LONG"',
    "apt-get": 'echo "$*" >> "$FAKE_DIR/apt-get.log"; [ "$1" = update ] && touch "$FAKE_DIR/updated"; exit 0',
}


def run_lab(tmp_path: Path, script: str, installed: str = "", candidates: str = "", needs_update: bool = False,
            long_output: bool = False, lab: Path = LAB) -> tuple[subprocess.CompletedProcess, list[str]]:
    """Run `script` in bash after `source lab` (which sets the script's own shell options and runs nothing), the
    fakes first on PATH; the result and the apt-get calls the fakes logged."""
    fakes = tmp_path / "fakes"
    fakes.mkdir(exist_ok=True)
    for name, body in FAKES.items():
        fake = fakes / name
        fake.write_text(f"#!/usr/bin/env bash\n{body}\n")
        fake.chmod(0o755)
    env = {**os.environ, "PATH": f"{fakes}:{os.environ['PATH']}", "FAKE_DIR": str(tmp_path), "LAB": str(lab),
           "FAKE_INSTALLED": installed, "FAKE_CANDIDATES": candidates,
           "FAKE_NEEDS_UPDATE": "1" if needs_update else "", "FAKE_TAIL": POLICY_TAIL,
           "FAKE_LONG": str(POLICY_TAIL_LINES) if long_output else ""}
    result = subprocess.run(["bash", "-c", f'source "$LAB"\n{script}'], env=env, capture_output=True, text=True,
                            timeout=60)
    log = tmp_path / "apt-get.log"
    return result, log.read_text().splitlines() if log.exists() else []
