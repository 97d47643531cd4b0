"""BRDF lobes: the light leaving one surface point in each direction of the plane of incidence.

The numbers come from the reference's `shade` (shading_lab/reference/lighting.py, the twin of the GLSL),
called with one directional light of intensity 1: the diffuse term alone, then the specular term alone for
each exponent p, with the reflection vector (Phong) or the half vector (Blinn-Phong). Directions are
angles from the normal, negative towards the light's side; the light arrives at −incidence.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..draw_list import EyeLight
from ..errors import LabError
from ..features import Features
from ..reference.lighting import shade
from ..scene import Material
from .labels import SPECULAR_NAMES

SAMPLES = 721
"""Directions from −90° to 90° in steps of 0.25°; the mirror direction is added when it falls between."""


@dataclass(frozen=True)
class Lobes:
    """Radiance towards each direction `angles` (degrees from the normal) for light arriving at −incidence."""

    incidence: float
    angles: np.ndarray
    diffuse: np.ndarray
    specular: dict[tuple[str, float], np.ndarray]
    kd: float
    ks: float

    def vectors(self) -> dict[str, np.ndarray]:
        """Unit n, l (towards the light) and r (the mirror direction) in the plane, as (x, y) with n = (0, 1)."""
        t = math.radians(self.incidence)
        return {"n": np.array([0.0, 1.0]), "l": np.array([-math.sin(t), math.cos(t)]),
                "r": np.array([math.sin(t), math.cos(t)])}


def in_plane(degrees: np.ndarray) -> np.ndarray:
    """Unit vectors (x, y, 0) at `degrees` from the normal +y, positive towards +x."""
    a = np.radians(np.asarray(degrees, np.float64))
    return np.stack([np.sin(a), np.cos(a), np.zeros_like(a)], axis=-1)


def check_inputs(p_values: list[float], incidence: float, kd: float, ks: float) -> None:
    """LabErrors naming the option and the range expected."""
    if not (math.isfinite(incidence) and 0.0 <= incidence < 90.0):
        raise LabError(f"--incidence {incidence:g}: an angle from the normal of at least 0 and below 90 degrees "
                       "was expected (at 90 and beyond the light does not reach the surface).")
    for name, k in (("--kd", kd), ("--ks", ks)):
        if not (math.isfinite(k) and 0.0 <= k <= 1.0):
            raise LabError(f"{name} {k:g}: a coefficient from 0 to 1 was expected.")
    bad = [p for p in p_values if not (math.isfinite(p) and 0.0 <= p <= 1e6)]
    if bad or not p_values:
        raise LabError(f"--p {','.join(f'{p:g}' for p in bad) or '(empty)'}: Phong exponents from 0 to 1e6 were "
                       "expected, e.g. --p 1,10,100.")


def radiance(directions: np.ndarray, incidence: float, material: Material, features: Features) -> np.ndarray:
    """The reference's `shade` towards unit `directions` (..., 3) for a unit light at −incidence; grey channel."""
    to_light = in_plane(np.array(-incidence))
    light = EyeLight(type="directional", color=np.ones(3), position=np.zeros(3), to_light=to_light,
                     axis=-to_light, attenuation=np.array([1.0, 0.0, 0.0]), cos_cutoff=-1.0, exponent=0.0)
    normal = np.array([0.0, 1.0, 0.0])
    return shade(np.zeros(3), normal, directions, material, np.zeros(3), (light,), features)[..., 0]


def lobes(p_values: list[float], incidence: float = 45.0, models: tuple[str, ...] = ("phong", "blinn"),
          kd: float = 0.6, ks: float = 0.4, samples: int = SAMPLES) -> Lobes:
    """The curves `lobe` draws: diffuse and, per model and p, specular radiance towards each direction."""
    check_inputs(p_values, incidence, kd, ks)
    angles = np.union1d(np.linspace(-90.0, 90.0, samples), [incidence])
    directions = in_plane(angles)
    diffuse = radiance(directions, incidence, Material(ka=(0, 0, 0), kd=(kd,) * 3, ks=(0, 0, 0)),
                       Features(num_dir=1, ambient=False, specular=False))
    specular = {}
    for model in models:
        for p in p_values:
            material = Material(ka=(0, 0, 0), kd=(0, 0, 0), ks=(ks,) * 3, shininess=float(p))
            features = Features(num_dir=1, ambient=False, diffuse=False, blinn=model == "blinn")
            specular[(model, float(p))] = radiance(directions, incidence, material, features)
    return Lobes(float(incidence), angles, diffuse, specular, float(kd), float(ks))


def plot_lobes(data: Lobes, path: str | Path) -> Path:
    """Half-disc polar plots, one per specular model, with n, l and r drawn; PNG, written atomically."""
    from .mpl import pyplot, save_figure

    plt = pyplot("the lobe plot")
    models = list(dict.fromkeys(model for model, _ in data.specular))
    fig, axes = plt.subplots(1, len(models), figsize=(4.4 * len(models), 2.9), subplot_kw={"projection": "polar"},
                             squeeze=False)
    theta = np.radians(data.angles)
    top = max([float(data.diffuse.max())] + [float(v.max()) for v in data.specular.values()] + [1e-6]) * 1.12
    cmap = plt.get_cmap("viridis")
    for ax, model in zip(axes[0], models):
        ax.set_theta_zero_location("N")
        ax.set_theta_direction(-1)
        ax.set_thetamin(-90)
        ax.set_thetamax(90)
        ax.set_rlim(0, top)
        ax.set_thetagrids(range(-90, 91, 30))
        for side in (-math.pi / 2, math.pi / 2):
            ax.plot([side, side], [0, top], color="#8c6d46", linewidth=3.0, solid_capstyle="butt")
        ax.plot(theta, data.diffuse, color="#444444", linestyle="--", linewidth=1.1,
                label=f"diffuse kd·max(0, n·l) = {data.diffuse[0]:.3g}")
        curves = [(p, v) for (m, p), v in data.specular.items() if m == model]
        for i, (p, v) in enumerate(curves):
            ax.plot(theta, v, color=cmap(0.1 + 0.75 * i / max(1, len(curves) - 1)), linewidth=1.4,
                    label=f"specular p = {p:g}")
        for name, vec, color in (("n", data.vectors()["n"], "black"), ("l", data.vectors()["l"], "#d4a017"),
                                 ("r", data.vectors()["r"], "#c0392b")):
            angle = math.atan2(vec[0], vec[1])
            ax.annotate("", xy=(angle, top * 0.95), xytext=(0, 0),
                        arrowprops={"arrowstyle": "->", "color": color, "linewidth": 1.0})
            ax.text(angle, top * 1.04, name, color=color, ha="center", va="center", fontsize=10, fontweight="bold")
        ax.text(0.5, 1.0, f"{SPECULAR_NAMES[model]}, light at {data.incidence:g}° from n", transform=ax.transAxes,
                ha="center", va="bottom", fontsize=9)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, 0.08), frameon=False, ncol=2)
    fig.text(0.5, 0.01, f"radius: radiance leaving the point towards that direction for a unit light "
                        f"(kd = {data.kd:g}, ks = {data.ks:g}); values from reference.lighting.shade",
             ha="center", va="bottom", fontsize=7, color="#555555")
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    return save_figure(fig, path, dpi=110)
