"""A scene prepared for drawing, the `DrawList`: matrices and eye-space lights in float64, shared by every renderer
(what one image draws; not the picture, nor a window's screen frame).

Lighting happens in eye space. The model-view matrix is composed here in float64, so an object far
from the origin (with the camera near it) loses no precision before the float32 upload.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from numbers import Integral

import numpy as np

from . import modes as registry
from .errors import ArgumentError, MeshError
from .features import Features, features_of
from .meshes import Mesh, build_mesh, model_matrix, normal_matrix
from .scene import SPECULAR_MODELS, Light, Material, Scene, SceneObject, limits
from .scene.checks import scene_triangles_error


def _cross(a: tuple[float, float, float], b: tuple[float, float, float]) -> tuple[float, float, float]:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _normalized(v: tuple[float, float, float]) -> tuple[float, float, float]:
    n = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    return (v[0] / n, v[1] / n, v[2] / n) if n > 0 else v


def view_matrix(scene: Scene) -> np.ndarray:
    """gluLookAt as a column-vector float64 matrix, in plain floats (pyrr's create_look_at, which gives the same
    matrix transposed, cost 0.7 ms a frame)."""
    cam = scene.camera
    eye = tuple(float(v) for v in cam.position)
    f = _normalized(tuple(float(t) - e for t, e in zip(cam.target, eye)))
    side = _normalized(_cross(f, tuple(float(v) for v in cam.up)))
    up = _cross(side, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = side, up, (-f[0], -f[1], -f[2])
    m[:3, 3] = (-sum(a * b for a, b in zip(side, eye)), -sum(a * b for a, b in zip(up, eye)),
                sum(a * b for a, b in zip(f, eye)))
    return m


def projection_matrix(scene: Scene, size: tuple[int, int]) -> np.ndarray:
    """gluPerspective for the image's aspect ratio, column-vector float64: eye-space depths -near and -far go to
    normalized depths -1 and +1."""
    cam = scene.camera
    top = cam.near * np.tan(cam.fov_y * np.pi / 360.0)
    right = top * (size[0] / size[1])
    depth = cam.far - cam.near
    return np.array([[2.0 * cam.near / (2.0 * right), 0.0, 0.0, 0.0], [0.0, 2.0 * cam.near / (2.0 * top), 0.0, 0.0],
                     [0.0, 0.0, -(cam.far + cam.near) / depth, -2.0 * cam.far * cam.near / depth],
                     [0.0, 0.0, -1.0, 0.0]])


@dataclass(frozen=True, eq=False)
class EyeLight:
    """A light in eye space: `to_light` is the unit vector towards a directional light; `axis` a spot's direction."""

    type: str
    color: np.ndarray
    position: np.ndarray
    to_light: np.ndarray
    axis: np.ndarray
    attenuation: np.ndarray
    cos_cutoff: float
    exponent: float
    cutoff: float = 0.0
    """A spot's cone half-angle in degrees, as the scene writes it (the shaders compare with cos_cutoff; a shader
    folder may read the angle itself, as exercise 04 does)."""


@dataclass(frozen=True, eq=False)
class DrawItem:
    """One object ready to draw: its mesh, material and float64 matrices."""

    obj: SceneObject
    mesh: Mesh
    material: Material
    modelview: np.ndarray
    normal_matrix: np.ndarray
    cull_back: bool


@dataclass(frozen=True, eq=False)
class DrawList:
    """Everything a renderer needs for one image.

    The draw list and its parts compare by identity (`eq=False`): a generated `==` of their arrays has no single
    truth value, and a generated hash fails on them."""

    scene: Scene
    size: tuple[int, int]
    mode: str
    features: Features
    projection: np.ndarray
    view: np.ndarray
    ambient: np.ndarray
    lights: tuple[EyeLight, ...]
    items: tuple[DrawItem, ...]


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(v))
    return v / n if n > 0 else v


def eye_light(light: Light, view: np.ndarray) -> EyeLight:
    """Transform a light to eye space: positions by the view matrix, directions by its rotation."""
    rot = view[:3, :3]
    pos = view @ np.array([*light.position, 1.0])
    direction = _unit(rot @ np.array(light.direction, float))
    return EyeLight(
        type=light.type,
        color=np.array(light.color, float),
        position=pos[:3],
        to_light=-direction,
        axis=direction,
        attenuation=np.array(light.attenuation, float),
        cos_cutoff=math.cos(math.radians(light.cutoff)),
        exponent=float(light.exponent),
        cutoff=float(light.cutoff),
    )


def pixel_rectangle(draw_list: DrawList, item: DrawItem, points: np.ndarray) -> tuple[int, int, int, int] | None:
    """The pixel rectangle (x, y, w, h; GL's y up, not clipped to the image) holding every pixel that triangles
    spanned by `points` (model space, e.g. the item's vertices) can cover in the draw list's image, with a pixel of
    margin; None where a point reaches the camera's near plane, so any pixel may be covered."""
    eye = points @ item.modelview[:3, :3].T + item.modelview[:3, 3]
    if eye[:, 2].max() >= -draw_list.scene.camera.near:
        return None
    projection = draw_list.projection
    clip = eye @ projection[:, :3].T + projection[:, 3]
    ndc = clip[:, :2] / clip[:, 3:4]
    (x0, y0), (x1, y1) = ndc.min(axis=0).tolist(), ndc.max(axis=0).tolist()
    w, h = draw_list.size
    left, bottom = math.floor((x0 + 1.0) / 2.0 * w) - 1, math.floor((y0 + 1.0) / 2.0 * h) - 1
    right, top = math.ceil((x1 + 1.0) / 2.0 * w) + 1, math.ceil((y1 + 1.0) / 2.0 * h) + 1
    return left, bottom, right - left, top - bottom


