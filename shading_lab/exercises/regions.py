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


def _geometry(draw_list: DrawList, fragments: Fragments) -> tuple[np.ndarray, np.ndarray]:
    """Eye-space P and unit interpolated N per pixel (zeros off the objects)."""
    h, w = fragments.owner.shape
    P, N = np.zeros((h, w, 3)), np.zeros((h, w, 3))
    for index, cov, _ in fragments.layers:
        hit = fragments.owner == index
        if not hit.any():
            continue
        item = draw_list.items[index]
        mv = item.modelview
        Pv = item.mesh.vertices @ mv[:3, :3].T + mv[:3, 3]
        Nv = item.mesh.normals @ item.normal_matrix.T
        tri = fragments.triangle[hit]
        faces = item.mesh.faces[tri]
        weights = cov.bary[hit][:, :, None]
        P[hit] = (Pv[faces] * weights).sum(axis=1)
        n = safe_normalize((Nv[faces] * weights).sum(axis=1))
        if draw_list.features.two_sided:
            n = np.where(cov.front[hit][:, None], n, -n)
        N[hit] = n
    return P, N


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
