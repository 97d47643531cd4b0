"""Fuzzing the two doors user data comes in by: the scene loader and mesh loading.

Any input either loads or raises the project's own error (`LabError`) with a message; nothing else may
escape. Scenes that load must also prepare (matrices, meshes) without a floating-point error, since
conftest makes NumPy raise on overflow and invalid operations. Examples are derandomized, so a run is
reproducible and CI sees the same few thousand inputs every time.
"""

from __future__ import annotations

import atexit
import json
import math
import re
import shutil
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from shading_lab.errors import LabError
from shading_lab.draw_list import prepare
from shading_lab.meshes import build_mesh, clear_mesh_cache
from shading_lab.scene import (LIGHT_TYPES, MODES, NORMAL_METHODS, PRIMITIVES, Scene, SceneObject, load_scene,
                               parse_scene)

FUZZ = settings(deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much])
WORK = Path(tempfile.mkdtemp(prefix="shading-lab-fuzz-"))
atexit.register(shutil.rmtree, WORK, ignore_errors=True)
MESH = WORK / "mesh.obj"
MESH.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
OUTCOMES: dict[str, dict[str, int]] = {}


def _count(test: str, outcome: str) -> None:
    OUTCOMES.setdefault(test, {}).setdefault(outcome, 0)
    OUTCOMES[test][outcome] += 1


def _check_error(exc: LabError) -> None:
    """A user-facing error has a non-empty, one-paragraph-able message."""
    text = str(exc).strip()
    assert text, f"{type(exc).__name__} without a message"


# --------------------------------------------------------------------------------------------
# Scene values: mostly valid, sometimes anything


finite = st.floats(-20, 20, allow_nan=False)
anything = st.recursive(
    st.none().map(lambda _: "") | st.booleans() | st.integers(-(10**20), 10**20) | st.floats()
    | st.text(max_size=12) | st.sampled_from([10**400, -(10**400), 1e308, -1e-320, 1e15, 1e16]),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=3),
    max_leaves=8,
)


def vec(lo: float = -20, hi: float = 20) -> st.SearchStrategy:
    return st.lists(st.floats(lo, hi, allow_nan=False), min_size=3, max_size=3)


colour = st.lists(st.floats(0, 1.5), min_size=3, max_size=3)


