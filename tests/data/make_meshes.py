"""Write the tiny test meshes with supplied vertex normals: `python tests/data/make_meshes.py`.

The two stored meshes carry normals of the smooth surface they sample, which differ from the averages of their
face normals, so a renderer that ignored the file's normals would shade them visibly differently.

The hard-edged meshes (`hard_box`, `capped_cylinder`) give one position a different normal on each face, as
modelling programs export them (`f 1//1 4//1 3//1 2//1`); the tests write them where they need them, at the sizes
and rotations they test, with `write_obj_corners`. Their normals are the analytic ones, written exactly (repr).
"""

from __future__ import annotations

import math
from pathlib import Path

HERE = Path(__file__).resolve().parent


def wavy_patch(n: int = 8) -> tuple[list[tuple[float, ...]], list[tuple[float, ...]], list[tuple[int, int, int]]]:
    """A square height field y = a·sin(πx)·cos(πz/2) on [-1, 1]², facing +Y, with its analytic normals."""
    a = 0.25
    verts, norms, faces = [], [], []
    for i in range(n + 1):
        for k in range(n + 1):
            x, z = -1 + 2 * i / n, -1 + 2 * k / n
            y = a * math.sin(math.pi * x) * math.cos(math.pi * z / 2)
            dydx = a * math.pi * math.cos(math.pi * x) * math.cos(math.pi * z / 2)
            dydz = -a * math.pi / 2 * math.sin(math.pi * x) * math.sin(math.pi * z / 2)
            length = math.sqrt(dydx * dydx + 1 + dydz * dydz)
            verts.append((x, y, z))
            norms.append((-dydx / length, 1 / length, -dydz / length))
    for i in range(n):
        for k in range(n):
            v00, v01 = i * (n + 1) + k, i * (n + 1) + k + 1
            v10, v11 = v00 + n + 1, v01 + n + 1
            faces += [(v00, v01, v11), (v00, v11, v10)]
    return verts, norms, faces


def faceted_cylinder(sides: int = 8) -> tuple[list[tuple[float, ...]], list[tuple[float, ...]], list[tuple[int, int, int]]]:
    """An open cylinder of radius 0.8 and height 1.6 around Y whose normals tilt up by 30° (as on a cone)."""
    tilt = math.radians(30)
    verts, norms, faces = [], [], []
    for s in range(sides):
        phi = 2 * math.pi * s / sides
        c, si = math.cos(phi), -math.sin(phi)
        for y in (-0.8, 0.8):
            verts.append((0.8 * c, y, 0.8 * si))
            norms.append((math.cos(tilt) * c, math.sin(tilt), math.cos(tilt) * si))
    for s in range(sides):
        a, b = 2 * s, 2 * s + 1
        c, d = (2 * s + 2) % (2 * sides), (2 * s + 3) % (2 * sides)
        faces += [(a, c, d), (a, d, b)]
    return verts, norms, faces


def write_ply(path: Path, verts, norms, faces) -> None:
    lines = ["ply", "format ascii 1.0", f"element vertex {len(verts)}", "property float x", "property float y",
             "property float z", "property float nx", "property float ny", "property float nz",
             f"element face {len(faces)}", "property list uchar int vertex_indices", "end_header"]
    lines += [" ".join(f"{c:.6f}" for c in (*v, *n)) for v, n in zip(verts, norms)]
    lines += ["3 " + " ".join(str(i) for i in f) for f in faces]
    path.write_text("\n".join(lines) + "\n")


def write_obj(path: Path, verts, norms, faces) -> None:
    lines = ["# made by tests/data/make_meshes.py: vertex normals tilted 30 degrees up from the faces"]
    lines += [f"v {v[0]:.6f} {v[1]:.6f} {v[2]:.6f}" for v in verts]
    lines += [f"vn {n[0]:.6f} {n[1]:.6f} {n[2]:.6f}" for n in norms]
    lines += ["f " + " ".join(f"{i + 1}//{i + 1}" for i in f) for f in faces]
    path.write_text("\n".join(lines) + "\n")


Corner = tuple[int, int]
"""A face corner: (position index, normal index), both from 0."""


def rotation(degrees: tuple[float, float, float]) -> list[list[float]]:
    """Rz · Ry · Rx for angles in degrees, as nested lists (no NumPy: this file writes data, plainly)."""
    rx, ry, rz = (math.radians(a) for a in degrees)
    cx, sx, cy, sy, cz, sz = math.cos(rx), math.sin(rx), math.cos(ry), math.sin(ry), math.cos(rz), math.sin(rz)
    return [[cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx],
            [sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx],
            [-sy, cy * sx, cy * cx]]


def _turn(m: list[list[float]], v: tuple[float, ...]) -> tuple[float, float, float]:
    return tuple(sum(m[i][j] * v[j] for j in range(3)) for i in range(3))


def hard_box(size: tuple[float, float, float] = (2.0, 2.0, 2.0), degrees: tuple[float, float, float] = (0, 0, 0)):
    """A box centred at the origin, rotated by `degrees`: 8 positions, 6 normals (one per face), 6 quads whose
    corners each name their face's normal; counter-clockwise seen from outside."""
    m = rotation(degrees)
    half = [s / 2 for s in size]
    verts = [_turn(m, (x * half[0], y * half[1], z * half[2])) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
    axes = [(-1, 0, 0), (1, 0, 0), (0, -1, 0), (0, 1, 0), (0, 0, -1), (0, 0, 1)]
    norms = [_turn(m, a) for a in axes]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    faces = [[(v, n) for v in quad] for n, quad in enumerate(quads)]
    return verts, norms, faces


def capped_cylinder(sides: int = 16, radius: float = 0.8, height: float = 1.6):
    """A closed cylinder around Y: smooth sides (one radial normal per side column, shared by both of its quads)
    and hard caps (one n-gon each, every corner with the axial normal), counter-clockwise seen from outside."""
    verts, norms = [], []
    for s in range(sides):
        phi = 2 * math.pi * s / sides
        c, si = math.cos(phi), -math.sin(phi)
        verts += [(radius * c, -height / 2, radius * si), (radius * c, height / 2, radius * si)]
        norms.append((c, 0.0, si))
    down, up = sides, sides + 1
    norms += [(0.0, -1.0, 0.0), (0.0, 1.0, 0.0)]
    faces = []
    for s in range(sides):
        t = (s + 1) % sides
        faces.append([(2 * s, s), (2 * t, t), (2 * t + 1, t), (2 * s + 1, s)])
    faces.append([(2 * s + 1, up) for s in range(sides)])
    faces.append([(2 * s, down) for s in reversed(range(sides))])
    return verts, norms, faces


def write_obj_corners(path: Path, verts, norms, faces: list[list[Corner]]) -> Path:
    """OBJ with `f v//vn` corners, numbers written exactly (repr)."""
    lines = ["# made by tests/data/make_meshes.py: one normal per face corner"]
    lines += [f"v {x!r} {y!r} {z!r}" for x, y, z in verts]
    lines += [f"vn {x!r} {y!r} {z!r}" for x, y, z in norms]
    lines += ["f " + " ".join(f"{v + 1}//{n + 1}" for v, n in face) for face in faces]
    path.write_text("\n".join(lines) + "\n")
    return path


if __name__ == "__main__":
    write_ply(HERE / "wavy_patch.ply", *wavy_patch())
    write_obj(HERE / "tilted_cylinder.obj", *faceted_cylinder())