def checked_size(size: object) -> tuple[int, int]:
    """`size` as (width, height), each an integer from 1 to `limits.MAX_SIZE` (the scene file's rule)."""
    expected = f"(width, height), two integers from 1 to {limits.MAX_SIZE} (pixels), was expected"
    if isinstance(size, (str, bytes)) or not hasattr(size, "__len__") or len(size) != 2:
        raise ArgumentError(f"size={size!r}: {expected}.")
    for v in size:
        if isinstance(v, bool) or not isinstance(v, Integral) or not 1 <= v <= limits.MAX_SIZE:
            raise ArgumentError(f"size={size!r}: {expected}.")
    return (int(size[0]), int(size[1]))


def check_overrides(mode: object = None, specular: object = None, size: object = None) -> dict:
    """The Python API's `mode`, `specular` and `size` overrides (None: the scene's), checked by the rules the
    scene file and the command line apply; an `ArgumentError` names the argument, its value and what was expected."""
    changes: dict = {}
    if mode is not None:
        if not isinstance(mode, str) or mode not in registry.names():
            raise ArgumentError(f"mode={mode!r}: one of {', '.join(map(repr, registry.names()))} was expected.")
        changes["mode"] = mode
    if specular is not None:
        if not isinstance(specular, str) or specular not in SPECULAR_MODELS:
            raise ArgumentError(f"specular={specular!r}: one of {', '.join(map(repr, SPECULAR_MODELS))} "
                                "(or None: the scene's) was expected.")
        changes["specular"] = specular
    if size is not None:
        changes["size"] = checked_size(size)
    return changes


def same_but_camera(a: Scene, b: Scene) -> bool:
    """Whether two scenes can differ in their camera only (every other part the same object): a draw list of one
    then turns into a draw list of the other with `moved`."""
    return (a.render is b.render and a.objects is b.objects and a.lights is b.lights and a.ambient is b.ambient
            and a.path is b.path)


def with_camera(scene: Scene, camera) -> Scene:
    """`scene` with `camera`, every other part the same object (`same_but_camera` holds): no validation, no
    `dataclasses.replace`."""
    out = object.__new__(Scene)
    out.__dict__.update(scene.__dict__)
    object.__setattr__(out, "camera", camera)
    return out


def moved(draw_list: DrawList, scene: Scene, models: tuple[np.ndarray, ...]) -> DrawList:
    """`draw_list` seen from `scene`'s camera, where `same_but_camera(draw_list's source, scene)`: only the view
    matrix, the model-view and normal matrices and the eye-space lights are computed again (`models`: each item's
    model matrix); the meshes, materials, features and, unless the lens changed, the projection are kept."""
    view = view_matrix(scene)
    old = draw_list.scene.camera
    cam = scene.camera
    same_lens = (old.fov_y, old.near, old.far) == (cam.fov_y, cam.near, cam.far)
    shown = with_camera(draw_list.scene, cam)
    items = []
    for item, model in zip(draw_list.items, models):
        mv = view @ model
        items.append(DrawItem(item.obj, item.mesh, item.material, mv, normal_matrix(mv), item.cull_back))
    projection = draw_list.projection if same_lens else projection_matrix(shown, draw_list.size)
    return DrawList(scene=shown, size=draw_list.size, mode=draw_list.mode, features=draw_list.features,
                    projection=projection, view=view, ambient=draw_list.ambient,
                    lights=tuple(eye_light(l, view) for l in scene.lights), items=tuple(items))


def prepare(scene: Scene, mode: str | None = None, specular: str | None = None,
            size: tuple[int, int] | None = None, guards: bool = True) -> DrawList:
    """Resolve overrides (checked: `ArgumentError`), build meshes and matrices, and decide the feature set."""
    if not isinstance(scene, Scene):
        raise ArgumentError(f"a Scene was expected (load one with load_scene(path)), not {type(scene).__name__}.")
    changes = check_overrides(mode, specular, size)
    if changes:
        scene = scene.with_render(**changes)
    r = scene.render
    view = view_matrix(scene)
    items = []
    counts: list[tuple[str, int]] = []
    total = 0
    for i, obj in enumerate(scene.objects):
        try:
            mesh = build_mesh(obj, f"{scene.path or 'scene'}: objects[{i}]" if obj.primitive else "")
        except MeshError as exc:
            if obj.mesh is None or not obj.origin:
                raise
            raise MeshError(f"{obj.origin}: {exc}") from None
        counts.append((f"objects[{i}]", mesh.triangle_count))
        total += mesh.triangle_count
        if total > limits.MAX_SCENE_TRIANGLES:
            raise scene_triangles_error(str(scene.path or "scene"), counts, complete=i + 1 == len(scene.objects))
        mv = view @ model_matrix(obj)
        cull_back = r.cull == "back" or (r.cull == "auto" and mesh.closed and not r.two_sided)
        items.append(DrawItem(obj, mesh, obj.material, mv, normal_matrix(mv), cull_back))
    return DrawList(
        scene=scene,
        size=r.size,
        mode=r.mode,
        features=features_of(scene, guards=guards),
        projection=projection_matrix(scene, r.size),
        view=view,
        ambient=np.array(scene.ambient, float),
        lights=tuple(eye_light(l, view) for l in scene.lights),
        items=tuple(items),
    )


def check_drawable(scene: Scene) -> None:
    """Raise what drawing `scene` would raise (a mesh that does not build, too many triangles), drawing nothing:
    the window and the notebook check a scene so before they take it."""
    prepare(scene, size=(1, 1))
