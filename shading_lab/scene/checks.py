"""Checks of single values (numbers, vectors, colours, choices, ...), each raising the loader's message."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Callable

from ..errors import SceneError
from ..safe_files import UnusableFile, probe_regular
from . import limits
from .context import Ctx, suggest
from .limits import MAX_DEPTH_RATIO, MAX_MAGNITUDE, MAX_VIEW_NEAR_RATIO, MIN_DEPTH_STEPS, MIN_MAGNITUDE, MIN_POSITIVE
from .model import RGB, TERMS, Camera, Vec3

MESH_FORMATS: tuple[str, ...] = ("obj", "stl", "ply", "off", "glb")

def check_number(ctx: Ctx, key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ctx.fail(key, value, "a number was expected")
    if isinstance(value, int) and abs(value) > MAX_MAGNITUDE:
        raise ctx.fail(key, value, f"a number of magnitude at most {MAX_MAGNITUDE:g} was expected")
    if not math.isfinite(value):
        raise ctx.fail(key, value, "a finite number was expected")
    if abs(value) > MAX_MAGNITUDE:
        raise ctx.fail(key, value, f"a number of magnitude at most {MAX_MAGNITUDE:g} was expected")
    return float(value) if abs(value) >= MIN_MAGNITUDE else 0.0


def check_integer(ctx: Ctx, key: str, value: Any, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise ctx.fail(key, value, f"an integer from {lo} to {hi} was expected")
    return value


def check_vec3(ctx: Ctx, key: str, value: Any, what: str = "three numbers [x, y, z]") -> Vec3:
    if not isinstance(value, list) or len(value) != 3:
        raise ctx.fail(key, value, f"{what} were expected")
    return tuple(check_number(ctx, f"{key}[{i}]", v) for i, v in enumerate(value))  # type: ignore[return-value]


def check_color(ctx: Ctx, key: str, value: Any) -> RGB:
    rgb = check_vec3(ctx, key, value, "three numbers [r, g, b], each 0 or more,")
    for i, c in enumerate(rgb):
        if c < 0:
            raise ctx.fail(f"{key}[{i}]", value[i], "a colour component of 0 or more was expected")
    return rgb


def check_choice(ctx: Ctx, key: str, value: Any, choices: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in choices:
        names = ", ".join(repr(c) for c in choices)
        raise ctx.fail(key, value, f"one of {names} was expected{suggest(value, choices)}")
    return value


def check_positive(ctx: Ctx, key: str, value: Any) -> float:
    x = check_number(ctx, key, value)
    if value <= 0:
        raise ctx.fail(key, value, "a number greater than 0 was expected")
    if x < MIN_POSITIVE:
        raise ctx.fail(key, value, f"a number of at least {MIN_POSITIVE:g} was expected")
    return x


def check_nonnegative(ctx: Ctx, key: str, value: Any) -> float:
    x = check_number(ctx, key, value)
    if x < 0:
        raise ctx.fail(key, value, "a number of 0 or more was expected")
    return x


def check_bool(ctx: Ctx, key: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise ctx.fail(key, value, "true or false was expected")
    return value


def check_size(ctx: Ctx, key: str, value: Any) -> tuple[int, int]:
    expected = f"[width, height], two integers from 1 to {limits.MAX_SIZE}, were expected"
    if not isinstance(value, list) or len(value) != 2:
        raise ctx.fail(key, value, expected)
    for i, v in enumerate(value):
        if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= limits.MAX_SIZE:
            raise ctx.fail(f"{key}[{i}]", v, f"an integer from 1 to {limits.MAX_SIZE} (pixels) was expected")
    return (value[0], value[1])


def check_table(ctx: Ctx, key: str, value: Any, written: str) -> dict:
    if not isinstance(value, dict):
        raise ctx.fail(key, value, f"a table written {written} was expected")
    return value


def check_terms(ctx: Ctx, key: str, value: Any) -> tuple[str, ...]:
    if not isinstance(value, list):
        raise ctx.fail(key, value, f"a list of terms from {', '.join(repr(t) for t in TERMS)} was expected")
    chosen = [check_choice(ctx, f"{key}[{i}]", v, TERMS) for i, v in enumerate(value)]
    return tuple(t for t in TERMS if t in chosen)



def vector_length(v: tuple[float, ...]) -> float:
    return math.sqrt(sum(c * c for c in v))



def check_mesh_path(ctx: Ctx, key: str, value: Any) -> Path:
    """The mesh file, resolved against the scene's folder; it must exist, be a file and be readable."""
    expected = f"a path to a mesh file ({', '.join('.' + f for f in MESH_FORMATS)}), relative to the scene file,"
    if not isinstance(value, str) or not value or not value.isprintable() or len(value) > limits.MAX_STRING_CHARS:
        raise ctx.fail(key, value, f"{expected} was expected")
    suffix = Path(value).suffix.lower().lstrip(".")
    if suffix not in MESH_FORMATS:
        raise ctx.fail(key, value, f"a mesh file ending in {', '.join('.' + f for f in MESH_FORMATS)} was expected")
    try:
        path = (ctx.path.parent / value).resolve()
    except RuntimeError:  # a symlink loop, named by probe_regular
        path = ctx.path.parent / value
    except (OSError, ValueError) as exc:
        raise ctx.fail(key, value, f"{expected} was expected ({exc})") from None
    try:
        empty = probe_regular(path, limits.MAX_MESH_BYTES, "a mesh file")
    except UnusableFile as exc:
        if exc.kind == "missing":
            raise ctx.fail(key, value, f"an existing mesh file was expected; there is no file {path} "
                                       f"(paths are relative to the scene file's folder)") from None
        if exc.kind == "unreadable":
            raise ctx.fail(key, value, f"a readable mesh file was expected; {exc}") from None
        raise ctx.fail(key, value, f"{expected} was expected, and {exc.path} {exc.reason}") from None
    if empty:
        raise ctx.fail(key, value, f"a mesh file with triangles in it was expected; {path} is empty")
    return path



