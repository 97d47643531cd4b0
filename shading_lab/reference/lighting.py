"""The illumination model in float64 NumPy: the twin of shaders/lighting.glsl, line for line.

    R = ka·Ia + Σ_i att_i·spot_i·[kd·I_i·max(0, n·l_i) + ks·I_i·max(0, e·r_i)^p],   r = 2(n·l)n − l

All inputs are eye-space arrays of shape (..., 3); the same `Features` decide which terms and lights
exist, and the same guards (`safe_normalize`, `safe_pow`, the attenuation floor) define the answer
where the mathematics does not (docs/numerics.md).
"""

from __future__ import annotations

import numpy as np

from ..features import Features
from ..draw_list import EyeLight
from ..scene import Material

MIN_LENGTH_SQUARED = 1e-30
MIN_ATTENUATION_DENOMINATOR = 1e-6
FLOAT32_MIN_NORMAL = 2.0 ** -126


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.einsum("...i,...i->...", a, b)


def safe_normalize(v: np.ndarray, guards: bool = True) -> np.ndarray:
    """v/|v|, and the zero vector where |v|² ≤ MIN_LENGTH_SQUARED (GLSL's normalize(0) is 0/0).

    The GLSL twin rescales vectors whose |v|² would overflow float32; in float64 |v|² stays finite.
    """
    len2 = _dot(v, v)[..., None]
    if not guards:
        with np.errstate(divide="ignore", invalid="ignore"):
            return v / np.sqrt(len2)
    ok = len2 > MIN_LENGTH_SQUARED
    return np.where(ok, v / np.sqrt(np.where(ok, len2, 1.0)), 0.0)


def safe_pow(x: np.ndarray, p: float | np.ndarray, guards: bool = True) -> np.ndarray:
    """x^p with 0^0 = 1, x ≤ 0 giving 0 otherwise, and results below FLOAT32_MIN_NORMAL flushed to 0.

    GLSL leaves pow(0, y ≤ 0) undefined and lets GPUs flush denormals; the flush makes both twins agree
    where s^p underflows (p = 1e6) and keeps float64 products of it from underflowing.
    """
    x = np.asarray(x, np.float64)
    p = np.asarray(p, np.float64)
    if not guards:
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            # What GLSL implementations compute: exp2(p·log2(x)), NaN for 0·(−inf).
            return np.exp2(p * np.log2(x))
    positive = x > 0
    with np.errstate(under="ignore"):
        powered = np.power(np.where(positive, x, 1.0), p)
    powered = np.where(powered < FLOAT32_MIN_NORMAL, 0.0, powered)
    return np.where(positive, powered, np.where(p == 0, 1.0, 0.0))


def ambient_term(material: Material, ambient: np.ndarray, features: Features) -> np.ndarray:
    """ka·Ia, or black when the ambient term is switched off."""
    if not features.ambient:
        return np.zeros(3)
    return np.asarray(material.ka, float) * ambient


def specular_cosine(N: np.ndarray, V: np.ndarray, L: np.ndarray, n_dot_l: np.ndarray,
                    features: Features) -> np.ndarray:
    """s = e·r (n·h for Blinn) clamped to [0, 1], as float32 needs it (docs/numerics.md); n_dot_l: shape (..., 1)."""
    if features.blinn:
        return np.clip(_dot(N, safe_normalize(L + V, features.guards)), 0.0, 1.0)
    return np.clip(_dot(V, 2.0 * n_dot_l * N - L), 0.0, 1.0)


def direct_term(N: np.ndarray, V: np.ndarray, L: np.ndarray, I: np.ndarray, material: Material,
                features: Features) -> np.ndarray:
    """Diffuse plus specular of one light arriving along unit L with intensity I, before att and spot."""
    n_dot_l = _dot(N, L)[..., None]
    color = np.zeros(np.broadcast_shapes(N.shape, L.shape))
    if features.diffuse:
        color = color + np.asarray(material.kd, float) * I * np.maximum(0.0, n_dot_l)
    if features.specular:
        s = specular_cosine(N, V, L, n_dot_l, features)
        spec = np.asarray(material.ks, float) * I * safe_pow(s, material.shininess, features.guards)[..., None]
        color = color + np.where(n_dot_l > 0.0, spec, 0.0)
    return color


def attenuation(k: np.ndarray, d: np.ndarray, features: Features) -> np.ndarray:
    """1 / (kc + kl·d + kq·d²), the denominator floored at MIN_ATTENUATION_DENOMINATOR."""
    if not features.attenuation:
        return np.ones_like(d)
    denominator = k[0] + k[1] * d + k[2] * d * d
    if features.guards:
        denominator = np.maximum(denominator, MIN_ATTENUATION_DENOMINATOR)
    with np.errstate(divide="ignore"):
        return 1.0 / denominator


def shade(P: np.ndarray, N: np.ndarray, V: np.ndarray, material: Material, ambient: np.ndarray,
          lights: tuple[EyeLight, ...], features: Features) -> np.ndarray:
    """Radiance leaving eye-space points P with unit normals N towards the eye along unit V; shape (..., 3)."""
    shape = np.broadcast_shapes(P.shape, N.shape, V.shape)
    color = np.broadcast_to(ambient_term(material, ambient, features), shape).astype(np.float64)
    with np.errstate(**({"invalid": "raise"} if features.guards else {"all": "ignore"})):
        for light in lights:
            if light.type == "directional":
                color = color + direct_term(N, V, light.to_light, light.color, material, features)
                continue
            to_light = light.position - P
            d = np.sqrt(_dot(to_light, to_light))
            L = safe_normalize(to_light, features.guards)
            att = attenuation(light.attenuation, d, features)[..., None]
            if light.type == "point":
                color = color + att * direct_term(N, V, L, light.color, material, features)
            else:
                cos_angle = _dot(-L, light.axis)
                spot = np.where(cos_angle >= light.cos_cutoff,
                                safe_pow(np.clip(cos_angle, 0.0, 1.0), light.exponent, features.guards), 0.0)
                color = color + att * spot[..., None] * direct_term(N, V, L, light.color, material, features)
    return color
