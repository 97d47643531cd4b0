"""From parsed TOML to a `Scene`: each key checked by its kind in schema.py, plus the rules that tie keys together.

Every problem is a `SceneError` naming the file, the line (or the `--set` argument), the key, the value
as written and what was expected; doubtful but usable values give a `SceneWarning`.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any, Mapping

from ..errors import SceneError
from .checks import check_choice, check_depth_range, check_mesh_path, check_table, scene_triangles_error, vector_length
from .context import Ctx, suggest
from ..shader_abi import LIGHT_BLOCK_BYTES, LIGHTS_HEADER_BYTES, MAX_UNIFORM_BLOCK_BYTES
from .limits import MAX_OBJECTS, MAX_TRIANGLES
from .model import LIGHT_TYPES, Camera, Light, Material, RenderSettings, Scene, SceneObject
from .schema import (AMBIENT, CAMERA, HOMES, LIGHTS, MATERIAL, OBJECTS, PRIMITIVE_PARAMS, PRIMITIVES, RENDER,
                     TOP_KEYS, Table, light_keys)
from .toml_lines import show_value


def _unknown_key(ctx: Ctx, table: dict, key: Any, prefix: str, allowed: tuple[str, ...], where: str,
                 hint: str = "") -> SceneError:
    """An unknown key: its value, a did-you-mean, where the key belongs if elsewhere, and the known keys."""
    full = f"{prefix}.{key}" if prefix else str(key)
    hint = suggest(key, allowed) or hint
    if not hint:
        homes = [name for name, keys in HOMES.items() if key in keys and set(keys) != set(allowed)]
        if homes:
            hint = f" ('{key}' belongs in {' or '.join(homes)})"
    return ctx.error(full, f"key '{full}' = {ctx.shown(full, table[key])} is not a key of {where}{hint}; "
                           f"the keys of {where} are: {', '.join(sorted(allowed))}")


def _check_keys(ctx: Ctx, table: dict, allowed: tuple[str, ...], prefix: str, where: str) -> None:
    for key in table:
        if key not in allowed:
            raise _unknown_key(ctx, table, key, prefix, allowed, where)


def _checked(ctx: Ctx, t: dict, schema: Table, prefix: str, names: tuple[str, ...]) -> dict[str, Any]:
    """The values of the keys in `names` that `t` has, each checked by its kind (in the order of `names`)."""
    out = {}
    for name in names:
        kind = schema.key(name).kind
        if name in t and kind.check is not None:
            out[name] = kind.check(ctx, f"{prefix}.{name}", t[name])
    return out


def _parse_render(ctx: Ctx, t: dict) -> RenderSettings:
    _check_keys(ctx, t, RENDER.names, "render", RENDER.written)
    settings = RenderSettings(**_checked(ctx, t, RENDER, "render", tuple(t)))
    if any(c > 1 for c in settings.background):
        ctx.warn("render.background", "components above 1 are clamped to 1 in the PNG")
    return settings


def _parse_camera(ctx: Ctx, t: dict) -> Camera:
    _check_keys(ctx, t, CAMERA.names, "camera", CAMERA.written)
    cam = replace(Camera(), **_checked(ctx, t, CAMERA, "camera", CAMERA.names))
    if cam.far <= cam.near:
        key = "camera.far" if "far" in t else "camera.near"
        shown = t.get("far", cam.far) if "far" in t else t["near"]
        raise ctx.fail(key, shown, f"the far plane ({cam.far:g}) must lie beyond the near plane ({cam.near:g})")
    view = tuple(a - b for a, b in zip(cam.target, cam.position))
    if vector_length(view) <= 1e-12 * max(1.0, *map(abs, cam.position)):
        if "target" in t:
            raise ctx.fail("camera.target", t["target"], f"a target different from the camera position "
                                                          f"{list(cam.position)} was expected")
        raise ctx.fail("camera.position", t.get("position"), f"a position different from the target "
                                                              f"{list(cam.target)} (the default) was expected")
    up = cam.up
    cross = (view[1] * up[2] - view[2] * up[1], view[2] * up[0] - view[0] * up[2], view[0] * up[1] - view[1] * up[0])
    if vector_length(up) == 0 or vector_length(cross) <= 1e-9 * vector_length(view) * vector_length(up):
        raise ctx.fail("camera.up", list(up), "an up vector that is not zero and not parallel to the viewing "
                                               "direction (target - position) was expected")
    check_depth_range(ctx, cam, t)
    return cam


def _parse_light(ctx: Ctx, t: dict, prefix: str) -> Light:
    if "type" not in t:
        raise ctx.error(prefix, f"the light [[lights]] number {int(prefix[7:-1]) + 1} ('{prefix}') has no key 'type'; "
                                f"type = one of {', '.join(repr(k) for k in LIGHT_TYPES)} was expected")
    kind = check_choice(ctx, f"{prefix}.type", t["type"], LIGHT_TYPES)
    allowed = light_keys(kind)
    for key in t:
        if key not in allowed:
            others = [k for k in LIGHT_TYPES if key in light_keys(k)]
            hint = f" (only {' and '.join(others)} lights have it)" if others else ""
            raise _unknown_key(ctx, t, key, prefix, allowed, f"a {kind} light", hint)
    return Light(**_checked(ctx, t, LIGHTS, prefix, LIGHTS.names))


def _parse_material(ctx: Ctx, t: dict, prefix: str) -> Material:
    _check_keys(ctx, t, MATERIAL.names, prefix, MATERIAL.written)
    values = _checked(ctx, t, MATERIAL, prefix, MATERIAL.names)
    for k in ("ka", "kd", "ks"):
        if any(c > 1 for c in values.get(k, ())):
            ctx.warn(f"{prefix}.{k}", "a coefficient above 1 reflects more light than arrives")
    return Material(**values)


def _triangles(primitive: str, p: dict[str, Any]) -> int:
    """How many triangles a primitive is tessellated into (an upper bound for the teapot)."""
    if primitive == "icosphere":
        return 20 * 4 ** p["subdivisions"]
    if primitive == "uv_sphere":
        return 2 * p["segments"] * (p["rings"] - 1)
    if primitive == "plane":
        return 2 * p["subdivisions"] ** 2
    if primitive == "torus":
        return 2 * p["major_segments"] * p["minor_segments"]
    if primitive == "teapot":
        return 64 * p["subdivisions"] ** 2
    return 12


def _primitive_params(ctx: Ctx, t: dict, prefix: str, prim: str) -> dict[str, Any]:
    keys = PRIMITIVE_PARAMS[prim]
    defaults = PRIMITIVES[prim]
    for key in t:
        if key not in OBJECTS.names and key not in defaults:
            owners = [name for name, params in PRIMITIVES.items() if key in params]
            hint = f" (it is a parameter of {', '.join(owners)})" if owners else ""
            allowed = tuple(k for k in OBJECTS.names if k != "mesh") + tuple(defaults)
            raise _unknown_key(ctx, t, key, prefix, allowed, f"an object with primitive = \"{prim}\"", hint)
    params = {k.name: k.kind.check(ctx, f"{prefix}.{k.name}", t[k.name]) if k.name in t else k.default for k in keys}
    if prim == "torus" and params["minor_radius"] >= params["major_radius"]:
        raise ctx.fail(f"{prefix}.minor_radius", t.get("minor_radius", params["minor_radius"]),
                       f"a tube radius smaller than major_radius ({params['major_radius']:g}) was expected")
    count = _triangles(prim, params)
    if count > MAX_TRIANGLES:
        written = [k for k in defaults if k in t and isinstance(defaults[k], int)]
        key = f"{prefix}.{written[0]}" if written else f"{prefix}.primitive"
        shown = ", ".join(f"{k} = {params[k]}" for k in defaults if isinstance(defaults[k], int))
        raise ctx.error(key, f"a '{prim}' with {shown} would have {count:,} triangles; at most {MAX_TRIANGLES:,} "
                             "were expected (lower the tessellation)")
    return params


def _parse_object(ctx: Ctx, t: dict, prefix: str) -> SceneObject:
    has_mesh, has_prim = "mesh" in t, "primitive" in t
    if has_mesh == has_prim:
        raise ctx.error(prefix, f"the object '{prefix}' needs exactly one of mesh = \"path\" or primitive = \"name\" "
                                f"(one of {', '.join(PRIMITIVES)}), but has {'both' if has_mesh else 'neither'}")
    values: dict[str, Any] = {}
    params: dict[str, Any] = {}
    if has_prim:
        prim = OBJECTS.key("primitive").kind.check(ctx, f"{prefix}.primitive", t["primitive"])
        values["primitive"] = prim
        params = _primitive_params(ctx, t, prefix, prim)
        values["origin"] = f"{ctx.where(prefix + '.primitive')}: key '{prefix}.primitive' = {show_value(prim)}"
    else:
        for key in t:
            if key not in OBJECTS.names:
                owners = [name for name, ps in PRIMITIVES.items() if key in ps]
                hint = f" (it is a parameter of the primitives {', '.join(owners)})" if owners else ""
                allowed = tuple(k for k in OBJECTS.names if k != "primitive")
                raise _unknown_key(ctx, t, key, prefix, allowed, "an object with mesh = \"...\"", hint)
        values["mesh"] = check_mesh_path(ctx, f"{prefix}.mesh", t["mesh"])
        values["origin"] = f"{ctx.where(prefix + '.mesh')}: key '{prefix}.mesh' = {show_value(t['mesh'])}"
    values["params"] = tuple(sorted(params.items()))
    values.update(_checked(ctx, t, OBJECTS, prefix, ("translate", "rotate", "scale", "normals")))
    if "material" in t:
        table = check_table(ctx, f"{prefix}.material", t["material"], MATERIAL.written)
        values["material"] = _parse_material(ctx, table, f"{prefix}.material")
    values.update(_checked(ctx, t, OBJECTS, prefix, ("name",)))
    return SceneObject(**values)


def _array_of_tables(ctx: Ctx, data: dict, key: str) -> list:
    if not isinstance(data[key], list):
        raise ctx.fail(key, data[key], f"an array of tables, each written [[{key}]], was expected")
    return data[key]


def _check_light_block(ctx: Ctx, lights: list[Light]) -> None:
    """All lights live in one uniform block, so their number is bounded by what every GL 3.3 driver supports."""
    used = LIGHTS_HEADER_BYTES + sum(LIGHT_BLOCK_BYTES[light.type] for light in lights)
    if used > MAX_UNIFORM_BLOCK_BYTES:
        counts = ", ".join(f"{sum(l.type == t for l in lights)} {t}" for t in LIGHT_TYPES)
        room = MAX_UNIFORM_BLOCK_BYTES - LIGHTS_HEADER_BYTES
        most = {t: room // LIGHT_BLOCK_BYTES[t] for t in ("spot", "directional")}
        raise SceneError(f"{ctx.path}: [[lights]] holds {len(lights)} lights ({counts}), which need {used} bytes of "
                         f"uniform block; at most {MAX_UNIFORM_BLOCK_BYTES} bytes (e.g. {most['spot']} spot or "
                         f"{most['directional']} directional lights) were expected, the size every OpenGL 3.3 "
                         "driver supports.")


def parse_scene(data: dict, path: Path, text: str = "", origins: Mapping[str, str] | None = None) -> Scene:
    """Validate a parsed TOML document and build a `Scene`; `path` is used for messages and mesh paths.

    `origins` maps key paths whose values came from elsewhere (`--set`) to a name for messages.
    """
    path = Path(path)
    ctx = Ctx(path, text, origins)
    if not isinstance(data, dict):
        raise SceneError(f"{path}: a scene is a TOML document (a table of tables), not {show_value(data)}.")
    _check_keys(ctx, data, TOP_KEYS, "", "a scene file (its tables are [render], [camera], [ambient], [[lights]] "
                                         "and [[objects]])")
    render = RenderSettings()
    if "render" in data:
        render = _parse_render(ctx, check_table(ctx, "render", data["render"], RENDER.written))
    camera = Camera()
    if "camera" in data:
        camera = _parse_camera(ctx, check_table(ctx, "camera", data["camera"], CAMERA.written))
    ambient = AMBIENT.default("color")
    if "ambient" in data:
        amb = check_table(ctx, "ambient", data["ambient"], AMBIENT.written)
        _check_keys(ctx, amb, AMBIENT.names, "ambient", AMBIENT.written)
        ambient = _checked(ctx, amb, AMBIENT, "ambient", AMBIENT.names).get("color", ambient)
    lights = []
    if "lights" in data:
        for i, lt in enumerate(_array_of_tables(ctx, data, "lights")):
            lights.append(_parse_light(ctx, check_table(ctx, f"lights[{i}]", lt, LIGHTS.written), f"lights[{i}]"))
        _check_light_block(ctx, lights)
    objects = []
    if "objects" in data:
        tables = _array_of_tables(ctx, data, "objects")
        if len(tables) > MAX_OBJECTS:
            raise ctx.error("objects", f"[[objects]] holds {len(tables):,} objects; at most {MAX_OBJECTS:,} were "
                                       "expected (each is a draw call and a mesh to keep)")
        for i, ot in enumerate(tables):
            objects.append(_parse_object(ctx, check_table(ctx, f"objects[{i}]", ot, OBJECTS.written), f"objects[{i}]"))
        counts = [(f"objects[{i}]", _triangles(o.primitive, dict(o.params))) for i, o in enumerate(objects)
                  if o.primitive is not None]
        too_many = scene_triangles_error(lambda: ctx.where("objects[0]"), counts, complete=len(counts) == len(objects))
        if too_many is not None:
            raise too_many
    if not objects:
        ctx.warn("objects", "the scene has no objects; the image will show only the background")
    return Scene(render=render, camera=camera, ambient=ambient, lights=tuple(lights), objects=tuple(objects), path=path,
                 text=text)
