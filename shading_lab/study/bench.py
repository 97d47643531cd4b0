"""`shading-lab bench`: the lab's per-frame cost per mode against a bare moderngl baseline, and cold start.

Per mode, the lab's `Renderer` (float32 RGBA target, `read()` into a float32 (H, W, 3) array, row 0 at
the top) and the bare program (`study.bare`) draw the same draw list in the same process and
context, frame by frame in turn, so the machine's noise falls on both alike. The bare program runs
twice: into an RGBA8 target read back as raw bytes (the fastest way to get the image: the baseline of
the issue's target) and into a float32 target read back raw (the same pixels the lab keeps, to separate
the cost of float32 from the cost of the lab's plumbing). Cold start runs `shading-lab render` as a
fresh process and times it until it exits with the PNG written, in turn with a bare moderngl script that draws
the same picture (`bare_cold.py`) and with `python -c pass`.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..draw_list import prepare
from ..modes import names as mode_names
from ..paths import DEFAULT_SCENE, SHADER_DIR
from ..scene import Scene
from ..metrics import Timing, displayed
from .scenes import builtin_scene

TARGET_RATIO = 1.15
TARGET_COLD_RATIO = 1.2
"""`render`'s cold start against the bare moderngl script drawing the same PNG (the median of each)."""
BENCH_SCENES: dict[str, str] = {
    "sphere-330k": "the sphere study scene on an icosphere of 7 subdivisions (327,680 triangles)",
    "teapot": "the Utah teapot (subdivisions 8, 4,032 triangles) under a directional, a point and a spot light",
}

_TEAPOT: dict[str, Any] = {
    "render": {"size": [640, 480], "background": [0.08, 0.09, 0.11]},
    "camera": {"position": [0.0, 1.2, 3.4], "target": [0.0, 0.1, 0.0], "fov_y": 40.0},
    "ambient": {"color": [0.2, 0.2, 0.2]},
    "lights": [
        {"type": "directional", "direction": [-0.4, -0.7, -0.6], "color": [0.9, 0.3, 0.3]},
        {"type": "point", "position": [1.5, 1.5, 1.5], "color": [0.3, 0.9, 0.3], "attenuation": [1.0, 0.1, 0.05]},
        {"type": "spot", "position": [-1.5, 2.0, 1.0], "direction": [0.6, -0.8, -0.4], "cutoff": 30.0,
         "exponent": 4.0, "color": [0.3, 0.4, 1.0]},
    ],
    "objects": [{"primitive": "teapot", "subdivisions": 8,
                 "material": {"ka": [0.3, 0.3, 0.3], "kd": [0.7, 0.7, 0.7], "ks": [0.5, 0.5, 0.5], "shininess": 30.0}}],
}


def bench_scene(text: str) -> tuple[str, Scene]:
    """A scene file, or one of BENCH_SCENES (or a built-in study scene) when no such file exists."""
    from ..scene import load_scene, parse_scene
    from .scenes import BUILTIN, at_level

    path = Path(text)
    if path.is_file() or text not in (*BENCH_SCENES, *BUILTIN):
        return path.stem, load_scene(path)
    if text == "teapot":
        return text, parse_scene(_TEAPOT, Path("<built-in scene teapot>"))
    if text == "sphere-330k":
        return text, at_level(builtin_scene("sphere"), 7)
    return text, builtin_scene(text)


VARIANTS: tuple[tuple[str, str], ...] = (
    ("lab", "the lab's Renderer as `render -o x.png` uses it: RGBA8 target, read_rgb8() into uint8 (H, W, 3), row 0 on top"),
    ("lab-f32", "the lab's Renderer as NPY, compare and the studies use it: float32 target, read() into float32 (H, W, 3)"),
    ("bare", "minimal moderngl program, same triangles, plain uniforms, RGBA8 target read back raw: the baseline"),
    ("bare-f32", "the same bare program into a float32 RGBA target, read back raw"),
)


