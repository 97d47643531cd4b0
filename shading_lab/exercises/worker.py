"""The grading child process: renders one composed shader folder, request by request, and nothing else.

    python -m shading_lab.exercises.worker SHADER_DIR OUT_DIR MEMORY_BYTES PARENT_PID

It limits its own address space (RLIMIT_AS) and core dumps before it loads the GL driver, answers
{"ready": renderer string, "t": its time.monotonic()} on stdout, then reads one JSON request per line on stdin
({"scene", "mode", "size", "terms", "out"}, and "shaders" to render from another folder: the mutants of an
exercise share one child, each folder with a renderer of its own on the one GL context), renders it on the GPU
with `compare.gpu_pass` and writes OUT_DIR/<out>.arrays (`arrays.save_arrays`: float32 image, bool coverage),
answering {"status": "ok" | "compile error" | "refused", "message", "seconds", "t"} ("t": when it answered, on
the machine's monotonic clock, which the parent shares). The submission is GLSL only: nothing it
holds is run as Python. The parent (`sandbox.Worker`) enforces the wall-clock limit and kills the process group.
"""

from __future__ import annotations

import json
import os
import resource
import signal
import sys
import time
from pathlib import Path


PR_SET_PDEATHSIG = 1


def _die_with_parent(parent: int) -> None:
    """Linux: SIGKILL when the grader dies, even by SIGKILL itself (a new session is out of reach of its Ctrl-C)."""
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):
        return
    if os.getppid() != parent:  # the grader died before the signal was asked for
        os._exit(1)


def _limit_memory(limit: int) -> None:
    if limit > 0:
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


_PROTOCOL = sys.stdout


def _answer(payload: dict) -> None:
    _PROTOCOL.write(json.dumps(payload) + "\n")
    _PROTOCOL.flush()


def _keep_protocol_apart() -> None:
    """Answers go to a private copy of stdout; fd 1 itself goes to stderr, so nothing a driver or library prints
    can be mistaken for an answer."""
    global _PROTOCOL
    _PROTOCOL = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)
    sys.stdout = sys.stderr


def _serve(shader_dir: Path, out_dir: Path) -> None:
    import numpy as np

    from ..compare import gpu_pass
    from ..errors import LabError, ShaderError
    from ..draw_list import prepare
    from ..gpu.renderer import Renderer
    from ..scene import load_scene
    from .arrays import SUFFIX, save_arrays

    scenes: dict[str, object] = {}
    with Renderer(shader_dir=shader_dir) as first:
        renderers = {shader_dir: first}
        _answer({"ready": first.renderer_string, "t": time.monotonic()})
        for line in sys.stdin:
            request = json.loads(line)
            start = time.perf_counter()
            try:
                folder = Path(request["shaders"]) if request.get("shaders") else shader_dir
                renderer = renderers.get(folder)
                if renderer is None:
                    renderer = renderers[folder] = Renderer(ctx=first.ctx, resources=first.resources,
                                                            shader_dir=folder)
                scene = scenes.get(request["scene"])
                if scene is None:
                    scene = scenes[request["scene"]] = load_scene(request["scene"])
                if request.get("terms") is not None:
                    scene = scene.with_render(terms=tuple(request["terms"]))
                draw_list = prepare(scene, mode=request["mode"], size=tuple(request["size"]))
                image, coverage, _ = gpu_pass(renderer, draw_list)
            except ShaderError as exc:
                _answer({"status": "compile error", "message": str(exc), "t": time.monotonic()})
                continue
            except LabError as exc:
                _answer({"status": "refused", "message": str(exc), "t": time.monotonic()})
                continue
            image = np.nan_to_num(np.asarray(image, np.float32), nan=0.0, posinf=0.0, neginf=0.0)
            save_arrays(out_dir / f"{request['out']}{SUFFIX}", image=image, coverage=coverage)
            _answer({"status": "ok", "seconds": time.perf_counter() - start, "t": time.monotonic()})


def main(argv: list[str]) -> int:
    shader_dir, out_dir, memory, parent = Path(argv[0]), Path(argv[1]), int(argv[2]), int(argv[3])
    _die_with_parent(parent)
    _keep_protocol_apart()
    _limit_memory(memory)
    _serve(shader_dir, out_dir)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
