"""The bench's baseline: the same triangles drawn by a minimal moderngl program, written without the lab's plumbing.

No include files, no uniform blocks, no feature system, no guards, no program or mesh caches: one
hand-written GLSL program per mode with the scene's light counts pasted in, plain uniforms set once,
one interleaved vertex buffer and one index buffer per object, and the same face culling. It is
deliberately independent of `shaders/` (a baseline that shared the lab's code would measure nothing),
so the bench checks that it draws the same image as the lab before quoting any ratio.
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl
import numpy as np

from ..draw_list import DrawItem, DrawList

_HEADER = """#version 330 core
#define ND {nd}
#define NP {np_}
#define NS {ns}
"""

_LIGHTING = """
uniform vec3 ka, kd, ks, ambient;
uniform float shininess;
#if ND > 0
uniform vec3 dir_to[ND], dir_color[ND];
#endif
#if NP > 0
uniform vec3 point_pos[NP], point_color[NP], point_att[NP];
#endif
#if NS > 0
uniform vec3 spot_pos[NS], spot_color[NS], spot_att[NS], spot_axis[NS];
uniform vec2 spot_cone[NS];
#endif
vec3 light(vec3 N, vec3 V, vec3 L, vec3 I) {
    float nl = dot(N, L);
    vec3 c = kd * I * max(nl, 0.0);
    if (nl > 0.0) {
        float s = max(0.0, SPEC);
        c += ks * I * pow(s, shininess);
    }
    return c;
}
vec3 shade(vec3 P, vec3 N, vec3 V) {
    vec3 c = ka * ambient;
#if ND > 0
    for (int i = 0; i < ND; ++i) c += light(N, V, dir_to[i], dir_color[i]);
#endif
#if NP > 0
    for (int i = 0; i < NP; ++i) {
        vec3 d = point_pos[i] - P; float r = length(d);
        c += light(N, V, d / r, point_color[i]) / (point_att[i].x + point_att[i].y * r + point_att[i].z * r * r);
    }
#endif
#if NS > 0
    for (int i = 0; i < NS; ++i) {
        vec3 d = spot_pos[i] - P; float r = length(d); vec3 L = d / r;
        float ca = dot(-L, spot_axis[i]);
        float sp = ca >= spot_cone[i].x ? pow(max(ca, 0.0), spot_cone[i].y) : 0.0;
        c += sp * light(N, V, L, spot_color[i]) / (spot_att[i].x + spot_att[i].y * r + spot_att[i].z * r * r);
    }
#endif
    return c;
}
"""

_SOURCES: dict[str, dict[str, str]] = {
    "ambient": {
        "vertex_shader": "uniform mat4 mvp; in vec3 in_position;"
                         "void main() { gl_Position = mvp * vec4(in_position, 1.0); }",
        "fragment_shader": "uniform vec3 ka, ambient; out vec4 color; void main() { color = vec4(ka * ambient, 1.0); }",
    },
    "flat": {
        "vertex_shader": "uniform mat4 mvp, modelview; in vec3 in_position; out vec3 v_eye;"
                         "void main() { v_eye = (modelview * vec4(in_position, 1.0)).xyz;"
                         " gl_Position = mvp * vec4(in_position, 1.0); }",
        "geometry_shader": "LIGHTING layout(triangles) in; layout(triangle_strip, max_vertices = 3) out;"
                           "in vec3 v_eye[]; flat out vec3 g_color;"
                           "void main() { vec3 c = (v_eye[0] + v_eye[1] + v_eye[2]) / 3.0;"
                           " vec3 N = normalize(cross(v_eye[1] - v_eye[0], v_eye[2] - v_eye[0]));"
                           " vec3 col = shade(c, N, normalize(-c));"
                           " for (int i = 0; i < 3; ++i) { gl_Position = gl_in[i].gl_Position; g_color = col;"
                           " EmitVertex(); } EndPrimitive(); }",
        "fragment_shader": "flat in vec3 g_color; out vec4 color; void main() { color = vec4(g_color, 1.0); }",
    },
    "gouraud": {
        "vertex_shader": "LIGHTING uniform mat4 mvp, modelview; uniform mat3 nmat; in vec3 in_position, in_normal;"
                         "out vec3 v_color; void main() { vec3 P = (modelview * vec4(in_position, 1.0)).xyz;"
                         " v_color = clamp(shade(P, normalize(nmat * in_normal), normalize(-P)), 0.0, 1.0);"
                         " gl_Position = mvp * vec4(in_position, 1.0); }",
        "fragment_shader": "in vec3 v_color; out vec4 color; void main() { color = vec4(v_color, 1.0); }",
    },
    "phong": {
        "vertex_shader": "uniform mat4 mvp, modelview; uniform mat3 nmat; in vec3 in_position, in_normal;"
                         "out vec3 v_eye, v_normal; void main() { v_eye = (modelview * vec4(in_position, 1.0)).xyz;"
                         " v_normal = nmat * in_normal; gl_Position = mvp * vec4(in_position, 1.0); }",
        "fragment_shader": "LIGHTING in vec3 v_eye, v_normal; out vec4 color;"
                           "void main() { color = vec4(shade(v_eye, normalize(v_normal), normalize(-v_eye)), 1.0); }",
    },
}


def _source(text: str, draw_list: DrawList) -> str:
    kinds = [l.type for l in draw_list.lights]
    spec = "dot(N, normalize(L + V))" if draw_list.features.blinn else "dot(V, 2.0 * nl * N - L)"
    header = _HEADER.format(nd=kinds.count("directional"), np_=kinds.count("point"), ns=kinds.count("spot"))
    return header + text.replace("LIGHTING", _LIGHTING.replace("SPEC", spec))


def _set(prog: moderngl.Program, name: str, value: np.ndarray) -> None:
    if name in prog:
        prog[name].write(np.ascontiguousarray(value, dtype="f4").tobytes())


@dataclass
class _Item:
    vao: moderngl.VertexArray
    cull: bool
    uniforms: dict[str, np.ndarray]


BARE_MODES: tuple[str, ...] = tuple(_SOURCES)
"""The registered modes (shading_lab/modes.py) that have a hand-written baseline; the bench times these."""


class BareRenderer:
    """One draw list's triangles in a minimal moderngl program, into an RGBA8 or float32 RGBA target."""

    def __init__(self, ctx: moderngl.Context, draw_list: DrawList, dtype: str = "f1"):
        self.ctx, self.draw_list, self.dtype = ctx, draw_list, dtype
        stages = {k: _source(v, draw_list) for k, v in _SOURCES[draw_list.mode].items()}
        self.prog = ctx.program(**stages)
        self._set_lights()
        w, h = draw_list.size
        self.color = ctx.renderbuffer((w, h), components=4, dtype=dtype)
        self.depth = ctx.depth_renderbuffer((w, h))
        self.fbo = ctx.framebuffer(color_attachments=[self.color], depth_attachment=self.depth)
        self.buffers: list[moderngl.Buffer] = []
        self.items = [self._item(item) for item in draw_list.items]

    def _set_lights(self) -> None:
        f, p = self.draw_list, self.prog
        by = {k: [l for l in f.lights if l.type == k] for k in ("directional", "point", "spot")}
        _set(p, "ambient", f.ambient)
        if by["directional"]:
            _set(p, "dir_to", np.array([l.to_light for l in by["directional"]]))
            _set(p, "dir_color", np.array([l.color for l in by["directional"]]))
        for kind, prefix in (("point", "point"), ("spot", "spot")):
            if by[kind]:
                _set(p, f"{prefix}_pos", np.array([l.position for l in by[kind]]))
                _set(p, f"{prefix}_color", np.array([l.color for l in by[kind]]))
                _set(p, f"{prefix}_att", np.array([l.attenuation for l in by[kind]]))
        if by["spot"]:
            _set(p, "spot_axis", np.array([l.axis for l in by["spot"]]))
            _set(p, "spot_cone", np.array([[l.cos_cutoff, l.exponent] for l in by["spot"]]))

    def _item(self, item: DrawItem) -> _Item:
        mesh = item.mesh
        data = np.hstack([mesh.vertices, mesh.normals]).astype("f4")
        vbo = self.ctx.buffer(data.tobytes())
        ibo = self.ctx.buffer(mesh.faces.astype("i4").tobytes())
        self.buffers += [vbo, ibo]
        if "in_normal" in self.prog:
            layout = [(vbo, "3f 3f", "in_position", "in_normal")]
        else:
            layout = [(vbo, "3f 12x", "in_position")]
        vao = self.ctx.vertex_array(self.prog, layout, index_buffer=ibo, index_element_size=4)
        m = item.material
        uniforms = {
            "mvp": (self.draw_list.projection @ item.modelview).T, "modelview": item.modelview.T,
            "nmat": item.normal_matrix.T, "ka": np.array(m.ka), "kd": np.array(m.kd), "ks": np.array(m.ks),
            "shininess": np.array(m.shininess),
        }
        return _Item(vao, item.cull_back, {k: v for k, v in uniforms.items() if k in self.prog})

    def draw(self) -> None:
        """Clear and draw every object; culling set per object as the lab sets it."""
        ctx = self.ctx
        self.fbo.use()
        self.fbo.clear(*self.draw_list.scene.render.background, 1.0, depth=1.0)
        ctx.depth_func = "<"
        for item in self.items:
            ctx.enable_only(moderngl.DEPTH_TEST | (moderngl.CULL_FACE if item.cull else 0))
            for name, value in item.uniforms.items():
                _set(self.prog, name, value)
            item.vao.render(moderngl.TRIANGLES)

    def read(self) -> np.ndarray:
        """The target as it comes (RGBA, row 0 at the bottom), without conversion: the cheapest read-back."""
        w, h = self.draw_list.size
        dtype = np.uint8 if self.dtype == "f1" else np.float32
        return np.frombuffer(self.fbo.read(components=4, dtype=self.dtype), dtype).reshape(h, w, 4)

    def image(self) -> np.ndarray:
        """The last image as float (H, W, 3), row 0 at the top, for checking it against the lab's image."""
        data = self.read()[::-1, :, :3].astype(np.float64)
        return data / 255.0 if self.dtype == "f1" else data

    def release(self) -> None:
        for item in self.items:
            item.vao.release()
        for buf in self.buffers:
            buf.release()
        self.fbo.release()
        self.color.release()
        self.depth.release()
        self.prog.release()