@dataclass(frozen=True)
class ModeBench:
    """One mode's timings per variant (render = draw + finish; read = read-back) and how far the images agree."""

    mode: str
    render: dict[str, Timing]
    read: dict[str, Timing]
    total: dict[str, Timing]
    image_max_diff_8bit: float
    rgba8_max_levels: int

    def ratio(self, variant: str = "lab") -> float:
        return self.total[variant].median / self.total["bare"].median


def bench_modes(scene: Scene, size: tuple[int, int], frames: int, warmup: int = 5, backend: str = "auto",
                modes: tuple[str, ...] | None = None, renderer: Any = None,
                shader_dir: Path = SHADER_DIR) -> tuple[list[ModeBench], str, int, bool]:
    """Time every mode (default: every registered one with a bare baseline), every variant drawn in turn
    within each frame; renderer string, triangles, culling.

    The bench makes its own `Renderer` (from `shader_dir`) unless given one (the bare programs share its context).
    """
    from contextlib import nullcontext

    from ..gpu.renderer import Renderer
    from .bare import BARE_MODES, BareRenderer

    out = []
    with (nullcontext(renderer) if renderer is not None else Renderer(backend=backend, shader_dir=shader_dir)) as renderer:
        ctx = renderer.ctx
        renderer.make_current()
        lab8 = Renderer(ctx=ctx, target="rgba8", shader_dir=renderer.shader_dir)
        triangles, culled = 0, False
        try:
            for mode in modes or tuple(m for m in mode_names() if m in BARE_MODES):
                draw_list = prepare(scene, mode=mode, size=size)
                triangles = sum(i.mesh.triangle_count for i in draw_list.items)
                culled = all(i.cull_back for i in draw_list.items)
                bare = BareRenderer(ctx, draw_list, "f1")
                bare32 = BareRenderer(ctx, draw_list, "f4")
                steps = {
                    "lab": (lambda: lab8.draw(draw_list), lab8.read_rgb8),
                    "lab-f32": (lambda: renderer.draw(draw_list), renderer.read),
                    "bare": (bare.draw, bare.read),
                    "bare-f32": (bare32.draw, bare32.read),
                }
                try:
                    out.append(_time_mode(ctx, mode, steps, frames, warmup, scene, bare, bare32))
                finally:
                    bare.release()
                    bare32.release()
        finally:
            lab8.release()
        renderer_string = renderer.renderer_string
    return out, renderer_string, triangles, culled


def _time_mode(ctx: Any, mode: str, steps: dict[str, tuple[Callable[[], Any], Callable[[], Any]]], frames: int,
               warmup: int, scene: Scene, bare: Any, bare32: Any) -> ModeBench:
    render: dict[str, list[float]] = {k: [] for k in steps}
    read: dict[str, list[float]] = {k: [] for k in steps}
    clock = time.perf_counter
    lab_image = lab_png = None
    for i in range(warmup + frames):
        for name, (draw, read_back) in steps.items():
            t0 = clock()
            draw()
            ctx.finish()
            t1 = clock()
            data = read_back()
            t2 = clock()
            if name == "lab-f32":
                lab_image = data
            elif name == "lab":
                lab_png = data
            if i >= warmup:
                render[name].append(t1 - t0)
                read[name].append(t2 - t1)
    gamma = scene.render.gamma
    diff = float(np.abs(displayed(lab_image, gamma) - displayed(bare32.image(), gamma)).max()) * 255
    levels = int(np.abs(lab_png.astype(int) - np.round(bare.image() * 255).astype(int)).max())
    return ModeBench(mode, {k: Timing.of(v) for k, v in render.items()}, {k: Timing.of(v) for k, v in read.items()},
                     {k: Timing.of([a + b for a, b in zip(render[k], read[k])]) for k in steps}, diff, levels)


def _command() -> list[str]:
    script = Path(sys.executable).with_name("shading-lab")
    return [str(script)] if script.is_file() else [sys.executable, "-m", "shading_lab.cli"]


def _wall(argv: list[str], env: dict[str, str] | None = None) -> float:
    t0 = time.perf_counter()
    done = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env)
    seconds = time.perf_counter() - t0
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(argv)} failed ({done.returncode}): {done.stderr.strip()}")
    return seconds


