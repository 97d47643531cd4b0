"""The float32 error bound: how far a GPU image (float32) may lie from the NumPy reference (float64).

The constants come from float32 errors measured on the GPU (docs/numerics.md, `shading-lab study stability`);
`compare` applies the bound where the fixed 8-bit tolerance does not hold, and the stability study holds every
case of its catalogue to it. Per pixel and channel:

    bound = TAU·(1 + |R|)                  float32 arithmetic everywhere
          + S·expm1(p·EPS_S)               the specular lobe: s^p magnifies a relative error of s by p
          + max_k |R_k − R|                conditioning: the reference with its inputs moved by EPS_INPUT

where R is the reference, S its specular part alone and R_k the reference with every light and normal
nudged along ±x, ±y, ±z.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .draw_list import DrawList
from .modes import mode
from .reference.render import Fragments, rasterize_draw_list, render_draw_list, render_draw_list_detail

UNIT_ROUNDOFF = 2.0 ** -24
"""u: the largest relative error of rounding a real number to float32."""
EPS_S = 2.0 ** -20
"""Largest relative error of s = e·r (or n·h) as the float32 pipeline computes it, including pow's own error:
the largest measured in rendered images (docs/numerics.md) rounded up to a power of two."""
POSITION_ROUNDINGS = 4
"""Roundings in an eye-space corner as the GPU holds it (vertex and matrix to float32, product, sum): its
error is up to POSITION_ROUNDINGS·u·|P|, which flat mode's float32 cross product turns into a normal error."""
TAU = 2.0 ** -14
"""Relative error budget of everything else in the float32 pipeline (positions, normals, lights, sums)."""
EPS_INPUT = 2.0 ** -19
"""How far the conditioning term moves inputs: directions by this many radians, positions by this fraction
of their distance from the eye. Above every float32 error measured for a direction or a dot product."""
MAX_EXPONENT_OF_E = 700.0
"""expm1 of more than this overflows float64; the lobe term is capped there (the bound is then Inf-free)."""
CONDITIONING_NUDGES = 6
"""Directions the conditioning term moves the inputs along: ±x, ±y, ±z."""


def specular_exponent(draw_list: DrawList) -> float:
    """The largest Phong exponent p among the draw list's objects that have a specular term (0 if none)."""
    if not draw_list.features.specular:
        return 0.0
    return max((it.material.shininess for it in draw_list.items if any(c > 0 for c in it.material.ks)), default=0.0)


def specular_only(draw_list: DrawList) -> DrawList:
    """The draw list with its ambient and diffuse terms off and a black background: S, the specular part alone."""
    scene = draw_list.scene.with_render(background=(0.0, 0.0, 0.0))
    return dataclasses.replace(draw_list, scene=scene, features=dataclasses.replace(draw_list.features, ambient=False,
                                                                                   diffuse=False))


def _nudge(v: np.ndarray, axis: np.ndarray) -> np.ndarray:
    moved = v + EPS_INPUT * axis
    return moved / np.linalg.norm(moved)