def scene_strategy(noisy: bool) -> st.SearchStrategy:
    """Scene dicts shaped like the format; `noisy` ones have wrong values, foreign keys and broken objects."""

    def maybe(good: st.SearchStrategy) -> st.SearchStrategy:
        return st.one_of(good, good, good, good, anything) if noisy else good

    def table(fields: dict[str, st.SearchStrategy], required: tuple[str, ...] = ()) -> st.SearchStrategy:
        values = {k: maybe(v) for k, v in fields.items()}
        foreign = st.sampled_from([*fields, "shininess", "color", "x", ""])
        suffix = st.sampled_from(["", "s", "_"])

        @st.composite
        def build(draw):
            out = {k: draw(v) for k, v in values.items() if (k in required and not noisy) or draw(st.booleans())}
            if noisy and draw(st.integers(0, 9)) == 0:
                out[draw(foreign) + draw(suffix)] = draw(anything)
            return out

        return build()

    render = table({
        "size": st.lists(st.integers(1, 64), min_size=2, max_size=2), "background": colour,
        "mode": st.sampled_from(MODES), "specular": st.sampled_from(["phong", "blinn"]), "gamma": st.floats(0.5, 3),
        "terms": st.lists(st.sampled_from(["ambient", "diffuse", "specular"]), max_size=3),
        "two_sided": st.booleans(), "cull": st.sampled_from(["auto", "back", "none"]),
    })
    camera = table({
        "position": vec(), "target": vec(), "up": vec(), "fov_y": st.floats(1, 179),
        "near": st.floats(0.01, 1), "far": st.floats(1.5, 1000),
    })
    point = {"color": colour, "position": vec(), "attenuation": st.lists(st.floats(0, 2), min_size=3, max_size=3)}
    cone = {"direction": vec(), "cutoff": st.floats(0, 90), "exponent": st.floats(0, 64)}
    lights = {
        "directional": table({"color": colour, "direction": vec()}),
        "point": table(point),
        "spot": table({**point, **cone}),
    }
    material = table({"ka": colour, "kd": colour, "ks": colour, "shininess": st.floats(0, 200)})
    placement = table({
        "translate": vec(), "rotate": vec(-360, 360), "scale": st.one_of(st.floats(0.1, 3), vec(-3, 3)),
        "normals": st.sampled_from(NORMAL_METHODS), "material": material, "name": st.text(max_size=8),
    })
    params = {name: table({k: st.integers(0, 3) if isinstance(d, int) else st.floats(0.1, 3)
                           for k, d in defaults.items()}) for name, defaults in PRIMITIVES.items()}
    primitive = maybe(st.sampled_from(sorted(PRIMITIVES)))
    mesh = st.sampled_from([MESH.name, "missing.obj", "mesh.xyz", "..", "mesh.OBJ", "\0.obj"]) if noisy \
        else st.just(MESH.name)
    kinds = st.sampled_from(["primitive"] * 4 + ["mesh", "both", "neither"] if noisy else ["primitive"] * 4 + ["mesh"])
    light_type = maybe(st.sampled_from(LIGHT_TYPES))

    @st.composite
    def light(draw):
        kind = draw(light_type)
        out = draw(lights.get(kind, lights["spot"])) if isinstance(kind, str) else draw(lights["spot"])
        if not noisy or draw(st.integers(0, 9)):
            out["type"] = kind
        return out

    @st.composite
    def scene_object(draw):
        kind = draw(kinds)
        obj = draw(placement)
        if kind in ("primitive", "both"):
            prim = obj["primitive"] = draw(primitive)
            if isinstance(prim, str) and prim in params:
                obj.update(draw(params[prim]))
        if kind in ("mesh", "both"):
            obj["mesh"] = draw(mesh)
        return obj

    top = [("render", maybe(render)), ("camera", maybe(camera)), ("ambient", maybe(table({"color": colour})))]
    light_list = maybe(st.lists(light(), max_size=3))
    object_list = maybe(st.lists(scene_object(), min_size=0 if noisy else 1, max_size=2))

    @st.composite
    def scene(draw):
        out: dict = {}
        for key, strategy in top:
            if draw(st.booleans()):
                out[key] = draw(strategy)
        if draw(st.booleans()):
            out["lights"] = draw(light_list)
        out["objects"] = draw(object_list)
        if noisy and draw(st.integers(0, 14)) == 0:
            out[draw(st.sampled_from(["rendr", "light", "object", "materials"]))] = draw(anything)
        return out

    return scene()


scene_dict = st.one_of(scene_strategy(noisy=False), scene_strategy(noisy=True))


# --------------------------------------------------------------------------------------------
# TOML text: dicts written out, then mangled


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v) if abs(v) < 10**300 else ("-" if v < 0 else "") + "9" * 400
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(str(k))} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def to_toml(data: dict) -> str:
    """A small TOML writer: plain tables as [name], arrays of tables as [[name]], the rest inline."""
    lines: list[str] = []
    for key, value in data.items():
        if isinstance(value, dict):
            lines.append(f"[{json.dumps(key)}]")
            lines += [f"{json.dumps(str(k))} = {_toml_value(v)}" for k, v in value.items()]
        elif isinstance(value, list) and value and all(isinstance(x, dict) for x in value):
            for item in value:
                lines.append(f"[[{json.dumps(key)}]]")
                sub = {k: v for k, v in item.items() if isinstance(v, dict) and k == "material"}
                lines += [f"{json.dumps(str(k))} = {_toml_value(v)}" for k, v in item.items() if k not in sub]
                for k, v in sub.items():
                    lines.append(f"[{json.dumps(key)}.{k}]")
                    lines += [f"{json.dumps(str(kk))} = {_toml_value(vv)}" for kk, vv in v.items()]
        else:
            lines.insert(0, f"{json.dumps(key)} = {_toml_value(value)}")
    return "\n".join(lines) + "\n"


TOML_TOKENS = ["[", "]", "[[", "]]", "{", "}", "=", ",", '"', "'", '"""', "\n", "#", ".", "-", "1e400",
               "nan", "inf", "true", "1979-05-27T07:32:00Z", "0x1F", "1_000", "\\u0000", "\\", "9" * 5000,
               "[" * 300, "{a=" * 300, "\ufeff", "\r", "\x00", "\x7f", "é"]


