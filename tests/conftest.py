"""Shared fixtures: headless renderers on both backends, artifact folders, the window's Xvfb and launcher; the
OSMesa policy (its tests deselected, with a notice, where libOSMesa is missing; an error on CI where apt has it).
Helpers that are not fixtures live in tests/support/."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

if os.environ.get("PYTEST_XDIST_WORKER"):
    # the workers already fill the cores (one each): llvmpipe's and OpenBLAS's own threads would only fight over
    # them. Set before NumPy loads OpenBLAS and before any GL context; the commands the tests run inherit it.
    for _threads in ("LP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS"):
        os.environ.setdefault(_threads, "1")

import numpy as np
import pytest

from support.apt import apt_candidate, on_ci
from support.ordering import slow_modules_first
from support.scenes import ROOT

ARTIFACTS = ROOT / "test-artifacts"
OSMESA_PACKAGE = "libosmesa6"

np.seterr(all="raise")

# The exercise grader caches reference and mutant images (shading_lab.exercises.expected); tests keep theirs in a
# folder of their own instead of the user's ~/.cache (an explicit setting wins).
os.environ.setdefault("SHADING_LAB_CACHE", tempfile.mkdtemp(prefix="shading-lab-test-cache-"))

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
    """A folder named after the test and its module (two modules may hold tests of one name, and xdist workers
    run them at once), for images written when it fails."""
    name = f"{request.node.module.__name__}.{request.node.name}"
    return ARTIFACTS / "".join(c if c.isalnum() or c in "-_." else "_" for c in name)


@pytest.fixture(scope="module")
def xdisplay():
    """A private Xvfb (support.xvfb) for the module's window tests, on a display number it picks itself (so each
    xdist worker has its own); stopped afterwards."""
    from support.window import require_window_tools
    from support.xvfb import XvfbError, start_xvfb, stop_xvfb

    require_window_tools()
    try:
        proc, display = start_xvfb()
    except XvfbError as exc:
        pytest.fail(str(exc), pytrace=False)
    yield display
    stop_xvfb(proc)


@pytest.fixture
def launch(xdisplay, tmp_path, artifact_dir):
    """`launch(*view_args, env=, panel=, rects=)`: a running `shading-lab view` (support.window.Window) on the
    module's Xvfb, closed after the test; `rects` (a support.window.Rects) records the panel's rectangles."""
    from support.window import Rects, Window

    windows: list[Window] = []

    def start(*args: str, env: dict | None = None, panel: bool = False, rects: Rects | None = None) -> Window:
        windows.append(Window(xdisplay, list(args), tmp_path, artifact_dir, env, panel, rects))
        return windows[-1]

    yield start
    for w in windows:
        w.close()


@pytest.fixture
def headless(egl_renderer, tmp_path):
    """`headless(text, mode, size)`: to_8bit of a headless EGL render of scene text (and optional shader folder).

    Other shader folders render on the session renderer's context: a second context would leave that one
    not current once released."""
    from shading_lab.meshes import clear_mesh_cache
    from shading_lab.gpu.renderer import Renderer
    from shading_lab.image import to_8bit
    from shading_lab.scene import load_scene

    counter = iter(range(10**6))

    def render(text: str, mode: str | None = None, size=None, shader_dir: Path | None = None) -> np.ndarray:
        clear_mesh_cache()
        path = tmp_path / f"expected-{next(counter)}.toml"
        path.write_text(text)
        scene = load_scene(path)
        if shader_dir is None:
            radiance = egl_renderer.render(scene, mode=mode, size=size)
        else:
            egl_renderer.make_current()
            with Renderer(ctx=egl_renderer.ctx, shader_dir=shader_dir) as r:
                radiance = r.render(scene, mode=mode, size=size)
        return to_8bit(radiance, scene.render.gamma)

    return render


REQUIRE_OSMESA = "SHADING_LAB_REQUIRE_OSMESA"
_OSMESA_MISSING = pytest.StashKey[tuple[str, int]]()
_OSMESA_WHY = pytest.StashKey["str | None"]()


def _needs_osmesa(item: pytest.Item) -> bool:
    """A test of the osmesa backend: parametrized with "osmesa" (the `renderer` fixture, a `backend` argument) or
    marked `osmesa`."""
    params = getattr(item, "callspec", None)
    return item.get_closest_marker("osmesa") is not None or (
        params is not None and "osmesa" in params.params.values())


def _osmesa_missing(config) -> str | None:
    """Why libOSMesa cannot be used here (asked once per process), or None."""
    if _OSMESA_WHY not in config.stash:
        from shading_lab.gpu.osmesa import unavailable

        config.stash[_OSMESA_WHY] = unavailable()
    return config.stash[_OSMESA_WHY]


def pytest_configure(config):
    """OSMesa policy: on a machine without libOSMesa the suite runs on EGL alone, its OSMesa tests deselected with a
    notice (pytest_collection_modifyitems). A missing libOSMesa is an error instead with SHADING_LAB_REQUIRE_OSMESA=1,
    and on CI (CI=true) wherever the distribution's apt offers libosmesa6: there deselecting would hide a broken
    install (./lab installs it). Decided here, before collection, in the main process and each xdist worker alike."""
    config.addinivalue_line("markers", "osmesa: needs libOSMesa; deselected, with a notice, where it is missing")
    ci = on_ci()
    if ci:
        config.option.reportchars = "fEsxX"
    missing = _osmesa_missing(config)
    if missing is None:
        return
    if os.environ.get(REQUIRE_OSMESA):
        raise pytest.UsageError(f"{REQUIRE_OSMESA} is set but OSMesa cannot be used: {missing}")
    candidate = apt_candidate(OSMESA_PACKAGE) if ci else None
    if candidate is not None:
        raise pytest.UsageError(
            f"CI is set and this distribution's apt offers {OSMESA_PACKAGE} {candidate}, but OSMesa cannot be used "
            f"({missing}), so the tests that need it would be deselected. Install it (./lab does: apt-get install "
            f"{OSMESA_PACKAGE}) or find why it does not load; on CI the OSMesa tests are deselected only where the "
            f"distribution has no {OSMESA_PACKAGE} (Mesa 25.1 removed it).")


def pytest_collection_modifyitems(config, items):
    """Where libOSMesa is missing (and pytest_configure allowed it), the tests that need it are deselected (counted
    in pytest's last line) and the reason is printed in the header and the summary. Then the window tests are
    marked slow too, and the modules that hold slow tests go first (support.ordering)."""
    missing = _osmesa_missing(config)
    if missing is not None:
        dropped = [item for item in items if _needs_osmesa(item)]
        if dropped:
            items[:] = [item for item in items if not _needs_osmesa(item)]
            config.hook.pytest_deselected(items=dropped)
        config.stash[_OSMESA_MISSING] = (missing, len(dropped))
    for item in items:
        if item.get_closest_marker("window") is not None:
            item.add_marker(pytest.mark.slow)
    items[:] = slow_modules_first(items)


def pytest_sessionfinish(session):
    """An xdist worker hands its OSMesa notice to the main process, which prints the summary."""
    workeroutput = getattr(session.config, "workeroutput", None)
    if workeroutput is not None and _OSMESA_MISSING in session.config.stash:
        workeroutput["osmesa_missing"] = session.config.stash[_OSMESA_MISSING]


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error):
    notice = getattr(node, "workeroutput", {}).get("osmesa_missing")
    if notice is not None:
        node.config.stash[_OSMESA_MISSING] = tuple(notice)


def pytest_report_collectionfinish(config, start_path, items):
    if _OSMESA_MISSING in config.stash:
        missing, count = config.stash[_OSMESA_MISSING]
        return f"OSMesa is not available ({missing}): {count} tests that need it are deselected; the rest run on EGL"
    return None


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    if _OSMESA_MISSING in config.stash:
        missing, count = config.stash[_OSMESA_MISSING]
        terminalreporter.write_sep("=", f"OSMesa not available: {count} tests deselected ({missing})", yellow=True)