def check_string(ctx: Ctx, key: str, value: Any) -> str:
    if not isinstance(value, str):
        raise ctx.fail(key, value, "a string was expected")
    return value


def check_angles(ctx: Ctx, key: str, value: Any) -> Vec3:
    return check_vec3(ctx, key, value, "three angles in degrees [x, y, z]")


def check_direction(ctx: Ctx, key: str, value: Any) -> Vec3:
    d = check_vec3(ctx, key, value)
    if vector_length(d) < MIN_POSITIVE:
        raise ctx.fail(key, value, "a non-zero direction was expected")
    return d


def check_attenuation(ctx: Ctx, key: str, value: Any) -> Vec3:
    att = check_vec3(ctx, key, value, "three numbers [kc, kl, kq], each 0 or more,")
    if any(a < 0 for a in att) or not any(att):
        raise ctx.fail(key, value,
                       "[kc, kl, kq] for 1/(kc + kl·d + kq·d²), each 0 or more and not all 0, was expected")
    return att


def check_scale(ctx: Ctx, key: str, value: Any) -> Vec3:
    expected = "a number or three numbers [sx, sy, sz], none of them 0,"
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        scale = (check_number(ctx, key, value),) * 3
    elif isinstance(value, list):
        scale = check_vec3(ctx, key, value, expected)
    else:
        raise ctx.fail(key, value, f"{expected} was expected")
    if any(abs(c) < MIN_POSITIVE for c in scale):
        raise ctx.fail(key, value, "scale factors other than 0 were expected (a zero scale flattens the object and "
                                   f"leaves its normals undefined; |factor| ≥ {MIN_POSITIVE:g})")
    return scale  # type: ignore[return-value]


def check_plane_size(ctx: Ctx, key: str, value: Any) -> float | tuple[float, float]:
    if not isinstance(value, list):
        return check_positive(ctx, key, value)
    if len(value) != 2:
        raise ctx.fail(key, value, "a side length or [width, depth] was expected")
    return tuple(check_positive(ctx, f"{key}[{i}]", v) for i, v in enumerate(value))  # type: ignore[return-value]


def check_between(ctx: Ctx, key: str, value: Any, lo: float, hi: float, strict: bool, what: str) -> float:
    x = check_number(ctx, key, value)
    if not (lo < x < hi if strict else lo <= x <= hi):
        bounds = f"strictly between {lo:g} and {hi:g}" if strict else f"from {lo:g} to {hi:g}"
        raise ctx.fail(key, value, f"{what}, {bounds}, was expected" if strict else f"{what} {bounds} was expected")
    return x


def check_depth_range(ctx: Ctx, cam: Camera, written: dict) -> None:
    """Refuse a near plane so close that the viewed point's depth rounds to the cleared 1.0 (an empty image);
    warn when far/near is large enough to blur close surfaces. The target's distance stands for the scene's."""
    distance = min(math.dist(cam.position, cam.target), cam.far)
    if distance / cam.near > MAX_VIEW_NEAR_RATIO:
        raise ctx.fail("camera.near", written.get("near", cam.near), f"the depth buffer cannot hold this camera: the target lies {distance:.3g} from the camera, "
                       f"{distance / cam.near:.3g} times camera.near; beyond "
                       f"{MAX_VIEW_NEAR_RATIO:,} times (which leaves {MIN_DEPTH_STEPS} steps of the 24-bit depth "
                       "buffer) surfaces at that distance get the far plane's depth 1.0 and vanish; camera.near of "
                       "at least "
                       f"{distance / MAX_VIEW_NEAR_RATIO:.3g} (or camera.position closer to camera.target) was "
                       "expected")
    if cam.far / cam.near > MAX_DEPTH_RATIO:
        ctx.warn("camera.near", f"far/near = {cam.far / cam.near:.3g}: the depth buffer cannot separate nearby "
                                f"surfaces well beyond a ratio of {MAX_DEPTH_RATIO:g}")


def scene_triangles_error(where: str | Callable[[], str], counts: list[tuple[str, int]],
                          complete: bool = True) -> SceneError | None:
    """The error for a scene whose objects (`counts`: key, triangles) together pass MAX_SCENE_TRIANGLES, or None.

    `where` names the place (or finds it, only when there is an error: the loader's lookup scans the file);
    `complete`: the counts are every object's (the loader, primitives only: otherwise "at least")."""
    total = sum(n for _, n in counts)
    if total <= limits.MAX_SCENE_TRIANGLES:
        return None
    where = where() if callable(where) else where
    largest = sorted(counts, key=lambda c: -c[1])[:3]
    shown = ", ".join(f"{key}: {n:,}" for key, n in largest) + (", …" if len(counts) > len(largest) else "")
    return SceneError(f"{where}: [[objects]] would draw {'' if complete else 'at least '}"
                      f"{total:,} triangles together ({shown}); at most {limits.MAX_SCENE_TRIANGLES:,} in all were expected "
                      "(lower the tessellation, or draw fewer or smaller objects).")