@st.composite
def toml_text(draw):
    if draw(st.integers(0, 4)) == 0:
        alphabet = st.sampled_from(list("[]{}=,.\"'#\n abcdefgsizemode0123456789-+e_"))
        return draw(st.text(alphabet=alphabet, max_size=200))
    text = to_toml(draw(scene_dict))
    for _ in range(draw(st.integers(0, 3))):
        i = draw(st.integers(0, len(text)))
        op = draw(st.sampled_from(["insert", "delete", "replace"]))
        token = draw(st.sampled_from(TOML_TOKENS) | st.text(max_size=4))
        if op == "insert":
            text = text[:i] + token + text[i:]
        elif op == "delete":
            text = text[:i] + text[i + draw(st.integers(1, 12)):]
        else:
            text = text[:i] + token + text[i + len(token):]
    return text


def _prepare_loaded(scene: Scene) -> None:
    """A loaded scene must also turn into meshes and finite matrices."""
    draw_list = prepare(scene, size=(8, 6))
    assert np.isfinite(draw_list.projection).all() and np.isfinite(draw_list.view).all()
    for item in draw_list.items:
        assert np.isfinite(item.modelview).all() and np.isfinite(item.normal_matrix).all()


def _scene_outcome(test: str, load) -> None:
    """Load; a scene that loads must prepare; a failure must be a LabError with a message."""
    try:
        scene = load()
    except LabError as exc:
        _check_error(exc)
        _count(test, "SceneError")
        return
    _count(test, "loaded")
    try:
        _prepare_loaded(scene)
    except LabError as exc:
        _check_error(exc)
        _count(test, "prepare: LabError")


def _assert_mix(test: str, least: int) -> None:
    """The generator must exercise both outcomes, or the fuzz proves little."""
    seen = OUTCOMES.get(test, {})
    assert seen.get("loaded", 0) >= least and seen.get("SceneError", seen.get("MeshError", 0)) >= least, seen


@pytest.mark.slow
def test_fuzz_parse_scene_dicts():
    @settings(FUZZ, max_examples=1200)
    @given(scene_dict)
    def run(data):
        _scene_outcome("dicts", lambda: parse_scene(data, WORK / "fuzz.toml", to_toml(data)))

    run()
    _assert_mix("dicts", 200)


@pytest.mark.slow
def test_fuzz_load_scene_text():
    path = WORK / "fuzz-text.toml"

    @settings(FUZZ, max_examples=1200)
    @given(toml_text())
    def run(text):
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        _scene_outcome("text", lambda: load_scene(path))

    run()
    _assert_mix("text", 100)


def test_fuzz_load_scene_bytes():
    path = WORK / "fuzz-bytes.toml"

    @settings(FUZZ, max_examples=200)
    @given(st.binary(max_size=300))
    def run(raw):
        path.write_bytes(raw)
        _scene_outcome("bytes", lambda: load_scene(path))

    run()


# --------------------------------------------------------------------------------------------
# Meshes: valid files of each format, then mangled; and plain random bytes


@st.composite
def triangles(draw):
    n = draw(st.integers(3, 7))
    vertices = [[draw(finite) for _ in range(3)] for _ in range(n)]
    faces = [[draw(st.integers(0, n - 1)) for _ in range(3)] for _ in range(draw(st.integers(1, 6)))]
    return vertices, faces


