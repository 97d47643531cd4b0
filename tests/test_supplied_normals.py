"""Normals the mesh file supplies per face corner survive loading (OBJ `f v//vn`, glTF primitives), and averaged
normals of such a file are taken over welded positions.

Expectations are independent of the lab's own normal code where it matters: the analytic normals of a
box and a capped cylinder, and the lab's `face` mode (cross products, no file normals) for the rendered box.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from shading_lab.errors import MeshReport, MeshWarning
from shading_lab.image import to_8bit
from shading_lab.meshes import MeshCache, build_mesh, face_normals
from shading_lab.scene import SceneObject
from support.scenes import make_scene
from tests.data.make_meshes import capped_cylinder, hard_box, rotation, write_obj_corners

BOXES = [((2.0, 2.0, 2.0), (0, 0, 0)), ((1.0, 2.5, 0.6), (0, 35, 0)), ((0.4, 0.4, 3.0), (25, -40, 60)),
         ((3.0, 0.2, 1.5), (-70, 10, 15))]
"""(size, rotation in degrees) of the hard-edged boxes."""


def _load(path: Path, normals: str = "file"):
    return build_mesh(SceneObject(mesh=path.resolve(), normals=normals), cache=MeshCache())


def _corner_normals_by_face(mesh) -> np.ndarray:
    """(faces, 3 corners, 3) normals, with the model's own winding (undoing no mirror: none is used here)."""
    return mesh.normals[mesh.faces]


@pytest.mark.parametrize("size, degrees", BOXES)
def test_each_corner_of_a_hard_edged_obj_box_keeps_its_faces_normal(tmp_path, size, degrees):
    path = write_obj_corners(tmp_path / "box.obj", *hard_box(size, degrees))
    mesh = _load(path)
    assert mesh.triangle_count == 12 and len(mesh.vertices) == 24
    expected = np.array(hard_box(size, degrees)[1])
    unit, _ = face_normals(mesh.vertices, mesh.faces)
    # every triangle lies in one face of the box: its three corners carry exactly that face's analytic normal
    owner = np.argmax(unit @ expected.T, axis=1)
    np.testing.assert_allclose(_corner_normals_by_face(mesh), np.repeat(expected[owner][:, None], 3, axis=1),
                               atol=1e-12)
    assert sorted(np.bincount(owner, minlength=6).tolist()) == [2] * 6
    assert mesh.closed, "split corners are welded to decide whether the surface is closed (for culling)"


def test_texture_coordinates_and_materials_do_not_lose_corner_normals(tmp_path):
    """`f v/vt/vn` corners (a square of texture coordinates per face) and one `usemtl` per face, which trimesh
    reads as one part per material: every corner still has its face's normal, all 12 triangles are there."""
    verts, norms, faces = hard_box((1.0, 2.0, 3.0), (10, 20, 30))
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in verts] + [f"vn {x!r} {y!r} {z!r}" for x, y, z in norms]
    lines += ["vt 0 0", "vt 1 0", "vt 1 1", "vt 0 1"]
    for k, face in enumerate(faces):
        lines += [f"usemtl m{k % 2}", "f " + " ".join(f"{v + 1}/{i + 1}/{n + 1}" for i, (v, n) in enumerate(face))]
    (tmp_path / "box.obj").write_text("\n".join(lines) + "\n")
    mesh = _load(tmp_path / "box.obj")
    assert mesh.triangle_count == 12 and len(mesh.vertices) == 24
    unit, _ = face_normals(mesh.vertices, mesh.faces)
    np.testing.assert_allclose(_corner_normals_by_face(mesh), np.repeat(unit[:, None], 3, axis=1), atol=1e-12)


