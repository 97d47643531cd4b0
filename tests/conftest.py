"""Shared fixtures: headless renderers on both backends, scenes built from dicts, artifact folders."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np
import pytest

from shading_lab.scene import Scene, parse_scene

ROOT = Path(__file__).resolve().parent.parent
ARTIFACTS = ROOT / "test-artifacts"

np.seterr(all="raise")

# The exercise grader caches reference and mutant images (shading_lab.exercises.expected); tests keep theirs in a
# folder of their own instead of the user's ~/.cache (an explicit setting wins).
os.environ.setdefault("SHADING_LAB_CACHE", tempfile.mkdtemp(prefix="shading-lab-test-cache-"))

MESA_EGL_VENDOR = Path("/usr/share/glvnd/egl_vendor.d/50_mesa.json")
if MESA_EGL_VENDOR.is_file():
    # The reference copies llvmpipe's rasterization rules, so GPU-vs-reference tests pin Mesa's EGL (llvmpipe) even
    # on a machine whose default EGL vendor is a real GPU; an explicit setting wins.
    os.environ.setdefault("__EGL_VENDOR_LIBRARY_FILENAMES", str(MESA_EGL_VENDOR))


def make_scene(data: dict, name: str = "test.toml") -> Scene:
    """A scene from a TOML-shaped dict, validated like a file (mesh paths relative to tests/)."""
    return parse_scene(data, Path(__file__).parent / name)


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
    deselected (counted in pytest's last line) and the reason is printed in the header and the summary; set
    SHADING_LAB_REQUIRE_OSMESA=1 (a CI image that installs libosmesa6) to make a missing libOSMesa an error."""
    if os.environ.get("CI"):
        config.option.reportchars = "fEsxX"
    from shading_lab.gpu.osmesa import unavailable

    missing = unavailable()
    if missing is None:
        return
    if os.environ.get(REQUIRE_OSMESA):
        raise pytest.UsageError(f"{REQUIRE_OSMESA} is set but OSMesa cannot be used: {missing}")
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
