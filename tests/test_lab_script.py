"""`./lab`'s own functions, sourced under the script's `set -euo pipefail` with apt, dpkg and id replaced by fakes:
libosmesa6 is installed where the distribution has it and skipped with a note where it does not (Mesa 25.1
removed OSMesa), the rest is still installed, and the answers hold when apt-cache and dpkg-query print far more
than the line that matters (a reader that stops early makes them die of SIGPIPE, which pipefail turns into "no")."""

from __future__ import annotations

from pathlib import Path

import pytest

from support.lab_script import LAB, run_lab

REQUIRED = ("libegl1", "libegl-mesa0", "libgl1-mesa-dri", "xvfb", "xdotool", "xauth")
REPEATS = 10


def test_libosmesa6_is_installed_where_the_distribution_has_it(tmp_path: Path):
    result, calls = run_lab(tmp_path, "system_deps", installed=" ".join(REQUIRED),
                            candidates=" ".join(REQUIRED) + " libosmesa6")
    assert result.returncode == 0, result.stderr
    assert any(call.startswith("install") and call.endswith(" libosmesa6") for call in calls), calls


def test_without_libosmesa6_the_rest_is_installed_and_a_note_says_why_osmesa_is_not(tmp_path: Path):
    result, calls = run_lab(tmp_path, "system_deps", installed="", candidates=" ".join(REQUIRED))
    assert result.returncode == 0, result.stderr
    installs = [call for call in calls if call.startswith("install")]
    assert installs and all(p in installs[0].split() for p in REQUIRED), calls
    assert not any("libosmesa6" in call for call in calls), calls
    assert "libosmesa6 is not in this distribution (Mesa 25.1 removed OSMesa)" in result.stderr, result.stderr


@pytest.mark.parametrize("osmesa", [True, False], ids=["osmesa-in-lists", "no-osmesa"])
def test_package_lists_never_fetched_are_fetched_before_deciding(tmp_path: Path, osmesa: bool):
    candidates = " ".join(REQUIRED) + (" libosmesa6" if osmesa else "")
    result, calls = run_lab(tmp_path, "system_deps", installed=" ".join(REQUIRED), candidates=candidates,
                            needs_update=True)
    assert result.returncode == 0, result.stderr
    assert calls[:1] == ["update -q"], calls
    assert any(call.endswith(" libosmesa6") for call in calls) == osmesa, calls


ANSWERS = f"""for i in $(seq {REPEATS}); do
  if has_candidate libosmesa6; then echo "candidate yes"; else echo "candidate no"; fi
  if has_candidate libnothing; then echo "none yes"; else echo "none no"; fi
  if installed libosmesa6; then echo "installed yes"; else echo "installed no"; fi
  if installed libnothing; then echo "absent yes"; else echo "absent no"; fi
done"""


def _answers(result) -> dict[str, set[str]]:
    assert result.returncode == 0, result.stderr
    got: dict[str, set[str]] = {}
    for line in result.stdout.split("\n"):
        if line:
            what, answer = line.split()
            got.setdefault(what, set()).add(answer)
    return got


def test_has_candidate_and_installed_hold_under_pipefail_with_long_output(tmp_path: Path):
    """Debian 12's libosmesa6: a real Candidate line followed by a long version table, asked many times."""
    result, _ = run_lab(tmp_path, ANSWERS, installed="libosmesa6", candidates="libosmesa6", long_output=True)
    assert _answers(result) == {"candidate": {"yes"}, "none": {"no"}, "installed": {"yes"}, "absent": {"no"}}, (
        f"lab's has_candidate/installed answered differently across {REPEATS} calls (SIGPIPE under pipefail?)")


def test_the_fakes_break_a_check_that_stops_reading_at_its_first_match(tmp_path: Path):
    """The long-output fakes can hit SIGPIPE: `lab` with the old `cmd | grep -q` form planted answers "no" for a
    package that has a candidate and is installed, so the test above would see that bug come back."""
    text = LAB.read_text()
    for name, old in (("has_candidate", "apt-cache policy \"$1\" 2>/dev/null | grep -q 'Candidate: [^(]'"),
                      ("installed", "dpkg-query -W -f='${Status}' \"$1\" 2>/dev/null | grep -q 'install ok installed'")):
        start = text.index(f"{name}() {{")
        text = text[:start] + f"{name}() {{\n  {old}\n}}\n{name}_replaced() {{" + text[start + len(name) + 4:]
    planted = tmp_path / "lab"
    planted.write_text(text)
    result, _ = run_lab(tmp_path, ANSWERS, installed="libosmesa6", candidates="libosmesa6", long_output=True,
                        lab=planted)
    got = _answers(result)
    assert "no" in got["candidate"] and "no" in got["installed"], got