def test_capped_cylinder_sides_are_radial_and_caps_axial(tmp_path):
    sides, radius, height = 16, 0.8, 1.6
    mesh = _load(write_obj_corners(tmp_path / "cylinder.obj", *capped_cylinder(sides, radius, height)))
    corners = mesh.vertices[mesh.faces]
    normals = _corner_normals_by_face(mesh)
    on_cap = np.ptp(corners[..., 1], axis=1) == 0  # a cap triangle's corners share one height
    assert on_cap.sum() == 2 * (sides - 2) and (~on_cap).sum() == 2 * sides
    cap_expected = np.zeros_like(corners[on_cap])
    cap_expected[..., 1] = np.sign(corners[on_cap][..., 1])
    np.testing.assert_allclose(normals[on_cap], cap_expected, atol=1e-12)
    side = corners[~on_cap] * [1, 0, 1] / radius
    np.testing.assert_allclose(normals[~on_cap], side, atol=1e-12)
    # the sides are smooth: a rim position carries the radial normal on the side and the axial one on the cap
    rim = np.isclose(np.abs(mesh.vertices[:, 1]), height / 2)
    assert len(np.unique(np.round(mesh.vertices[rim], 12), axis=0)) == 2 * sides
    assert rim.sum() == 4 * sides


@pytest.mark.parametrize("size, degrees", BOXES[1:3])
def test_angle_normals_of_a_split_box_are_taken_over_welded_positions(tmp_path, size, degrees):
    """A corner of a box touches three faces at right angles: its angle-weighted normal is the diagonal of the
    box's frame, (±1, ±1, ±1)/√3 turned with the box, whatever the box's proportions; the split copies of a
    position (one per face normal) would each give their own face's normal instead."""
    mesh = _load(write_obj_corners(tmp_path / "box.obj", *hard_box(size, degrees)), "angle")
    assert len(mesh.vertices) == 8
    m = np.array(rotation(degrees))
    local = mesh.vertices @ m  # back into the box's frame (m is orthonormal)
    np.testing.assert_allclose(mesh.normals, (np.sign(local) / math.sqrt(3)) @ m.T, atol=1e-12)
    assert any("duplicate vertices (same position as another) welded" in line for line in mesh.report)


def _glb_box(path: Path, matrix: np.ndarray) -> Path:
    """A box of 24 vertices (4 per face, each with its face's normal) exported by trimesh as GLB, placed under a
    node with `matrix`."""
    import trimesh

    verts, norms, faces = hard_box((1.0, 1.5, 2.0))
    corners = [c for face in faces for c in face]
    v = np.array([verts[p] for p, _ in corners])
    n = np.array([norms[k] for _, k in corners])
    quads = np.arange(24).reshape(6, 4)
    tris = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    box = trimesh.Trimesh(v, tris, vertex_normals=n, process=False)
    scene = trimesh.Scene()
    scene.add_geometry(box, transform=matrix)
    path.write_bytes(scene.export(file_type="glb"))
    return path


def test_glb_corner_normals_survive_and_follow_the_node_transform(tmp_path):
    m = np.eye(4)
    m[:3, :3] = np.array(rotation((20, 30, 0))) @ np.diag([1.0, 2.0, 0.5])
    m[:3, 3] = [0.5, -1.0, 2.0]
    mesh = _load(_glb_box(tmp_path / "box.glb", m))
    assert len(mesh.vertices) == 24
    axes = np.array(hard_box()[1])
    turned = axes @ np.linalg.inv(m[:3, :3])
    turned /= np.linalg.norm(turned, axis=1, keepdims=True)
    unit, _ = face_normals(mesh.vertices, mesh.faces)
    np.testing.assert_allclose(unit, turned[np.argmax(unit @ turned.T, axis=1)], atol=1e-9)
    owner = np.argmax(unit @ turned.T, axis=1)
    np.testing.assert_allclose(_corner_normals_by_face(mesh), np.repeat(turned[owner][:, None], 3, axis=1),
                               atol=1e-6)
    assert mesh.closed


