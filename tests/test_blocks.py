"""The uniform blocks' std140 layout, declared once in Python, against what the GL compiler reports."""

from __future__ import annotations

import numpy as np

from shading_lab.features import Features
from shading_lab import shader_abi
from shading_lab.gpu import blocks
from shading_lab.gpu.programs import compile_program
from shading_lab.shader_source import program_sources


def test_layout_offsets_without_gl():
    offsets, size = shader_abi.layout(shader_abi.OBJECT)
    assert offsets == {"modelview": 0, "normal_matrix": 64, "material_ka": 128, "material_kd": 144,
                       "material_ks": 160, "shininess": 176}
    assert size == 192
    assert shader_abi.layout(shader_abi.SPOT_LIGHT)[1] == 80


def test_block_sizes_match_the_compiled_program(egl_renderer):
    features = Features(num_dir=2, num_point=1, num_spot=3, attenuation=True)
    egl_renderer.make_current()
    prog = compile_program(egl_renderer.ctx, program_sources("phong", features))
    assert prog["Object"].size == shader_abi.layout(shader_abi.OBJECT)[1]
    assert prog["Camera"].size == 64
    expected = 16 + 2 * shader_abi.layout(shader_abi.DIRECTIONAL_LIGHT)[1] \
        + shader_abi.layout(shader_abi.POINT_LIGHT)[1] + 3 * shader_abi.layout(shader_abi.SPOT_LIGHT)[1]
    assert prog["Lights"].size == expected
    prog.release()


def test_matrices_are_packed_column_major():
    m = np.arange(16, dtype=float).reshape(4, 4)
    packed = np.frombuffer(blocks.pack_camera(m), np.float32)
    assert list(packed[:4]) == [0, 4, 8, 12]
