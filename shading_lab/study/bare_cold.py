"""The cold start's floor: a bare moderngl script that draws one icosphere under directional lights to a PNG.

Run as a program, never imported by the lab: `python bare_cold.py SPEC OUT.png`, where SPEC is the JSON that
`study.bench.bare_cold_spec` writes from the scene's draw list (the image size, the matrices, the eye-space
lights, the material, the background). It imports only numpy, moderngl and Pillow, builds the icosphere itself,
compiles one Phong program, draws, reads the RGB bytes back and saves them with Pillow: what any script that
draws this picture must do, so `shading-lab bench --cold` quotes `shading-lab render` against it.
"""

import json
import sys

import moderngl
import numpy as np
from PIL import Image

VERTEX = """#version 330 core
uniform mat4 mvp, modelview;
uniform mat3 nmat;
in vec3 in_position, in_normal;
out vec3 v_eye, v_normal;
void main() {
    v_eye = (modelview * vec4(in_position, 1.0)).xyz;
    v_normal = nmat * in_normal;
    gl_Position = mvp * vec4(in_position, 1.0);
}
"""
FRAGMENT = """#version 330 core
#define ND {nd}
uniform vec3 ka, kd, ks, ambient, dir_to[ND], dir_color[ND];
uniform float shininess;
in vec3 v_eye, v_normal;
out vec4 color;
void main() {{
    vec3 N = normalize(v_normal), V = normalize(-v_eye), c = ka * ambient;
    for (int i = 0; i < ND; ++i) {{
        float nl = dot(N, dir_to[i]);
        c += kd * dir_color[i] * max(nl, 0.0);
        if (nl > 0.0) c += ks * dir_color[i] * pow(max(0.0, dot(V, 2.0 * nl * N - dir_to[i])), shininess);
    }}
    color = vec4(c, 1.0);
}}
"""


def icosphere(subdivisions: int) -> tuple[np.ndarray, np.ndarray]:
    """An icosahedron subdivided `subdivisions` times onto the unit sphere."""
    t = (1 + 5 ** 0.5) / 2
    v = np.array([[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t],
                  [0, -1, -t], [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]], float)
    f = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
                  [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
                  [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]])
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    for _ in range(subdivisions):
        edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
        unique, inverse = np.unique(edges, axis=0, return_inverse=True)
        mid = v[unique[:, 0]] + v[unique[:, 1]]
        mid /= np.linalg.norm(mid, axis=1, keepdims=True)
        m = inverse.reshape(3, -1).T + len(v)
        v = np.concatenate([v, mid])
        a, b, c = f.T
        f = np.concatenate([np.stack([a, m[:, 0], m[:, 2]], 1), np.stack([b, m[:, 1], m[:, 0]], 1),
                            np.stack([c, m[:, 2], m[:, 1]], 1), m])
    return v, f


def vertex_normals(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    """The normalized mean of each vertex's adjacent unit face normals."""
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    total = np.zeros_like(v)
    for k in range(3):
        np.add.at(total, f[:, k], n)
    return total / np.linalg.norm(total, axis=1, keepdims=True)


def main(spec: dict, out: str) -> None:
    w, h = spec["size"]
    v, f = icosphere(spec["subdivisions"])
    data = np.hstack([v * spec["radius"], vertex_normals(v, f)]).astype("f4")
    if spec.get("named_libraries"):
        # EGL opened as the lab opens it (gpu/context.py): the libraries named and glcontext's EGL module called
        # directly, so neither glcontext's `ldconfig -p` lookups nor its import of ctypes.util run
        from glcontext import egl

        context = egl.create_context(mode="standalone", glversion=330, device_index=0, libgl="libGL.so.1",
                                     libegl="libEGL.so.1")
        ctx = moderngl.create_context(require=330, standalone=True, context=context)
    else:
        ctx = moderngl.create_standalone_context(backend="egl")
    prog = ctx.program(vertex_shader=VERTEX, fragment_shader=FRAGMENT.format(nd=len(spec["dir_to"])))
    for name in ("mvp", "modelview", "nmat", "ka", "kd", "ks", "ambient", "dir_to", "dir_color", "shininess"):
        prog[name].write(np.asarray(spec[name], "f4").tobytes())
    vao = ctx.vertex_array(prog, [(ctx.buffer(data.tobytes()), "3f 3f", "in_position", "in_normal")],
                           index_buffer=ctx.buffer(f.astype("i4").tobytes()), index_element_size=4)
    fbo = ctx.framebuffer([ctx.renderbuffer((w, h))], ctx.depth_renderbuffer((w, h)))
    fbo.use()
    fbo.clear(*spec["background"], 1.0, depth=1.0)
    ctx.enable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
    vao.render()
    rgb = np.frombuffer(fbo.read(components=3), np.uint8).reshape(h, w, 3)[::-1]
    Image.fromarray(rgb, "RGB").save(out)


if __name__ == "__main__":
    main(json.loads(sys.argv[1]), sys.argv[2])