def bare_cold_spec(scene: Scene, size: tuple[int, int]) -> dict[str, Any]:
    """What `bare_cold.py` needs to draw `scene` as `render` does, from the lab's draw list (computed here, outside
    the timed runs): one icosphere under directional lights, in Phong mode with the Phong specular, no gamma."""
    draw_list = prepare(scene, size=size)
    obj = scene.objects[0] if len(scene.objects) == 1 else None
    if (obj is None or obj.primitive != "icosphere" or draw_list.mode != "phong" or draw_list.features.blinn
            or scene.render.gamma is not None or {l.type for l in draw_list.lights} != {"directional"}
            or obj.normals != "average" or not draw_list.items[0].cull_back):
        raise ValueError("the bare cold-start script draws one culled icosphere (average normals) under directional "
                         "lights in Phong mode without gamma; this scene is something else")
    item, params = draw_list.items[0], dict(obj.params)
    m = item.material
    return {"size": list(size), "subdivisions": int(params.get("subdivisions", 3)),
            "radius": float(params.get("radius", 1.0)), "background": list(scene.render.background),
            "mvp": (draw_list.projection @ item.modelview).T.tolist(), "modelview": item.modelview.T.tolist(),
            "nmat": item.normal_matrix.T.tolist(), "ka": list(m.ka), "kd": list(m.kd), "ks": list(m.ks),
            "shininess": float(m.shininess), "ambient": draw_list.ambient.tolist(),
            "dir_to": [l.to_light.tolist() for l in draw_list.lights],
            "dir_color": [l.color.tolist() for l in draw_list.lights]}


@dataclass(frozen=True)
class ColdStart:
    """Wall times (ms) from process start to PNG written, the runs alternated; how far apart the two PNGs are."""

    render: Timing
    bare: Timing
    bare_named: Timing
    python: Timing
    max_levels: int

    @property
    def ratio(self) -> float:
        return self.render.median / self.bare.median

    @property
    def ratio_named(self) -> float:
        """Against the bare script that opens EGL as the lab does (its libraries named, no `ldconfig` lookups, and
        glcontext's EGL module called directly, without the wrapper that imports ctypes.util): the lab's own cost,
        without the start-up savings the lab makes that a plain script does not."""
        return self.render.median / self.bare_named.median


def cold_start(runs: int, scene: Path = DEFAULT_SCENE, size: tuple[int, int] = (640, 480),
               shader_dir: Path = SHADER_DIR) -> ColdStart:
    """`shading-lab render SCENE --size WxH -o x.png`, the bare moderngl script (`bare_cold.py`) drawing the same
    picture, and `python -c pass`, each a fresh process, in turn `runs` times after one untimed run of each.

    The processes may write Python's bytecode cache (PYTHONDONTWRITEBYTECODE is left out of their environment), so
    the timed runs start as an installed lab does, from compiled modules: the untimed run compiles them."""
    import json

    from PIL import Image

    from ..scene import load_scene

    spec = bare_cold_spec(load_scene(scene), size)
    with tempfile.TemporaryDirectory() as tmp:
        lab_png, bare_png, named_png = Path(tmp) / "lab.png", Path(tmp) / "bare.png", Path(tmp) / "named.png"
        lab = _command() + ["render", str(scene), "--size", f"{size[0]}x{size[1]}", "-o", str(lab_png)]
        if shader_dir != SHADER_DIR:
            lab += ["--shaders", str(shader_dir)]
        script = str(Path(__file__).with_name("bare_cold.py"))
        bare = [sys.executable, "-P", script, json.dumps(spec), str(bare_png)]
        named = [sys.executable, "-P", script, json.dumps({**spec, "named_libraries": True}), str(named_png)]
        python = [sys.executable, "-c", "pass"]
        env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
        _wall(lab, env), _wall(bare, env), _wall(named, env)
        times: dict[str, list[float]] = {"render": [], "bare": [], "bare_named": [], "python": []}
        for _ in range(runs):
            for key, argv, png in (("bare", bare, bare_png), ("render", lab, lab_png),
                                   ("bare_named", named, named_png), ("python", python, None)):
                if png is not None:
                    png.unlink(missing_ok=True)
                times[key].append(_wall(argv, env))
                if png is not None and not png.is_file():
                    raise RuntimeError(f"{' '.join(argv)} exited without writing {png}")
        levels = int(np.abs(np.asarray(Image.open(lab_png), int) - np.asarray(Image.open(bare_png), int)).max())
    return ColdStart(*(Timing.of(times[k]) for k in ("render", "bare", "bare_named", "python")), levels)


