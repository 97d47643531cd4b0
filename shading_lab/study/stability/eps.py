"""eps, the relative error of s = e·r (or n·h) in float32, measured two ways: a fragment probe that runs the
lighting include's own `direct_term` on exact unit vectors, and specular-only renders of smooth lit cases.
The bound's EPS_S (shading_lab/numerics.py) is the largest of these rounded up (docs/numerics.md)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ...draw_list import prepare
from ...features import Features
from ...gpu.target import ImageTexture, RenderTarget
from ...modes import lit_names
from ...modes import mode as mode_entry
from ...numerics import expected, specular_only
from ...reference.lighting import safe_pow, specular_cosine
from ...scene import Scene
from .catalogue import SPECULARS, Case
from .evaluate import gpu_image

POW_EXPONENTS: tuple[float, ...] = (0.0, 1.0, 10.0, 100.0, 1e3, 1e4, 1e5, 1e6)
LOBE_FLOOR = 1e-2
"""eps is measured where s^p (or the specular image) is at least this: below, absolute errors dominate."""
LOBE_EXPONENTS: tuple[float, ...] = (1e3, 1e4, 1e5, 1e6)
LOBE_CASES: tuple[str, ...] = ("specular_p1", "hdr", "light_behind_camera", "huge_distance", "tiny", "negative_scale",
                               "scale_1000_to_1", "inside_two_sided", "far_from_origin", "duplicate_vertices",
                               "supplied_normals")
"""Cases whose highlights measure eps in rendered images: smooth, lit surfaces with specular highlights."""
PROBE_SHADERS = {"vertex": "pow_probe.vert", "fragment": "pow_probe.frag"}
"""The probe's program, in the renderer's shader folder (it includes lighting.glsl from there)."""
PROBE_LIT = 1e-3
"""The probe counts only samples with n·l above this: at n·l ≈ 0 float32 may switch the specular term off."""
NO_LIGHTS_BLOCK_BYTES = 16
"""The Lights block of a program without lights: `ambient_light` alone, one vec4 (unused by the probe)."""
LOG_FLOOR = 1e-300
"""ln(gpu/ref) takes max(gpu, LOG_FLOOR): a GPU value flushed to 0 reads as a huge, finite ratio."""


@dataclass(frozen=True)
class PowError:
    """GPU (float32) against float64 for the specular factor at one exponent p.

    `max_abs` is the whole error, against float64 pow of the exact s; `pow_only` the part pow itself makes,
    against float64 pow of the very s (float32, clamped) the GPU raised to the power p.
    """

    p: float
    variant: str
    max_abs: float
    pow_only: float
    s_error: float
    n_dot_l_error: float
    eps: float


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _perpendicular(rng: np.random.Generator, v: np.ndarray) -> np.ndarray:
    t = rng.normal(size=v.shape)
    return _unit(t - np.einsum("ij,ij->i", t, v)[:, None] * v)


def probe_vectors(p: float, variant: str, n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit N, L, V (float64) whose s = e·r (phong) or n·h (blinn) spans the part of the lobe where s^p >= 1e-6."""
    rng = np.random.default_rng(seed)
    s_min = math.exp(math.log(1e-6) / p) if p > 0 else 0.0
    theta = (np.linspace(0.0, 1.0, n) ** 2 * math.acos(s_min))[:, None]
    N = _unit(rng.normal(size=(n, 3)))
    if variant == "phong":
        alpha = rng.uniform(0.05, 1.45, n)[:, None]
        L = np.cos(alpha) * N + np.sin(alpha) * _perpendicular(rng, N)
        R = 2.0 * np.einsum("ij,ij->i", N, L)[:, None] * N - L
        V = np.cos(theta) * R + np.sin(theta) * _perpendicular(rng, R)
    else:
        H = np.cos(theta) * N + np.sin(theta) * _perpendicular(rng, N)
        beta = rng.uniform(0.05, 1.2, n)[:, None]
        t = _perpendicular(rng, H)
        L, V = np.cos(beta) * H + np.sin(beta) * t, np.cos(beta) * H - np.sin(beta) * t
    return N, L, V


def _probe_program(renderer, features: Features):
    from ...shader_source import compose

    sources = {stage: compose(renderer.shader_dir / name, features.defines(), (renderer.shader_dir,))[0]
               for stage, name in PROBE_SHADERS.items()}
    return renderer.ctx.program(vertex_shader=sources["vertex"], fragment_shader=sources["fragment"])