def test_a_mirroring_node_keeps_the_winding_outward(tmp_path):
    mesh = _load(_glb_box(tmp_path / "box.glb", np.diag([-1.0, 1.0, 1.0, 1.0])))
    unit, _ = face_normals(mesh.vertices, mesh.faces)
    centres = mesh.vertices[mesh.faces].mean(axis=1)
    assert np.all(np.einsum("ij,ij->i", unit, centres) > 0), "faces still wind counter-clockwise seen from outside"
    np.testing.assert_allclose(_corner_normals_by_face(mesh), np.repeat(unit[:, None], 3, axis=1), atol=1e-12)


def test_stl_and_glb_boxes_weld_for_averaged_normals(tmp_path):
    import trimesh

    box = trimesh.creation.box(extents=(1.0, 2.0, 3.0))
    (tmp_path / "box.stl").write_bytes(box.export(file_type="stl"))
    for path in (tmp_path / "box.stl", _glb_box(tmp_path / "box.glb", np.eye(4))):
        mesh = _load(path, "angle")
        assert len(mesh.vertices) == 8, path.name
        np.testing.assert_allclose(mesh.normals, np.sign(mesh.vertices) / math.sqrt(3), atol=1e-12)


def _box_scene(path: Path, mode: str, normals: str) -> object:
    return make_scene({
        "render": {"size": [96, 96], "mode": mode, "background": [0, 0, 0]},
        "camera": {"position": [3.0, 2.2, 4.0], "target": [0, 0, 0], "fov_y": 45},
        "ambient": {"color": [0.25, 0.25, 0.25]},
        "lights": [{"type": "directional", "direction": [-0.5, -1.0, -0.3], "color": [0.8, 0.8, 0.8]},
                   {"type": "point", "position": [2.5, 1.0, 3.0], "color": [0.6, 0.6, 0.5]}],
        "objects": [{"mesh": str(path), "normals": normals,
                     "material": {"kd": [0.6, 0.5, 0.4], "ks": [0.5, 0.5, 0.5], "shininess": 16.0}}],
    })


def _inside_faces(rgb8: np.ndarray) -> np.ndarray:
    """Pixels of the object whose 3×3 neighbourhood is all object and varies by at most 6/255 (no face edge)."""
    img = rgb8.astype(int)
    fg = img.sum(axis=2) > 0
    h, w = fg.shape
    inside = np.zeros_like(fg)
    inside[1:-1, 1:-1] = True
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            shifted = np.roll(np.roll(img, dy, 0), dx, 1)
            inside &= np.roll(np.roll(fg, dy, 0), dx, 1) & (np.abs(shifted - img).max(axis=2) <= 6)
    return inside


@pytest.mark.parametrize("mode", ["gouraud", "phong"])
@pytest.mark.parametrize("size, degrees", BOXES)
def test_rendered_file_normals_of_a_hard_edged_box_equal_face_normals(egl_renderer, tmp_path, mode, size, degrees):
    path = write_obj_corners(tmp_path / "box.obj", *hard_box(size, degrees))
    face = to_8bit(egl_renderer.render(_box_scene(path, mode, "face")))
    file = to_8bit(egl_renderer.render(_box_scene(path, mode, "file")))
    inside = _inside_faces(face)
    assert inside.sum() > 0.25 * (face.sum(axis=2) > 0).sum(), "the box fills the test region"
    diff = np.abs(file.astype(int) - face.astype(int)).max(axis=2)
    assert diff[inside].max() <= 2, f"{mode}: up to {diff[inside].max()}/255 apart inside the faces"


def _box_without_normals(path: Path) -> Path:
    verts, _, faces = hard_box()
    path.write_text("\n".join([f"v {x!r} {y!r} {z!r}" for x, y, z in verts]
                              + ["f " + " ".join(str(v + 1) for v, _ in face) for face in faces]) + "\n")
    return path


def test_hygiene_report_names_normals_against_the_winding_and_of_other_length(tmp_path):
    verts, norms, faces = hard_box()
    norms = [tuple(-c for c in norms[0]), tuple(2 * c for c in norms[1])] + norms[2:]
    mesh = _load(write_obj_corners(tmp_path / "box.obj", verts, norms, faces))
    report = "; ".join(mesh.report)
    assert "6 corners have supplied normals pointing against the face's winding (n · face normal < 0) on " \
           "2 faces" in report, report
    assert "4 supplied normals not of unit length rescaled" in report, report
    clean = "; ".join(_load(write_obj_corners(tmp_path / "clean.obj", *hard_box())).report)
    assert "supplied normals used as given" in clean and "against" not in clean