def perturbed(draw_list: DrawList, k: int) -> DrawList:
    """The draw list with every light and normal nudged along axis k // 2, sign by k % 2 (k in 0..5): directions
    by EPS_INPUT radians, positions by EPS_INPUT times their distance from the eye, spot cones by EPS_INPUT
    in cosine (wider for even k)."""
    axis = np.eye(3)[k // 2] * (1.0 if k % 2 == 0 else -1.0)
    lights = []
    for light in draw_list.lights:
        position = light.position + EPS_INPUT * max(float(np.linalg.norm(light.position)), 1e-30) * axis
        lights.append(dataclasses.replace(
            light, position=position, to_light=_nudge(light.to_light, axis), axis=_nudge(light.axis, axis),
            cos_cutoff=light.cos_cutoff + (-EPS_INPUT if k % 2 == 0 else EPS_INPUT)))
    items = tuple(dataclasses.replace(it, mesh=dataclasses.replace(it.mesh, normals=it.mesh.normals + EPS_INPUT * axis))
                  for it in draw_list.items)
    return dataclasses.replace(draw_list, lights=tuple(lights), items=items)


def _f32(a: np.ndarray) -> np.ndarray:
    return np.asarray(a, np.float64).astype(np.float32).astype(np.float64)


def float32_inputs(draw_list: DrawList) -> DrawList:
    """The draw list with every number the GPU receives rounded to float32 (the arithmetic stays float64)."""
    lights = tuple(dataclasses.replace(
        light, color=_f32(light.color), position=_f32(light.position), to_light=_f32(light.to_light),
        axis=_f32(light.axis), attenuation=_f32(light.attenuation), cos_cutoff=float(np.float32(light.cos_cutoff)),
        exponent=float(np.float32(light.exponent))) for light in draw_list.lights)
    items = tuple(dataclasses.replace(
        it, mesh=dataclasses.replace(it.mesh, vertices=_f32(it.mesh.vertices), normals=_f32(it.mesh.normals)),
        modelview=_f32(it.modelview), normal_matrix=_f32(it.normal_matrix)) for it in draw_list.items)
    return dataclasses.replace(draw_list, projection=_f32(draw_list.projection), ambient=_f32(draw_list.ambient),
                               lights=lights, items=items)


def flat_normal_error(draw_list: DrawList, owner: np.ndarray, triangle: np.ndarray) -> np.ndarray:
    """Per pixel, the error in s of the face normal flat mode computes from float32 corners, 2·δN with
    δN = 2·δP·(|e1| + |e2|) / |e1 × e2| and δP = POSITION_ROUNDINGS·u·max|P| (infinite for a zero cross)."""
    out = np.zeros(owner.shape)
    for index, item in enumerate(draw_list.items):
        hit = owner == index
        if not hit.any():
            continue
        mv = item.modelview
        corners = (item.mesh.vertices @ mv[:3, :3].T + mv[:3, 3])[item.mesh.faces]
        e1, e2 = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
        doubled_area = np.linalg.norm(np.cross(e1, e2), axis=1)
        delta_p = POSITION_ROUNDINGS * UNIT_ROUNDOFF * np.linalg.norm(corners, axis=2).max(axis=1)
        spread = 2.0 * delta_p * (np.linalg.norm(e1, axis=1) + np.linalg.norm(e2, axis=1))
        with np.errstate(divide="ignore", invalid="ignore"):
            delta_n = np.where(doubled_area > 0, spread / doubled_area, np.inf)
        out[hit] = 2.0 * delta_n[triangle[hit]]
    return out


@dataclass(frozen=True)
class Expected:
    """The reference image of a draw list and the per-pixel, per-channel bound its GPU image must keep."""

    reference: np.ndarray
    bound: np.ndarray
    conditioned: np.ndarray
    f32_inputs: float


def expected(draw_list: DrawList, fragments: Fragments | None = None) -> Expected:
    """Reference, bound (see the module docstring) and the error float32 inputs alone cause. The reference, S and
    the nudged R_k share one rasterization (`fragments`, if given: `rasterize_draw_list` of this geometry); the
    float32 inputs move the corners, so that one is rasterized again."""
    if fragments is None:
        fragments = rasterize_draw_list(draw_list)
    detail = render_draw_list_detail(draw_list, fragments)
    reference = detail.image
    p = specular_exponent(draw_list)
    at_face = mode(draw_list.mode).evaluated_at == "face"
    eps = EPS_S + (flat_normal_error(draw_list, detail.owner, detail.triangle) if at_face else 0.0)
    lobe = np.expm1(np.minimum(p * np.asarray(eps), MAX_EXPONENT_OF_E)) if p > 0 else np.zeros(reference.shape[:2])
    specular = render_draw_list_detail(specular_only(draw_list), fragments).image
    base = TAU * (1.0 + np.abs(reference)) + specular * np.broadcast_to(lobe, reference.shape[:2])[..., None]
    spread = np.zeros_like(reference)
    for k in range(CONDITIONING_NUDGES):
        nudged = render_draw_list_detail(perturbed(draw_list, k), fragments).image
        spread = np.maximum(spread, np.abs(nudged - reference))
    f32 = float(np.abs(render_draw_list(float32_inputs(draw_list)) - reference).max())
    return Expected(reference, base + spread, (spread > base).any(axis=-1), f32)