def encode(fmt: str, vertices: list, faces: list, flavour: int) -> bytes:
    """A mesh file in `fmt`; `flavour` picks ASCII or binary, with or without normals."""
    normals = [[0.0, 0.0, 1.0]] * len(vertices)
    if fmt == "obj":
        text = "".join(f"v {x!r} {y!r} {z!r}\n" for x, y, z in vertices)
        if flavour % 2:
            text += "".join("vn 0 0 1\n" for _ in vertices)
            text += "".join(f"f {a + 1}//{a + 1} {b + 1}//{b + 1} {c + 1}//{c + 1}\n" for a, b, c in faces)
        else:
            text += "".join(f"f {a - len(vertices)} {b + 1} {c + 1}\n" for a, b, c in faces)
        return text.encode()
    if fmt == "off":
        return (f"OFF\n{len(vertices)} {len(faces)} 0\n" + "".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in vertices)
                + "".join(f"3 {a} {b} {c}\n" for a, b, c in faces)).encode()
    if fmt == "stl":
        tris = [[vertices[i] for i in face] for face in faces]
        if flavour % 2:
            return (b"\0" * 80 + struct.pack("<I", len(tris))
                    + b"".join(struct.pack("<12fH", 0, 0, 1, *(c for v in t for c in v), 0) for t in tris))
        body = "".join("facet normal 0 0 1\nouter loop\n" + "".join(f"vertex {x!r} {y!r} {z!r}\n" for x, y, z in t)
                       + "endloop\nendfacet\n" for t in tris)
        return f"solid fuzz\n{body}endsolid fuzz\n".encode()
    with_normals = flavour % 2 == 1
    binary = flavour // 2 % 2 == 1
    props = "".join(f"property float {a}\n" for a in ("x", "y", "z", *(("nx", "ny", "nz") if with_normals else ())))
    header = (f"ply\nformat {'binary_little_endian' if binary else 'ascii'} 1.0\nelement vertex {len(vertices)}\n"
              f"{props}element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n").encode()
    rows = [v + (n if with_normals else []) for v, n in zip(vertices, normals)]
    if binary:
        return header + b"".join(struct.pack(f"<{len(r)}f", *r) for r in rows) + \
            b"".join(struct.pack("<B3i", 3, *f) for f in faces)
    return header + "".join(" ".join(repr(x) for x in r) + "\n" for r in rows).encode() + \
        "".join(f"3 {a} {b} {c}\n" for a, b, c in faces).encode()


EXTREMES = ["nan", "inf", "-inf", "1e400", "1e300", "-1e300", "3.4e38", "1e16", "-0", "99999999999999999999",
            "1e-400", "0x10", "", "-1", "2147483648", "4294967295", "abc", "1.2.3"]


@st.composite
def mesh_file(draw, fmt: str):
    if draw(st.integers(0, 9)) == 0:
        return draw(st.binary(max_size=400))
    vertices, faces = draw(triangles())
    data = encode(fmt, vertices, faces, draw(st.integers(0, 3)))
    for _ in range(draw(st.sampled_from([0, 0, 1, 2, 3]))):
        op = draw(st.sampled_from(["none", "truncate", "byte", "insert", "number", "number", "line"]))
        if op == "truncate":
            data = data[:draw(st.integers(0, len(data)))]
        elif op == "byte" and data:
            i = draw(st.integers(0, len(data) - 1))
            data = data[:i] + bytes([draw(st.integers(0, 255))]) + data[i + 1:]
        elif op == "insert":
            i = draw(st.integers(0, len(data)))
            data = data[:i] + draw(st.binary(min_size=1, max_size=8)) + data[i:]
        elif op == "number":
            numbers = list(re.finditer(rb"-?\d+(\.\d+)?(e-?\d+)?", data))
            if numbers:
                m = numbers[draw(st.integers(0, len(numbers) - 1))]
                data = data[:m.start()] + draw(st.sampled_from(EXTREMES)).encode() + data[m.end():]
        elif op == "line":
            lines = data.split(b"\n")
            i = draw(st.integers(0, len(lines) - 1))
            lines.insert(i, lines[i] * draw(st.integers(0, 3)))
            data = b"\n".join(lines)
    return data


def _load_mesh(data: bytes, fmt: str, test: str) -> None:
    path = WORK / f"fuzz.{fmt}"
    path.write_bytes(data)
    try:
        for method in ("average", "face", "file"):
            mesh = build_mesh(SceneObject(mesh=path, normals=method))
            assert mesh.triangle_count > 0
            assert np.isfinite(mesh.vertices).all() and np.isfinite(mesh.normals).all()
            lengths = np.linalg.norm(mesh.normals, axis=1)
            assert np.all((np.abs(lengths - 1) < 1e-6) | (lengths == 0))
            assert mesh.faces.min() >= 0 and mesh.faces.max() < len(mesh.vertices)
        _count(test, "loaded")
    except LabError as exc:
        _check_error(exc)
        _count(test, "MeshError")
    finally:
        clear_mesh_cache()


@pytest.mark.parametrize("fmt", ["obj", "stl", "ply", "off"])
def test_fuzz_mesh_files(fmt):
    @settings(FUZZ, max_examples=300)
    @given(mesh_file(fmt))
    def run(data):
        _load_mesh(data, fmt, f"mesh {fmt}")

    run()
    _assert_mix(f"mesh {fmt}", 40)