def test_library_warns_through_warnings_and_the_cache_tells_each_report_once(tmp_path):
    cache = MeshCache()
    plain = _box_without_normals(tmp_path / "plain.obj")
    with pytest.warns(MeshWarning, match="plain.obj supplies no vertex normals; using averaged face normals"):
        mesh = build_mesh(SceneObject(mesh=plain, normals="file"), cache=cache)
    assert build_mesh(SceneObject(mesh=plain, normals="file"), cache=cache) is mesh
    verts, norms, faces = hard_box()
    flipped = write_obj_corners(tmp_path / "flipped.obj", verts, [tuple(-c for c in norms[0])] + norms[1:], faces)
    with pytest.warns(MeshReport) as told:
        build_mesh(SceneObject(mesh=flipped, normals="file"), cache=cache)
        build_mesh(SceneObject(mesh=flipped, normals="file", scale=(-1.0, 1.0, 1.0)), cache=cache)
    assert len([w for w in told if w.category is MeshReport]) == 1


def test_mesh_cache_builds_each_mesh_once_and_is_bounded():
    cache = MeshCache(capacity=2)
    sphere = SceneObject(primitive="icosphere", params=(("subdivisions", 1),))
    moved = SceneObject(primitive="icosphere", params=(("subdivisions", 1),), translate=(3.0, 0.0, 0.0))
    first = build_mesh(sphere, cache=cache)
    assert build_mesh(moved, cache=cache) is first and len(cache) == 1
    build_mesh(SceneObject(primitive="cube"), cache=cache)
    build_mesh(SceneObject(primitive="torus"), cache=cache)
    assert len(cache) == 2 and build_mesh(sphere, cache=cache) is not first
    cache.clear()
    assert len(cache) == 0


def test_cli_prints_mesh_warnings_as_lab_lines(tmp_path, capsys):
    from shading_lab.cli import main

    plain = _box_without_normals(tmp_path / "plain.obj")
    (tmp_path / "scene.toml").write_text(f"[render]\nsize = [16, 16]\n[[objects]]\nmesh = '{plain.name}'\n"
                                         "normals = 'file'\n")
    assert main(["render", str(tmp_path / "scene.toml"), "-o", str(tmp_path / "out.png")]) == 0
    err = capsys.readouterr().err
    assert f"shading-lab: warning: {plain.resolve()} supplies no vertex normals; using averaged face normals " \
           "instead.\n" in err, err


def test_corrupted_glb_files_load_or_raise_a_mesh_error(tmp_path):
    """The glTF path is new (node graph, transforms): byte-mutated GLB boxes either load, with finite unit normals,
    or raise a LabError; nothing else escapes."""
    from shading_lab.errors import LabError

    data = _glb_box(tmp_path / "box.glb", np.diag([1.0, 2.0, 0.5, 1.0])).read_bytes()
    rng = np.random.default_rng(7)
    outcomes = {"loaded": 0, "LabError": 0}
    for i in range(120):
        mutated = bytearray(data)
        for at in rng.integers(0, len(data), size=rng.integers(1, 6)):
            mutated[at] = int(rng.integers(0, 256))
        path = tmp_path / f"m{i}.glb"
        path.write_bytes(bytes(mutated))
        try:
            mesh = _load(path)
        except LabError:
            outcomes["LabError"] += 1
            continue
        outcomes["loaded"] += 1
        lengths = np.linalg.norm(mesh.normals, axis=1)
        assert np.isfinite(mesh.vertices).all() and np.all((np.abs(lengths - 1) < 1e-6) | (lengths == 0))
    assert outcomes["loaded"] > 0 and outcomes["LabError"] > 0, outcomes