def _probe_draw(renderer, program, target, vao, p: float, vectors: Sequence[np.ndarray], size: int) -> np.ndarray:
    """One probe pass at exponent p: the float32 (direct term, s, n·l) per sample, as float64 rows (sample i is
    the pixel at row i // size from the top, column i % size, in the inputs and the read-back alike)."""
    import moderngl

    from ...shader_abi import LIGHTS_BINDING, OBJECT, OBJECT_BINDING, layout

    ctx = renderer.ctx
    offsets, block_size = layout(OBJECT)
    textures = []
    for unit, (name, data) in enumerate(zip(("probe_n", "probe_l", "probe_v"), vectors)):
        tex = ImageTexture(ctx, (size, size), 3, data.reshape(size, size, 3), dtype="float32")
        textures.append(tex)
        tex.use(unit)
        program[name] = unit
    block = np.zeros(block_size // 4, np.float32)
    block[offsets["material_ks"] // 4:offsets["material_ks"] // 4 + 3] = 1.0
    block[offsets["shininess"] // 4] = p
    object_buffer, lights_buffer = ctx.buffer(block.tobytes()), ctx.buffer(reserve=NO_LIGHTS_BLOCK_BYTES)
    try:
        blocks = (("Object", object_buffer, OBJECT_BINDING), ("Lights", lights_buffer, LIGHTS_BINDING))
        for name, buffer, binding in blocks:
            if name in program:
                program[name].binding = binding
                buffer.bind_to_uniform_block(binding)
        target.clear((0.0, 0.0, 0.0), alpha=0.0, depth=False)
        vao.render(moderngl.TRIANGLE_STRIP, vertices=4)
        return target.read_floats().reshape(-1, 4)[:, :3].astype(np.float64)
    finally:
        for obj in (*textures, object_buffer, lights_buffer):
            obj.release()


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.einsum("ij,ij->i", a, b)


def measure_pow_error(renderer, exponents: Sequence[float] = POW_EXPONENTS, variant: str = "phong",
                      size: int = 64, seed: int = 7) -> list[PowError]:
    """Run the lighting include's `direct_term` (ks = I = 1, no diffuse) on size² (N, L, V) per exponent in a
    fragment program and compare with float64: max |Δ|, the part due to pow alone (float64 pow of the s the GPU
    raised to the power p, which the probe reads from the same `specular_cosine`), the errors of s and n·l, and
    eps = max |ln(gpu/ref)| / p where ref >= LOBE_FLOOR (the relative error of s that would explain the result;
    meaningful once p·eps outweighs absolute errors, p >= 100)."""
    renderer.make_current()
    features = Features(ambient=False, diffuse=False, specular=True, blinn=variant == "blinn")
    program = _probe_program(renderer, features)
    target = RenderTarget(renderer.ctx, (size, size), "float32", depth=None)
    vao = renderer.ctx.vertex_array(program, [])
    out: list[PowError] = []
    try:
        for p in exponents:
            N, L, V = probe_vectors(p, variant, size * size, seed)
            gpu = _probe_draw(renderer, program, target, vao, p, (N, L, V), size)
            n_dot_l = _dot(N, L)
            s_ref = specular_cosine(N, V, L, n_dot_l[:, None], features)
            clear = n_dot_l > PROBE_LIT
            ref, own = safe_pow(s_ref, p), safe_pow(gpu[:, 1], p)
            lit = clear & (ref >= LOBE_FLOOR)
            ratio = np.abs(np.log(np.maximum(gpu[lit, 0], LOG_FLOOR) / ref[lit]))
            out.append(PowError(
                p=float(p), variant=variant,
                max_abs=float(np.abs(gpu[clear, 0] - ref[clear]).max()),
                pow_only=float(np.abs(gpu[clear, 0] - own[clear]).max()),
                s_error=float(np.abs(gpu[clear, 1] - s_ref[clear]).max()),
                n_dot_l_error=float(np.abs(gpu[:, 2] - n_dot_l).max()),
                eps=float(ratio.max() / p) if p > 0 and ratio.size else 0.0,
            ))
    finally:
        vao.release()
        target.release()
        program.release()
    return out


def with_exponent(scene: Scene, p: float) -> Scene:
    """The scene with every material's Phong exponent set to p."""
    objects = tuple(dataclasses.replace(o, material=dataclasses.replace(o.material, shininess=p))
                    for o in scene.objects)
    return dataclasses.replace(scene, objects=objects)


def measure_rendered_eps(renderer, cases: Sequence[Case], exponents: Sequence[float] = LOBE_EXPONENTS,
                         modes: Sequence[str] | None = None,
                         speculars: Sequence[str] = SPECULARS) -> dict[tuple[str, str], tuple[float, str, float]]:
    """eps = max |ln(GPU/reference)| / p of specular-only images, per (mode, variant): the relative error of s
    the whole float32 pipeline makes (interpolation included). Pixels where the specular image is below
    LOBE_FLOOR, Gouraud pixels clamped at 1, and pixels the conditioning term marks are left out.
    Returns (eps, case, p) of the worst pixel per (mode, variant); by default for the modes whose lighting
    is interpolated or evaluated per pixel (Gouraud and Phong)."""
    modes = modes or [m for m in lit_names() if mode_entry(m).evaluated_at in ("vertex", "pixel")]
    worst: dict[tuple[str, str], tuple[float, str, float]] = {}
    for case in cases:
        for p in exponents:
            scene = with_exponent(case.scene, p)
            for mode in modes:
                for specular in speculars:
                    draw_list = specular_only(prepare(scene, mode=mode, specular=specular))
                    exp = expected(draw_list)
                    gpu = gpu_image(renderer, draw_list)
                    use = (exp.reference >= LOBE_FLOOR) & ~exp.conditioned[..., None]
                    if mode_entry(mode).evaluated_at == "vertex":
                        use &= exp.reference < 1.0
                    if not use.any():
                        continue
                    eps = float(np.abs(np.log(np.maximum(gpu[use], LOG_FLOOR) / exp.reference[use])).max() / p)
                    if eps > worst.get((mode, specular), (-1.0,))[0]:
                        worst[(mode, specular)] = (eps, case.name, p)
    return worst