def test_sourcing_lab_runs_nothing_and_sets_its_shell_options(tmp_path: Path):
    result, calls = run_lab(tmp_path, 'echo "$-" ; shopt -o pipefail | tr -s " \\t" " "')
    assert result.returncode == 0 and calls == [], result.stderr
    flags, pipefail = result.stdout.split("\n")[:2]
    assert "e" in flags and "u" in flags and pipefail == "pipefail on", result.stdout
    assert result.stderr == "", result.stderr


def test_no_check_in_lab_pipes_into_a_reader_that_stops_early():
    """Under pipefail `cmd | grep -q` or `cmd | head` is false whenever cmd dies of SIGPIPE: the script reads whole
    outputs into variables instead."""
    lines = [line for line in LAB.read_text().splitlines() if not line.lstrip().startswith("#")]
    bad = [line for line in lines if any(f"| {reader}" in line for reader in ("grep -q", "grep -m", "head", "read"))]
    assert bad == [], bad


PARALLEL = "-n auto --dist loadgroup"


@pytest.mark.parametrize("args, parallel", [("", PARALLEL), ("-q -x tests/test_docs.py", PARALLEL), ("-n 3", ""),
                                            ("-n2", ""), ("--numprocesses=4", ""), ("-p no:xdist", ""),
                                            ("-m 'not slow'", PARALLEL)])
def test_test_runs_on_every_core_unless_the_arguments_choose(tmp_path: Path, args: str, parallel: str):
    result, _ = run_lab(tmp_path, f"parallel_args {args}")
    assert result.returncode == 0 and result.stdout.strip() == parallel, (args, result.stdout, result.stderr)


def test_python_env_installs_with_the_constraints_and_again_when_they_change(tmp_path: Path):
    """The stamp is the hash of pyproject.toml and constraints.txt: pip runs (with -c constraints.txt) on the first
    call, not on a second one, and again once the constraints change."""
    root, venv = tmp_path / "root", tmp_path / "venv"
    (venv / "bin").mkdir(parents=True)
    root.mkdir()
    (root / "pyproject.toml").write_text((LAB.parent / "pyproject.toml").read_text())
    (root / "constraints.txt").write_text("numpy==2.0.0\n")
    python = venv / "bin" / "python"
    python.write_text(f'#!/usr/bin/env bash\necho "$*" >> "{tmp_path}/pip.log"\n')
    python.chmod(0o755)
    script = (f'ROOT="{root}"; VENV="{venv}"; python_env; echo second >> "{tmp_path}/pip.log"; python_env; '
              f'echo "numpy==2.0.1" > "{root}/constraints.txt"; echo third >> "{tmp_path}/pip.log"; python_env')
    result, _ = run_lab(tmp_path, script)
    assert result.returncode == 0, result.stderr
    log = (tmp_path / "pip.log").read_text().split("\n")
    installs = [i for i, line in enumerate(log) if line.startswith("-m pip install -c ")]
    assert len(installs) == 2 and log.index("second") < installs[1] and log.index("third") < installs[1], log
    assert installs[0] < log.index("second"), log
    assert all(f"-c {root}/constraints.txt -e {root}[test]" in log[i] for i in installs), log


@pytest.mark.parametrize("args, pytest_args", [("-q", f"-m pytest {PARALLEL} -q"), ("-n 1 -x", "-m pytest -n 1 -x")])
def test_lab_test_runs_pytest_on_every_core(tmp_path: Path, args: str, pytest_args: str):
    """`./lab test ARGS` (main, with the system set-up faked and a stamped venv whose python logs its arguments)
    compiles the package first (its processes then start from .pyc files even with PYTHONDONTWRITEBYTECODE), then
    runs pytest with -n auto --dist loadgroup unless ARGS choose the workers."""
    venv = tmp_path / "venv"
    (venv / "bin").mkdir(parents=True)
    python = venv / "bin" / "python"
    python.write_text(f'#!/usr/bin/env bash\necho "$*" >> "{tmp_path}/python.log"\n')
    python.chmod(0o755)
    script = (f'VENV="{venv}"; want=$(cat "$ROOT/pyproject.toml" "$ROOT/constraints.txt" | sha256sum); '
              f'echo "${{want%% *}}" > "{venv}/.lab-installed"; main test {args}')
    installed = " ".join(REQUIRED + ("libosmesa6", "chromium", "chromium-driver"))
    result, calls = run_lab(tmp_path, script, installed=installed, candidates=installed)
    assert result.returncode == 0 and calls == [], result.stderr
    assert (tmp_path / "python.log").read_text().splitlines() == [f"-m compileall -q {LAB.parent}/shading_lab",
                                                                  pytest_args]
