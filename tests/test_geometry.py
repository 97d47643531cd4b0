"""Normals and primitives, by hand: face normals by cross product, vertex normals by their definitions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from shading_lab import meshes
from shading_lab.draw_list import projection_matrix, view_matrix
from support.scenes import make_scene


def test_face_normal_is_the_normalized_cross_product():
    v = np.array([[0, 0, 0], [2, 0, 0], [0, 3, 0]], float)
    n, doubled_area = meshes.face_normals(v, np.array([[0, 1, 2]]))
    assert np.allclose(n, [[0, 0, 1]]) and doubled_area[0] == pytest.approx(6.0)


def test_average_normal_is_the_mean_of_unit_face_normals():
    # A vertex shared by a big and a small face at right angles: averaging unit normals ignores area.
    v = np.array([[0, 0, 0], [10, 0, 0], [0, 10, 0], [0, 0, 1]], float)
    f = np.array([[0, 1, 2], [0, 3, 1]])
    avg, _ = meshes.vertex_normals(v, f, "average")
    area, _ = meshes.vertex_normals(v, f, "area")
    face, _ = meshes.face_normals(v, f)
    expected = (face[0] + face[1]) / np.linalg.norm(face[0] + face[1])
    assert np.allclose(avg[0], expected)
    weighted = face[0] * 100 + face[1] * 10
    assert np.allclose(area[0], weighted / np.linalg.norm(weighted))
    assert not np.allclose(avg[0], area[0])


def test_angle_weighted_normals_of_a_cube_corner_point_along_the_diagonal():
    # Each corner touches one or two triangles of each face: only angle weighting is independent of that split.
    v, f = meshes.cube(2.0)
    angle, _ = meshes.vertex_normals(v, f, "angle")
    assert np.allclose(angle, v / np.linalg.norm(v, axis=1, keepdims=True))
    average, _ = meshes.vertex_normals(v, f, "average")
    assert not np.allclose(average, angle)
    assert np.all(np.einsum("ij,ij->i", average, v) > 0), "normals point outwards"


def test_zero_average_normal_falls_back_to_an_adjacent_face():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    f = np.array([[0, 1, 2], [0, 2, 1]])
    n, fixed = meshes.vertex_normals(v, f, "average")
    assert fixed == 3 and np.allclose(np.linalg.norm(n, axis=1), 1)


def test_weld_joins_exactly_equal_positions_in_order_of_first_appearance():
    from shading_lab.meshes import weld

    v = np.array([[1, 0, 0], [0, 0, 0], [1, 0, 0], [0, 0, 1e-300], [0, 0, 0]], float)
    positions, index = weld(v)
    assert positions.tolist() == [[1, 0, 0], [0, 0, 0], [0, 0, 1e-300]] and index.tolist() == [0, 1, 0, 2, 1]


@pytest.mark.parametrize("name", sorted(meshes.PRIMITIVE_BUILDERS))
def test_primitives_are_wound_outwards(name):
    v, f = meshes.PRIMITIVE_BUILDERS[name]()
    a, b, c = (v[f[:, i]] for i in range(3))
    if name == "plane":
        assert np.all(np.cross(b - a, c - a)[:, 1] > 0)
        return
    signed_volume = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6
    assert signed_volume > 0


def test_closed_primitives_are_detected_as_closed():
    for name, closed in (("icosphere", True), ("uv_sphere", True), ("torus", True), ("cube", True), ("plane", False)):
        scene = make_scene({"objects": [{"primitive": name}]})
        assert meshes.build_mesh(scene.objects[0]).closed is closed, name


def test_icosphere_vertices_lie_on_the_sphere():
    v, f = meshes.icosphere(3, radius=2.0)
    assert np.allclose(np.linalg.norm(v, axis=1), 2.0) and len(f) == 20 * 4 ** 3


def test_model_matrix_scales_then_rotates_then_translates():
    obj = make_scene({"objects": [{"primitive": "cube", "scale": [2, 1, 1], "rotate": [0, 0, 90],
                                   "translate": [1, 2, 3]}]}).objects[0]
    m = meshes.model_matrix(obj)
    assert np.allclose(m @ [1, 0, 0, 1], [1, 4, 3, 1])


def test_normal_matrix_keeps_normals_perpendicular_under_nonuniform_scale():
    mv = np.diag([4.0, 1.0, 1.0, 1.0])
    tangent, normal = np.array([1.0, -1.0, 0.0]), np.array([1.0, 1.0, 0.0])
    assert abs(np.dot(mv[:3, :3] @ tangent, meshes.normal_matrix(mv) @ normal)) < 1e-12


def test_view_and_projection_follow_glulookat_and_gluperspective():
    scene = make_scene({"camera": {"position": [1, 2, 3], "target": [0, 0, 0], "up": [0, 1, 0],
                                   "fov_y": 60, "near": 0.5, "far": 20}})
    v = view_matrix(scene)
    eye = np.array([1, 2, 3.0])
    f = -eye / np.linalg.norm(eye)
    s = np.cross(f, [0, 1, 0]); s /= np.linalg.norm(s)
    u = np.cross(s, f)
    expected = np.eye(4)
    expected[0, :3], expected[1, :3], expected[2, :3] = s, u, -f
    expected[:3, 3] = -expected[:3, :3] @ eye
    assert np.allclose(v, expected)
    p = projection_matrix(scene, (200, 100))
    t = 1 / math.tan(math.radians(30))
    assert np.allclose(p, [[t / 2, 0, 0, 0], [0, t, 0, 0], [0, 0, -20.5 / 19.5, -20 / 19.5], [0, 0, -1, 0]])
