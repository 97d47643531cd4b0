"""Shared fixtures: headless renderers on both backends, artifact folders, the window's Xvfb and launcher; the
OSMesa policy (its tests deselected, with a notice, where libOSMesa is missing; an error on CI where apt has it).
Helpers that are not fixtures live in tests/support/."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from support.apt import apt_candidate, on_ci
from support.scenes import ROOT

ARTIFACTS = ROOT / "test-artifacts"
OSMESA_PACKAGE = "libosmesa6"

np.seterr(all="raise")

MESA_EGL_VENDOR = Path("/usr/share/glvnd/egl_vendor.d/50_mesa.json")
if MESA_EGL_VENDOR.is_file():
    # The reference copies llvmpipe's rasterization rules, so GPU-vs-reference tests pin Mesa's EGL (llvmpipe) even
    # on a machine whose default EGL vendor is a real GPU; an explicit setting wins.
    os.environ.setdefault("__EGL_VENDOR_LIBRARY_FILENAMES", str(MESA_EGL_VENDOR))


@pytest.fixture(scope="session", params=["egl", "osmesa"])
def renderer(request):
    """One headless renderer per backend for the whole session. Where libOSMesa is missing (Mesa 25.1 removed it)
    the osmesa half is deselected, with a notice (see `pytest_collection_modifyitems`)."""
    from shading_lab.gpu.renderer import Renderer

    r = Renderer(backend=request.param)
    yield r
    r.release()


@pytest.fixture(scope="session")
def egl_renderer():
    from shading_lab.gpu.renderer import Renderer

    r = Renderer(backend="egl")
    yield r
    r.release()


@pytest.fixture
def artifact_dir(request) -> Path:
    """A folder named after the test, for images written when it fails."""
    safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in request.node.name)
    path = ARTIFACTS / safe
    return path


REQUIRE_OSMESA = "SHADING_LAB_REQUIRE_OSMESA"
_OSMESA_MISSING = pytest.StashKey[tuple[str, int]]()


def _needs_osmesa(item: pytest.Item) -> bool:
    """A test of the osmesa backend: parametrized with "osmesa" (the `renderer` fixture, a `backend` argument) or
    marked `osmesa`."""
    params = getattr(item, "callspec", None)
    return item.get_closest_marker("osmesa") is not None or (
        params is not None and "osmesa" in params.params.values())


def pytest_configure(config):
    config.addinivalue_line("markers", "osmesa: needs libOSMesa; deselected, with a notice, where it is missing")


def pytest_collection_modifyitems(config, items):
    """OSMesa policy: on a machine without libOSMesa the suite runs on EGL alone. The tests that need OSMesa are
    deselected (counted in pytest's last line) and the reason is printed in the header and the summary. A missing
    libOSMesa is an error instead with SHADING_LAB_REQUIRE_OSMESA=1, and on CI (CI=true) wherever the
    distribution's apt offers libosmesa6: there deselecting would hide a broken install (./lab installs it)."""
    ci = on_ci()
    if ci:
        config.option.reportchars = "fEsxX"
    from shading_lab.gpu.osmesa import unavailable

    missing = unavailable()
    if missing is None:
        return
    if os.environ.get(REQUIRE_OSMESA):
        raise pytest.UsageError(f"{REQUIRE_OSMESA} is set but OSMesa cannot be used: {missing}")
    candidate = apt_candidate(OSMESA_PACKAGE) if ci else None
    if candidate is not None:
        count = sum(_needs_osmesa(item) for item in items)
        raise pytest.UsageError(
            f"CI is set and this distribution's apt offers {OSMESA_PACKAGE} {candidate}, but OSMesa cannot be used "
            f"({missing}), so {count} tests would be deselected. Install it (./lab does: apt-get install "
            f"{OSMESA_PACKAGE}) or find why it does not load; on CI the OSMesa tests are deselected only where the "
            f"distribution has no {OSMESA_PACKAGE} (Mesa 25.1 removed it).")
    dropped = [item for item in items if _needs_osmesa(item)]
    if dropped:
        items[:] = [item for item in items if not _needs_osmesa(item)]
        config.hook.pytest_deselected(items=dropped)
    config.stash[_OSMESA_MISSING] = (missing, len(dropped))


def pytest_report_collectionfinish(config, start_path, items):
    if _OSMESA_MISSING in config.stash:
        missing, count = config.stash[_OSMESA_MISSING]
        return f"OSMesa is not available ({missing}): {count} tests that need it are deselected; the rest run on EGL"
    return None


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    if _OSMESA_MISSING in config.stash:
        missing, count = config.stash[_OSMESA_MISSING]
        terminalreporter.write_sep("=", f"OSMesa not available: {count} tests deselected ({missing})", yellow=True)
