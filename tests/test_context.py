"""The context layer in hostile environments: OSMesa missing, drivers that crash, a process forked after the driver
started. Each case runs in a subprocess with a timeout, so that a crash or a hang fails the test, not the suite."""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

ROOT = Path(__file__).resolve().parent.parent
SCENE = ROOT / "scenes" / "default.toml"
NO_OSMESA = {"SHADING_LAB_LIBOSMESA": "/nonexistent/libOSMesa.so.8"}


def _render(tmp_path: Path, backend: str, env: dict[str, str], timeout: float = 180) -> subprocess.CompletedProcess:
    out = tmp_path / "out.png"
    return subprocess.run([sys.executable, "-m", "shading_lab.cli", "render", str(SCENE), "--size", "64x48",
                           "--backend", backend, "-o", str(out)], cwd=tmp_path, env={**os.environ, **env},
                          capture_output=True, text=True, timeout=timeout)


def _one_paragraph_error(result: subprocess.CompletedProcess) -> str:
    """The error paragraph of a failed command (Mesa's own warnings on stderr come before it), flattened."""
    assert result.returncode == 2, f"exit {result.returncode}\n{result.stderr}"
    assert "Traceback" not in result.stderr, result.stderr
    lines = result.stderr.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("shading-lab: error: "))
    paragraph = lines[start:]
    assert all(line.strip() for line in paragraph), f"not one paragraph:\n{result.stderr}"
    return " ".join(" ".join(paragraph).split())


# -- OSMesa through moderngl's public API, and optional ------------------------------------------------------------

def test_the_osmesa_context_is_built_without_moderngl_internals():
    """moderngl's private `mgl` module and hand-filled `Context` fields break with any moderngl release; the GPU
    layer may use only public calls (`moderngl.create_context(context=loader)`) and the objects they return."""
    for path in sorted((ROOT / "shading_lab" / "gpu").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("moderngl"):
                assert all(alias.name != "mgl" for alias in node.names), f"{path.name}: imports moderngl.mgl"
            if isinstance(node, ast.Attribute):
                assert node.attr not in ("mgl", "__new__"), f"{path.name}, line {node.lineno}: .{node.attr}"
                if isinstance(node.ctx, ast.Store) and node.attr.startswith("_"):
                    owner = node.value.id if isinstance(node.value, ast.Name) else None
                    assert owner == "self", f"{path.name}, line {node.lineno}: sets another object's .{node.attr}"


@pytest.mark.osmesa
def test_an_osmesa_context_is_a_moderngl_context_on_llvmpipe():
    from shading_lab.gpu.context import create_context

    ctx, backend = create_context("osmesa")
    try:
        assert backend == "osmesa" and ctx.version_code >= 330
        assert "llvmpipe" in ctx.info["GL_RENDERER"] or "softpipe" in ctx.info["GL_RENDERER"]
    finally:
        ctx.release()


def test_without_libosmesa_backend_osmesa_says_why_and_auto_renders_on_egl(tmp_path: Path):
    """A Mesa of 25.1 or later has no OSMesa: `--backend osmesa` explains it in one paragraph (exit 2), and the
    default backend renders on EGL as if OSMesa had never existed."""
    refused = _render(tmp_path, "osmesa", NO_OSMESA)
    text = _one_paragraph_error(refused)
    for expected in ("no headless OpenGL 3.3 core context could be created with OSMesa",
                     "libOSMesa could not be loaded", "apt-get install libosmesa6",
                     "Mesa 25.1 removed OSMesa", "--backend egl"):
        assert expected in text, f"{expected!r} not in: {text}"
    assert not (tmp_path / "out.png").exists()

    rendered = _render(tmp_path, "auto", NO_OSMESA)
    assert rendered.returncode == 0, rendered.stderr
    pixels = np.asarray(Image.open(tmp_path / "out.png"))
    assert pixels.shape == (48, 64, 3) and pixels[24, 32].sum() > 100, "the sphere is drawn in the middle"


@pytest.mark.slow
def test_a_machine_without_libosmesa_runs_the_suite_on_egl_and_says_so(tmp_path: Path):
    """The `renderer` fixture's osmesa half (and every test marked `osmesa`) is deselected with a notice; the egl
    half still runs and passes (a machine that is not CI: there the policy refuses where apt has libosmesa6)."""
    env = {k: v for k, v in os.environ.items() if k != "CI"} | NO_OSMESA
    result = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                             "tests/test_extreme_inputs.py::test_flat_shading_keeps_its_normal_on_enormous_triangles",
                             "tests/test_modes.py::test_backends_render_identical_images"],
                            cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "OSMesa is not available (libOSMesa could not be loaded" in result.stdout, result.stdout
    assert "2 tests that need it are deselected" in result.stdout, result.stdout
    assert "1 passed, 2 deselected" in result.stdout, result.stdout

    required = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                               "tests/test_modes.py::test_backends_render_identical_images"],
                              cwd=ROOT, env={**env, "SHADING_LAB_REQUIRE_OSMESA": "1"},
                              capture_output=True, text=True, timeout=300)
    assert required.returncode != 0 and "SHADING_LAB_REQUIRE_OSMESA is set" in required.stderr + required.stdout