PATHOLOGICAL = {
    "ply_huge_count.ply": b"ply\nformat ascii 1.0\nelement vertex 2147483647\nproperty float x\nproperty float y\n"
                          b"property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                          b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "ply_binary_huge.ply": b"ply\nformat binary_little_endian 1.0\nelement vertex 2147483647\nproperty float x\n"
                           b"property float y\nproperty float z\nelement face 1000000000\n"
                           b"property list uchar int vertex_indices\nend_header\n" + b"\0" * 100,
    "ply_list_4g.ply": b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                       b"property float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n"
                       + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + struct.pack("<I", 2**32 - 1) + b"\0" * 12,
    "stl_claims_4g.stl": b"\0" * 80 + struct.pack("<I", 2**32 - 1) + b"\0" * 50,
    "off_huge_count.off": b"OFF\n1000000000 1000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "obj_face_150k.obj": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf " + b" ".join([b"1", b"2", b"3"] * 50000) + b"\n",
    "obj_million_vertices.obj": b"v 0 0 0\n" * 1_000_000 + b"f 1 2 3\n",
    "obj_huge_coordinates.obj": b"v 1e300 0 0\nv 0 1e300 0\nv 0 0 1e300\nf 1 2 3\n",
    "random_20MB.stl": np.random.default_rng(7).bytes(20_000_000),
    "obj_long_line.obj": b"v " + b"1" * 5_000_000 + b" 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
}


