"""Where on the surface a mistake shows: masks of the reference's geometry, computed once per scene and mode.

Per pixel the reference's own rasterization gives the visible triangle and its perspective-correct weights;
from them the eye-space point P and the interpolated normal N, and per light the direction l, n·l and a
spot's cos(angle to its axis). The regions, in the lecture's words:

    silhouette     a band along the object's outline (coverage edges, 2 px)
    spot's edge    a band along the spot cone's boundary on the surface (2 px)
    highlight      where the reference's specular term is at least HIGHLIGHT_SHARE of its peak
    outside the spot's cone   lit by no light, but facing a spot (its cone leaves it dark)
    facing away    n·l ≤ 0 for every light: the side facing away from the light
    lit side       n·l > 0 for some light
"""

from __future__ import annotations

import numpy as np

from ..compare import coverage_edges
from ..draw_list import DrawList
from ..reference.lighting import safe_normalize
from ..reference.render import Fragments

HIGHLIGHT_SHARE = 0.1
BAND_PX = 2
ORDER = ("silhouette", "spot's edge", "highlight", "outside the spot's cone", "facing away", "lit side")
"""Most specific first: the first region that holds MOST of the wrong pixels names where the mistake is."""
MOST = 0.5


def _dilate(mask: np.ndarray, px: int) -> np.ndarray:
    out = mask.copy()
    for _ in range(px):
        grown = out.copy()
        grown[1:] |= out[:-1]
        grown[:-1] |= out[1:]
        grown[:, 1:] |= out[:, :-1]
        grown[:, :-1] |= out[:, 1:]
        out = grown
    return out


def interpolate(values: np.ndarray, corners: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Σ_k weights[:, k]·values[corners[:, k]], summed in corner order (what numpy's sum over the corner axis
    gives, bit for bit, without the (n, 3, 3) temporary)."""
    return (values[corners[:, 0]] * weights[:, 0:1] + values[corners[:, 1]] * weights[:, 1:2]
            + values[corners[:, 2]] * weights[:, 2:3])


def _geometry(draw_list: DrawList, fragments: Fragments) -> tuple[np.ndarray, np.ndarray]:
    """Eye-space P and unit interpolated N per pixel (zeros off the objects)."""
    h, w = fragments.owner.shape
    P, N = np.zeros((h * w, 3)), np.zeros((h * w, 3))
    owner, triangle = fragments.owner.ravel(), fragments.triangle.ravel()
    for index, cov, _ in fragments.layers:
        at = np.flatnonzero(owner == index)
        if not len(at):
            continue
        item = draw_list.items[index]
        mv = item.modelview
        Pv = item.mesh.vertices @ mv[:3, :3].T + mv[:3, 3]
        Nv = item.mesh.normals @ item.normal_matrix.T
        corners = item.mesh.faces[triangle[at]]
        weights = cov.bary.reshape(-1, 3)[at]
        P[at] = interpolate(Pv, corners, weights)
        n = safe_normalize(interpolate(Nv, corners, weights))
        if draw_list.features.two_sided:
            n = np.where(cov.front.ravel()[at][:, None], n, -n)
        N[at] = n
    return P.reshape(h, w, 3), N.reshape(h, w, 3)


def region_masks(draw_list: DrawList, fragments: Fragments, specular: np.ndarray | None) -> dict[str, np.ndarray]:
    """Each region of ORDER that the scene has, as a boolean (H, W) mask, on the reference's own rasterization
    (`fragments`); `specular` is the reference's specular term alone (None when the scene has none)."""
    covered = fragments.owner >= 0
    P, N = _geometry(draw_list, fragments)
    lit = np.zeros_like(covered)
    faces_spot = np.zeros_like(covered)
    cone = np.zeros_like(covered)
    has_spot = False
    for light in draw_list.lights:
        if light.type == "directional":
            L = np.broadcast_to(light.to_light, P.shape)
        else:
            L = safe_normalize(light.position - P)
        facing = np.einsum("...i,...i->...", N, L) > 0
        if light.type == "spot":
            has_spot = True
            inside = np.einsum("...i,...i->...", -L, light.axis) >= light.cos_cutoff
            cone |= covered & facing & inside
            faces_spot |= covered & facing
            lit |= facing & inside
        else:
            lit |= facing
    out = {"silhouette": _dilate(coverage_edges(covered), BAND_PX - 1) & covered}
    if has_spot:
        out["spot's edge"] = _dilate(coverage_edges(cone) & faces_spot, BAND_PX) & covered
    if specular is not None:
        s = specular.max(axis=2)
        peak = float(s[covered].max(initial=0.0))
        if peak > 1.0 / 255:
            out["highlight"] = covered & (s >= HIGHLIGHT_SHARE * peak)
    if has_spot:
        out["outside the spot's cone"] = covered & faces_spot & ~lit
    out["facing away"] = covered & ~lit & ~faces_spot
    out["lit side"] = covered & lit
    return out


def locate(wrong: np.ndarray, masks: dict[str, np.ndarray]) -> str | None:
    """The region that holds the wrong pixels: the most specific one holding MOST of them, else the one holding
    the largest share (None when nothing is wrong on the surface)."""
    total = int(np.count_nonzero(wrong))
    if not total:
        return None
    shares = {name: np.count_nonzero(wrong & masks[name]) / total for name in ORDER if name in masks}
    for name, share in shares.items():
        if share >= MOST:
            return name
    return max(shares, key=shares.get) if shares else None