# -- drivers that crash instead of failing --------------------------------------------------------------------------

# docs/errors.md E51 (GALLIUM_DRIVER=zink, --backend osmesa) and E52 (MESA_GLSL_VERSION_OVERRIDE=100, --backend
# osmesa) are tested in test_cli_errors.py; these are the other members of the class found.
CRASHING = {
    # OSMesa has only llvmpipe and softpipe; any other Gallium driver name segfaults in OSMesaCreateContextAttribs
    # (EGL fails cleanly first, so `auto` reaches the crash)
    "gallium-typo-auto": ({"GALLIUM_DRIVER": "no_such_driver"}, "auto", "GALLIUM_DRIVER=no_such_driver"),
    "gallium-swr-osmesa": ({"GALLIUM_DRIVER": "swr"}, "osmesa", "GALLIUM_DRIVER=swr"),
    # virpipe needs a virgl render server; without one it aborts inside eglInitialize
    "gallium-virpipe-egl": ({"GALLIUM_DRIVER": "virpipe"}, "egl", "GALLIUM_DRIVER=virpipe"),
}


@pytest.mark.osmesa
@pytest.mark.parametrize("case", sorted(CRASHING))
def test_a_driver_that_crashes_gives_the_no_opengl_message_instead_of_killing_the_process(case: str,
                                                                                          tmp_path: Path):
    """Without the probe these exit 139 (SIGSEGV), 136 (SIGFPE) or 134 (abort) with no word."""
    env, backend, setting = CRASHING[case]
    text = _one_paragraph_error(_render(tmp_path, backend, env))
    assert "no headless OpenGL 3.3 core context could be created" in text, text
    assert "crashed the driver" in text and "tried in a child process" in text, text
    assert setting in text, text
    if "GALLIUM_DRIVER" in setting:
        assert "unset GALLIUM_DRIVER, or set it to llvmpipe" in text, text
    assert not (tmp_path / "out.png").exists()


@pytest.mark.parametrize("backend", ["egl", "osmesa"])
def test_a_vector_width_that_corrupts_llvmpipe_is_refused_before_any_driver_starts(backend: str, tmp_path: Path):
    """LP_NATIVE_VECTOR_WIDTH below 32 bits ends in SIGFPE or heap corruption ("corrupted double-linked list"),
    sometimes only after the probe's triangle, so it is refused without trying."""
    text = _one_paragraph_error(_render(tmp_path, backend, {"LP_NATIVE_VECTOR_WIDTH": "7"}))
    assert "LP_NATIVE_VECTOR_WIDTH=7 is narrower than one 32-bit float" in text, text
    assert "unset LP_NATIVE_VECTOR_WIDTH, or set it to 128 or 256" in text, text


@pytest.mark.parametrize("env", [{"LIBGL_ALWAYS_SOFTWARE": "1"}, {"EGL_PLATFORM": "wayland"},
                                 pytest.param({"MESA_LOADER_DRIVER_OVERRIDE": "zink"}, marks=pytest.mark.osmesa),
                                 {"GALLIUM_DRIVER": "llvmpipe"}],
                         ids=lambda env: "-".join(env))
def test_driver_settings_that_do_not_crash_still_render(env: dict[str, str], tmp_path: Path):
    """The same family of settings, where Mesa copes (the driver exists, or EGL fails cleanly and OSMesa takes
    over, as with MESA_LOADER_DRIVER_OVERRIDE=zink): the probe lets them by."""
    result = _render(tmp_path, "auto", env)
    assert result.returncode == 0, result.stderr
    assert np.asarray(Image.open(tmp_path / "out.png"))[24, 32].sum() > 100