def test_pathological_meshes_do_not_hang():
    """Huge claimed counts, a 150k-corner face, a million vertices, 20 MB of noise: each answers in seconds.

    Run in a subprocess with a timeout, because a hang inside trimesh's C code could not be interrupted here.
    """
    folder = WORK / "pathological"
    folder.mkdir(exist_ok=True)
    for name, data in PATHOLOGICAL.items():
        (folder / name).write_bytes(data)
    script = (
        "import json, sys, time\nfrom pathlib import Path\nimport numpy as np\nnp.seterr(all='raise')\n"
        "from shading_lab.meshes import build_mesh, clear_mesh_cache\nfrom shading_lab.scene import SceneObject\n"
        "from shading_lab.errors import LabError\n"
        "for p in sorted(Path(sys.argv[1]).iterdir()):\n"
        "    t = time.perf_counter()\n"
        "    try:\n        build_mesh(SceneObject(mesh=p)); outcome = 'loaded'\n"
        "    except LabError as e:\n        outcome = 'LabError'\n"
        "    except Exception as e:\n        outcome = f'{type(e).__name__}: {e}'\n"
        "    clear_mesh_cache()\n"
        "    print(json.dumps([p.name, outcome, time.perf_counter() - t]), flush=True)\n"
    )
    proc = subprocess.run([sys.executable, "-c", script, str(folder)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    results = {name: (outcome, seconds) for name, outcome, seconds in map(json.loads, proc.stdout.splitlines())}
    assert set(results) == set(PATHOLOGICAL)
    for name, (outcome, seconds) in results.items():
        assert outcome in ("loaded", "LabError"), f"{name}: {outcome}"
        assert seconds < 60, f"{name} took {seconds:.1f} s: a hang guard (each answers in about a second)"
    assert results["obj_huge_coordinates.obj"][0] == "LabError"


def test_deeply_nested_toml_is_a_scene_error(tmp_path):
    """tomllib recurses on nested arrays and raises RecursionError near 1000 levels; the loader refuses first."""
    for text in ("a = " + "[" * 5000 + "]" * 5000, "a = " + "{b=" * 3000 + "1" + "}" * 3000,
                 "[render]\nsize = " + "[" * 65 + "1" + "]" * 65):
        path = tmp_path / "deep.toml"
        path.write_text(text)
        with pytest.raises(LabError, match="nested more than"):
            load_scene(path)


def test_huge_integer_is_a_scene_error(tmp_path):
    """A 5000-digit integer makes tomllib raise ValueError and a 400-digit one overflows float(): both are
    answered as scene errors."""
    for digits in (5000, 400):
        path = tmp_path / "big.toml"
        path.write_text(f"[camera]\nfov_y = {'9' * digits}\n")
        with pytest.raises(LabError, match="camera|integer"):
            load_scene(path)


def teardown_module() -> None:
    """Print the outcome counts (visible with -s, and in the report of a failing run)."""
    print("\nfuzz outcomes:", json.dumps(OUTCOMES, indent=1), file=sys.stderr)


# --------------------------------------------------------------------------------------------
# Scenes at the edges of what validation allows render to finite images

EXTREME = st.sampled_from([0.0, 1e15, -1e15, 1e-15, -1e-15, 1e-29, 1e7, -3.0, 0.5, 1.0, 2.0, 123456.0])
EXTREME_VEC = st.lists(EXTREME, min_size=3, max_size=3)
EXTREME_COLOUR = st.lists(EXTREME.map(abs), min_size=3, max_size=3)
POINT_KEYS = {"position": EXTREME_VEC, "attenuation": EXTREME_COLOUR}
SPOT_KEYS = {**POINT_KEYS, "direction": EXTREME_VEC, "cutoff": st.sampled_from([0.0, 1e-10, 45.0, 90.0]),
             "exponent": st.sampled_from([0.0, 1e15, 1e-15, 3.0])}
EDGE_SCENE = st.fixed_dictionaries({
    "render": st.fixed_dictionaries({"size": st.just([8, 6]), "mode": st.sampled_from(["flat", "gouraud", "phong"]),
                                     "specular": st.sampled_from(["phong", "blinn"]), "two_sided": st.booleans()}),
    "camera": st.fixed_dictionaries({"position": EXTREME_VEC, "target": EXTREME_VEC, "up": EXTREME_VEC,
                                     "fov_y": st.sampled_from([1e-10, 0.001, 45.0, 179.999999]),
                                     "near": st.sampled_from([1e-15, 0.1, 1e6]),
                                     "far": st.sampled_from([1e15, 100.0, 1e7])}),
    "ambient": st.fixed_dictionaries({"color": EXTREME_COLOUR}),
    "lights": st.lists(st.one_of(
        st.fixed_dictionaries({"type": st.just("directional"), "color": EXTREME_COLOUR},
                              optional={"direction": EXTREME_VEC}),
        st.fixed_dictionaries({"type": st.just("point"), "color": EXTREME_COLOUR}, optional=POINT_KEYS),
        st.fixed_dictionaries({"type": st.just("spot"), "color": EXTREME_COLOUR}, optional=SPOT_KEYS),
    ), min_size=1, max_size=3),
    "objects": st.lists(st.fixed_dictionaries({
        "primitive": st.sampled_from(["cube", "icosphere", "plane"]), "translate": EXTREME_VEC,
        "scale": EXTREME_VEC, "rotate": EXTREME_VEC,
        "material": st.fixed_dictionaries({"ka": EXTREME_COLOUR, "kd": EXTREME_COLOUR, "ks": EXTREME_COLOUR,
                                           "shininess": st.sampled_from([0.0, 1e15, 1e-15, 40.0])}),
    }), min_size=1, max_size=2),
})


@pytest.mark.slow
def test_scenes_at_the_limits_render_finite_images():
    """Every scene validation accepts, even with numbers at 1e15 and 1e-15, renders without NaN or
    infinity on the GPU (to_8bit would draw those magenta, hiding a bug). Underflow is let
    through here: the float32 upload of a matrix entry like 1e-44 rounds it to 0, which is the right
    answer, and only conftest's strict np.seterr would call it an error; overflow and invalid
    operations still raise."""
    from shading_lab.gpu.renderer import Renderer

    renderer = Renderer(backend="egl")
    try:
        # 1000, not 400: most cameras here sit 1e15 from their target with near 0.1, which the loader refuses
        # (their images were empty: docs/scenes.md, "near and far"), so fewer of the examples render
        @settings(FUZZ, max_examples=1000)
        @given(EDGE_SCENE)
        def run(data):
            try:
                scene = parse_scene(data, WORK / "edge.toml")
            except LabError as exc:
                _check_error(exc)
                _count("edge", "SceneError")
                return
            with np.errstate(under="ignore"):
                image = renderer.render(scene)
            assert np.isfinite(image).all(), "a valid scene rendered NaN or infinity"
            _count("edge", "rendered")

        run()
    finally:
        renderer.release()
    assert OUTCOMES["edge"].get("rendered", 0) >= 80, OUTCOMES["edge"]