def report(name: str, scene: Scene, size: tuple[int, int], frames: int, cold_runs: int, backend: str,
           shader_dir: Path = SHADER_DIR) -> str:
    """Run the bench (the lab's programs from `shader_dir`) and format it for the terminal."""
    results, renderer_string, triangles, culled = bench_modes(scene, size, frames, backend=backend,
                                                              shader_dir=shader_dir)
    lines = [
        f"bench: {name}, {triangles:,} triangles, back-face culling {'on' if culled else 'off'}, "
        f"{size[0]}x{size[1]}, {frames} frames after warm-up, the four programs drawn in turn in every frame",
        f"renderer: {renderer_string}; {os.cpu_count()} CPUs"
        + (f", load average {', '.join(f'{x:.2f}' for x in os.getloadavg())}" if hasattr(os, "getloadavg") else ""),
    ]
    lines += [f"  {k:10} {v}" for k, v in VARIANTS]
    lines += ["", f"{'mode':8} {'program':10} {'render ms median [min–max]':>28} {'read ms':>8} {'total ms':>9} "
                  f"{'× bare':>7}"]
    for r in results:
        for i, (k, _) in enumerate(VARIANTS):
            lines.append(f"{r.mode if i == 0 else '':8} {k:10} {str(r.render[k]):>28} {r.read[k].median:8.2f} "
                         f"{r.total[k].median:9.2f} {r.ratio(k):6.2f}×")
        lines.append(f"{'':8} image: max |lab − bare-f32| = {r.image_max_diff_8bit:.3f} (8-bit units); "
                     f"lab PNG values vs bare RGBA8: at most {r.rgba8_max_levels} level(s) apart")
    worst = max(results, key=lambda r: r.ratio())
    lines += ["", f"target lab/bare ≤ {TARGET_RATIO}× (total per frame): "
              + ("met in every mode" if worst.ratio() <= TARGET_RATIO else
                 f"missed; worst {worst.mode} at {worst.ratio():.2f}× "
                 f"(lab-f32 in that mode: {worst.ratio('lab-f32'):.2f}×)")]
    if cold_runs > 0:
        cold = cold_start(cold_runs, shader_dir=shader_dir)
        seconds = {k: (t.median * 1e-3, t.min * 1e-3, t.max * 1e-3)
                   for k, t in (("render", cold.render), ("bare", cold.bare), ("bare_named", cold.bare_named),
                                ("python", cold.python))}
        verdict = "met" if cold.ratio <= TARGET_COLD_RATIO else "missed"
        verdict_named = "met" if cold.ratio_named <= TARGET_COLD_RATIO else "missed"
        lines += ["", f"cold start, {cold_runs} runs of each in turn, process start to PNG written "
                      f"({DEFAULT_SCENE.name} at 640x480; median [min–max]):",
                  "  shading-lab render        {:.3f} s [{:.3f}–{:.3f}]".format(*seconds["render"]),
                  "  bare moderngl script      {:.3f} s [{:.3f}–{:.3f}]".format(*seconds["bare"])
                  + f"  (study/bare_cold.py; its PNG at most {cold.max_levels} level(s) from render's)",
                  "  bare, EGL as the lab      {:.3f} s [{:.3f}–{:.3f}]".format(*seconds["bare_named"])
                  + "  (the same, opening EGL as the lab does: libraries named, no glcontext wrapper)",
                  "  python -c pass            {:.3f} s [{:.3f}–{:.3f}]".format(*seconds["python"])
                  + "  (interpreter start)",
                  f"  render / bare = {cold.ratio:.2f}×  (target ≤ {TARGET_COLD_RATIO}×: {verdict}); "
                  f"render / bare opening EGL as the lab = {cold.ratio_named:.2f}× ({verdict_named})"]
    return "\n".join(lines)