def test_the_normal_egl_path_starts_no_probe(monkeypatch: pytest.MonkeyPatch):
    """The child process costs a Python start-up; without driver settings (or with LP_NUM_THREADS alone) EGL must
    not pay it."""
    from shading_lab.gpu import context, crash_probe

    for name in list(os.environ):
        if name in crash_probe.DRIVER_SETTINGS or name.startswith(crash_probe.DRIVER_SETTING_PREFIXES):
            monkeypatch.delenv(name)
    called = []
    monkeypatch.setattr(crash_probe, "crash_in_child", lambda backend: called.append(backend))
    ctx, backend = context.create_context("egl")
    ctx.release()
    assert backend == "egl" and called == []
    monkeypatch.setenv("LP_NUM_THREADS", "1")  # llvmpipe's thread count: set by the suite's workers, and harmless
    context.create_context("egl")[0].release()
    assert called == []
    monkeypatch.setenv("GALLIUM_DRIVER", "llvmpipe")
    ctx, _ = context.create_context("egl")
    ctx.release()
    assert called == ["egl"]


def test_egl_names_its_libraries_so_glcontext_runs_no_ldconfig(monkeypatch: pytest.MonkeyPatch):
    """glcontext finds libEGL and libGL with `ctypes.util.find_library`, which runs `ldconfig -p` twice (tens of ms
    of every cold start); the lab names the sonames the loader opens, and leaves the lookup to glcontext where one
    does not open."""
    import ctypes.util

    from shading_lab.gpu import context

    for name in ("GLCONTEXT_LINUX_LIBEGL", "GLCONTEXT_LINUX_LIBGL"):
        monkeypatch.delenv(name, raising=False)
    looked_up = []
    real = ctypes.util.find_library
    monkeypatch.setattr(ctypes.util, "find_library", lambda name: looked_up.append(name) or real(name))
    assert context._egl_libraries() == {"libgl": "libGL.so.1", "libegl": "libEGL.so.1"}
    context.open_context("egl").release()
    assert looked_up == []
    monkeypatch.setitem(context.EGL_SONAMES, "libegl", "libEGL-not-here.so.9")
    assert context._egl_libraries() == {}
    context.open_context("egl").release()
    assert sorted(looked_up) == ["EGL", "GL"]


# -- fork -----------------------------------------------------------------------------------------------------------

FORK_SCRIPT = r"""
import json, multiprocessing as mp, sys
import shading_lab
from shading_lab.scene import load_scene

SCENE = load_scene(sys.argv[1])
SIZE = (32, 24)


def fresh():
    return shading_lab.render(SCENE, size=SIZE)


def inherited():
    return PARENT.render(SCENE, size=SIZE)


def outcome(pool, job, timeout):
    try:
        return {"image": pool.apply_async(job).get(timeout=timeout).tolist()}
    except mp.TimeoutError:
        return {"hang": True}
    except Exception as exc:
        return {"error": type(exc).__name__, "message": str(exc)}


if __name__ == "__main__":
    PARENT = shading_lab.Renderer(backend="egl")
    expected = PARENT.render(SCENE, size=SIZE)
    result = {"expected": expected.tolist()}
    for method, job in (("fork", fresh), ("fork", inherited), ("spawn", fresh)):
        pool = mp.get_context(method).Pool(1)
        result[f"{method}-{job.__name__}"] = outcome(pool, job, float(sys.argv[2]))
        pool.terminate()
        pool.join()
    print(json.dumps(result))
"""


def test_a_renderer_across_fork_raises_a_clear_error_and_spawn_works(tmp_path: Path):
    """Without the check a forked child hangs forever in `shading_lab.render` (Mesa's threads stay in the parent);
    here each job has a timeout, and so does the whole script."""
    script = tmp_path / "fork_workers.py"
    script.write_text(FORK_SCRIPT)
    done = subprocess.run([sys.executable, str(script), str(SCENE), "60"], cwd=tmp_path, capture_output=True,
                          text=True, timeout=400)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout.splitlines()[-1])
    for job in ("fork-fresh", "fork-inherited"):
        assert "hang" not in result[job], f"{job}: the forked child hung"
        assert result[job].get("error") == "ForkError", result[job]
        message = result[job]["message"]
        assert "fork" in message and "'spawn' or 'forkserver'" in message and "in each worker" in message, message
        assert "\n" not in message
    assert np.array_equal(np.array(result["spawn-fresh"]["image"], np.float32),
                          np.array(result["expected"], np.float32)), "a spawned worker renders what the parent does"


def test_a_fork_after_one_backend_started_leaves_the_other_backend_usable(monkeypatch: pytest.MonkeyPatch):
    """Only the backend whose driver started in the parent is refused: each has its own driver instance."""
    from shading_lab.errors import ForkError
    from shading_lab.gpu import context

    parent = os.getpid() + 1_000_000  # a pid that is not this process: as if the driver started before a fork
    monkeypatch.setattr(context, "_DRIVER_STARTED_IN", {"osmesa": parent})
    with pytest.raises(ForkError, match="forked from process"):
        context.create_context("osmesa")
    ctx, backend = context.create_context("auto")
    ctx.release()
    assert backend == "egl"
