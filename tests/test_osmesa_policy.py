"""The suite's OSMesa policy (tests/conftest.py), run as a real pytest session on a file with OSMesa tests, with
libOSMesa made unloadable and a fake apt-cache on PATH: off CI its tests are deselected with a notice; on CI that
is an error wherever the distribution's apt offers libosmesa6, and a notice only where it does not."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from support.apt import apt_candidate
from support.scenes import ROOT, TESTS

# each test starts a pytest session of its own
pytestmark = pytest.mark.slow

TARGET = TESTS / "test_extreme_inputs.py"
POLICY = 'printf "%s:\\n  Installed: (none)\\n  Candidate: {candidate}\\n  Version table:\\n" "${{@: -1}}"'


def _fake_apt(tmp_path: Path, candidate: str) -> Path:
    fakes = tmp_path / "fakes"
    fakes.mkdir()
    fake = fakes / "apt-cache"
    fake.write_text("#!/usr/bin/env bash\n" + POLICY.format(candidate=candidate) + "\n")
    fake.chmod(0o755)
    return fakes


def _collect(tmp_path: Path, candidate: str, ci: str | None, workers: int = 0) -> subprocess.CompletedProcess:
    from shading_lab.gpu.osmesa import LIBRARY_ENV

    env = {k: v for k, v in os.environ.items() if k not in ("CI", "SHADING_LAB_REQUIRE_OSMESA")}
    env |= {"PATH": f"{_fake_apt(tmp_path, candidate)}:{env['PATH']}", LIBRARY_ENV: str(tmp_path / "no-libOSMesa.so"),
            "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))}
    if ci is not None:
        env["CI"] = ci
    parallel = ["-n", str(workers)] if workers else ["-p", "no:xdist"]
    return subprocess.run([sys.executable, "-m", "pytest", str(TARGET), "--collect-only", "-q", *parallel,
                           "-p", "no:cacheprovider"], cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)


def test_on_ci_a_libosmesa6_that_apt_offers_makes_deselecting_an_error(tmp_path: Path):
    """Decided in pytest_configure, so the main process refuses before any xdist worker starts."""
    result = _collect(tmp_path, "22.3.6-1+deb12u2", ci="true")
    output = result.stdout + result.stderr
    assert result.returncode == pytest.ExitCode.USAGE_ERROR, output
    assert "apt offers libosmesa6 22.3.6-1+deb12u2, but OSMesa cannot be used" in output, output
    assert "the tests that need it would be deselected" in output and "Traceback" not in output, output


@pytest.mark.parametrize("candidate, ci", [("(none)", "true"), ("22.3.6-1+deb12u2", None)],
                         ids=["ci-distribution-without-osmesa", "not-ci"])
def test_elsewhere_the_osmesa_tests_are_deselected_with_a_notice(tmp_path: Path, candidate: str, ci: str | None):
    result = _collect(tmp_path, candidate, ci)
    output = result.stdout + result.stderr
    assert result.returncode == 0, output
    assert "OSMesa is not available" in output and "tests that need it are deselected" in output, output
    assert "OSMesa not available: 3 tests deselected" in output, output


def test_under_xdist_the_workers_notice_reaches_the_summary(tmp_path: Path):
    result = _collect(tmp_path, "(none)", ci="true", workers=2)
    output = result.stdout + result.stderr
    assert result.returncode == 0, output
    assert "OSMesa not available: 3 tests deselected" in output, output


def test_apt_candidate_reads_the_policy(tmp_path: Path, monkeypatch):
    monkeypatch.setenv("PATH", f"{_fake_apt(tmp_path, '1.2-3')}:{os.environ['PATH']}")
    assert apt_candidate("libosmesa6") == "1.2-3"
    (tmp_path / "fakes" / "apt-cache").write_text("#!/usr/bin/env bash\n" + POLICY.format(candidate="(none)") + "\n")
    assert apt_candidate("libosmesa6") is None
    monkeypatch.setenv("PATH", str(tmp_path / "nowhere"))
    assert apt_candidate("libosmesa6") is None
