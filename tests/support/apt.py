"""What the distribution's apt offers, as `./lab` asks it: the OSMesa policy on CI reads it."""

from __future__ import annotations

import os
import re
import subprocess


def on_ci() -> bool:
    """CI=true (or any value but "", "0", "false"), as CI services set it."""
    return os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no")


def apt_candidate(package: str) -> str | None:
    """The version `apt-cache policy` would install ("Candidate: 22.3.6-1+deb12u2"), or None where apt has none, does
    not know the package or is not there."""
    try:
        policy = subprocess.run(["apt-cache", "policy", package], capture_output=True, text=True, timeout=30).stdout
    except (OSError, subprocess.TimeoutExpired):
        return None
    found = re.search(r"^\s*Candidate:\s*(\S+)", policy, re.MULTILINE)
    return found.group(1) if found and found.group(1) != "(none)" else None
