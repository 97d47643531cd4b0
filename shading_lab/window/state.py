"""What the window's keys change, as plain data: the view state, its transitions, and the scene it shows.

Kept free of glfw and GL so every key's effect on the scene can be tested on its own; the window only
looks actions up in `transitions()` and draws `view_scene(...)`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable

from .. import modes
from ..errorview import TARGETS as ERROR_TARGETS
from ..scene import TERMS, Camera, Scene
from ..scene.limits import MAX_MAGNITUDE

MAX_P_STEPS = 16
"""`[`/`]` scale p by 2^k with |k| ≤ this, so p stays a normal float however long a key is held."""


@dataclass(frozen=True)
class ViewState:
    """The window's toggles; `p_steps` scales every material's p by 2**p_steps, `light` None means all,
    `error` the error view's target (`errorview.TARGETS`) or None for the image itself."""

    mode: str = "phong"
    specular: str = "phong"
    terms: tuple[str, ...] = TERMS
    p_steps: int = 0
    light: int | None = None
    light_count: int = 0
    wireframe: bool = False
    normals: bool = False
    compare: bool = False
    error: str | None = None

    @property
    def p_scale(self) -> float:
        """What the state multiplies every material's p by ([ and ] halve and double it)."""
        return 2.0 ** self.p_steps

    @classmethod
    def of(cls, scene: Scene) -> "ViewState":
        """The state a scene opens with (its render settings, all lights on, no overlays)."""
        r = scene.render
        return cls(mode=r.mode, specular=r.specular, terms=r.terms, light_count=len(scene.lights))


def _toggle_term(term: str) -> Callable[[ViewState], ViewState]:
    def toggle(s: ViewState) -> ViewState:
        terms = set(s.terms) ^ {term}
        return replace(s, terms=tuple(t for t in TERMS if t in terms))
    return toggle


def _next_light(s: ViewState) -> ViewState:
    if s.light_count == 0:
        return s
    if s.light is None:
        return replace(s, light=0)
    return replace(s, light=s.light + 1 if s.light + 1 < s.light_count else None)


def _next_mode(s: ViewState) -> ViewState:
    names = modes.names()
    return replace(s, mode=names[(names.index(s.mode) + 1) % len(names)] if s.mode in names else names[0])


def _cycle_error(s: ViewState) -> ViewState:
    """E: off, then each error target in `errorview.TARGETS`' order (truth, phong, reference), then off."""
    cycle = (None, *ERROR_TARGETS)
    return replace(s, error=cycle[(cycle.index(s.error) + 1) % len(cycle)] if s.error in cycle else None)


_FIXED_TRANSITIONS: dict[str, Callable[[ViewState], ViewState]] = {
    "next_mode": _next_mode,
    "toggle_blinn": lambda s: replace(s, specular="phong" if s.specular == "blinn" else "blinn"),
    **{f"toggle_{t}": _toggle_term(t) for t in TERMS},
    "halve_p": lambda s: replace(s, p_steps=max(-MAX_P_STEPS, s.p_steps - 1)),
    "double_p": lambda s: replace(s, p_steps=min(MAX_P_STEPS, s.p_steps + 1)),
    "next_light": _next_light,
    "toggle_wireframe": lambda s: replace(s, wireframe=not s.wireframe),
    "toggle_normals": lambda s: replace(s, normals=not s.normals),
    "toggle_compare": lambda s: replace(s, compare=not s.compare),
    "cycle_error": _cycle_error,
}


def transitions() -> dict[str, Callable[[ViewState], ViewState]]:
    """Action name (from keys.bindings()) → new state: `mode_<name>` for every registered mode, then the
    fixed toggles; the window's own actions (reload, quit, ...) live in app.py."""
    per_mode = {f"mode_{name}": (lambda s, name=name: replace(s, mode=name)) for name in modes.names()}
    return {**per_mode, **_FIXED_TRANSITIONS}


def scaled_p(p: float, scale: float) -> float:
    """p · 2**p_steps, clamped to the largest exponent a scene file may hold (MAX_MAGNITUDE), so that what the
    window shows can always be saved and loaded again."""
    return min(p * scale, MAX_MAGNITUDE)


def view_scene(scene: Scene, state: ViewState, camera: Camera) -> Scene:
    """The scene as the window shows it: the state's mode, variant, terms, p, lights, and the user's camera."""
    scale = state.p_scale
    objects = scene.objects
    if state.p_steps:
        objects = tuple(replace(o, material=replace(o.material, shininess=scaled_p(o.material.shininess, scale)))
                        for o in objects)
    lights = scene.lights if state.light is None else (scene.lights[state.light],)
    shown = replace(scene, objects=objects, lights=lights, camera=camera)
    return shown.with_render(mode=state.mode, specular=state.specular, terms=state.terms)


def merge_reload(state: ViewState, old: Scene, new: Scene) -> ViewState:
    """After the scene file changed: settings the file changed are taken from it, the user's toggles kept."""
    changes: dict = {}
    for name in ("mode", "specular", "terms"):
        if getattr(new.render, name) != getattr(old.render, name):
            changes[name] = getattr(new.render, name)
    changes["light_count"] = len(new.lights)
    if state.light is not None and (state.light >= len(new.lights) or len(new.lights) != len(old.lights)):
        changes["light"] = None
    return replace(state, **changes)


def shininess_values(scene: Scene) -> tuple[float, ...]:
    """The distinct exponents p of the scene's materials, in order, for the title."""
    return tuple(sorted({o.material.shininess for o in scene.objects}))
