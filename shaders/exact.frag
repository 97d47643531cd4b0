#version 330 core
// The exact surfaces: each pixel casts its ray through the object's inverse model-view and lights the first visible
// hit with shade() at the exact point and normal. The float64 twin is shading_lab/truth.py.
// With ERROR_MAP defined (shading_lab/errorview/exact.py), a hit is not written as a colour but measured in place
// against the mode's image: its heatmap colour and figures (error_pixel.glsl), so the live view needs no image of
// the exact surfaces (misses are discarded either way: llvmpipe then skips the rest for blocks of pixels that all
// miss, which it cannot do for a branch).
#include "lighting.glsl"
#include "error_pixel.glsl"

// Surface kinds; their numbers are mirrored in shading_lab/errorview/exact.py (SURFACE_KINDS), which compiles one
// program per kind with SURFACE_KIND defined, so the compiler drops the other kinds' code.
const int SPHERE = 0;           // shape.y: radius
const int TORUS = 1;            // shape.y: major radius R, shape.z: tube radius r, around the object's Y axis
const int PLANE = 2;            // shape.y, shape.z: width along X and depth along Z of the rectangle y = 0
const int BOX = 3;              // shape.y: half the side of the cube centred at the origin

const float FLOAT32_MAX = 3.40282347e38;
const int TORUS_MAX_STEPS = 256;        // sphere-tracing steps; a ray still away from the surface then misses
const int TORUS_NEWTON_STEPS = 4;       // Newton steps on the distance along the ray after sphere tracing
const float TORUS_NEAR = 1e-3;          // sphere tracing hands over to Newton this close (times r) to the surface
const float TORUS_HIT = 2e-6;           // after Newton a root is a hit within this distance (times R + r)
const float TORUS_ESCAPE = 4e-3;        // past a rejected root, tracing resumes this far (times r) beyond it

layout(std140) uniform Surface {
    mat4 eye_to_object;         // inverse of the model-view
    mat4 inverse_projection;
    vec4 viewport;              // x, y, width, height in pixels
    vec4 shape;                 // x: kind (SURFACE_KIND), y, z: sizes (see the kinds above)
    vec4 limits;                // x: near, y: far (ray parameters, the eye-space depth), z: 1 where back faces are culled
};

#ifdef ERROR_MAP
layout(location = 0) out vec4 heatmap;
layout(location = 1) out vec4 figures;
#else
layout(location = 0) out vec4 frag_color;
#endif

// A root counts when it lies between the near and far planes and, with culling, on a face turned towards the eye
// (dot(n, d) has the same sign in object and eye space: the normal matrix is the inverse transpose).
bool visible(float t, vec3 n, vec3 d) {
    return t >= limits.x && t <= limits.y && (limits.z == 0.0 || dot(n, d) < 0.0);
}

// |o + t d| = radius, solved from the ray's closest point to the centre so that no digits cancel. Both roots are
// tried without a loop or a branch (llvmpipe pays for each in every pixel of a block).
bool hit_sphere(vec3 o, vec3 d, float radius, out float t, out vec3 n) {
    float dd = dot(d, d);
    float tc = -dot(d, o) / dd;
    vec3 p = o + tc * d;
    float h = radius * radius - dot(p, p);
    float half_chord = sqrt(max(h, 0.0) / dd);
    float t_near = tc - half_chord;
    vec3 n_near = (o + t_near * d) / radius;
    bool near_visible = visible(t_near, n_near, d);
    t = near_visible ? t_near : tc + half_chord;
    n = near_visible ? n_near : (o + t * d) / radius;
    return h >= 0.0 && (near_visible || visible(t, n, d));
}

bool hit_plane(vec3 o, vec3 d, vec2 size, out float t, out vec3 n) {
    n = vec3(0.0, 1.0, 0.0);
    if (d.y == 0.0) {
        return false;
    }
    t = -o.y / d.y;
    vec3 p = o + t * d;
    return abs(p.x) <= 0.5 * size.x && abs(p.z) <= 0.5 * size.y && visible(t, n, d);
}

// Slabs: the ray is inside the cube between the last plane it enters and the first it leaves.
bool hit_box(vec3 o, vec3 d, float half_side, out float t, out vec3 n) {
    float t_in = -FLOAT32_MAX, t_out = FLOAT32_MAX;
    int axis_in = 0, axis_out = 0;
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0) {
            if (abs(o[a]) > half_side) {
                return false;
            }
            continue;
        }
        float t1 = (-half_side - o[a]) / d[a];
        float t2 = (half_side - o[a]) / d[a];
        if (min(t1, t2) > t_in) {
            t_in = min(t1, t2);
            axis_in = a;
        }
        if (max(t1, t2) < t_out) {
            t_out = max(t1, t2);
            axis_out = a;
        }
    }
    if (t_in > t_out) {
        return false;
    }
    n = vec3(0.0);
    n[axis_in] = -sign(d[axis_in]);
    t = t_in;
    if (visible(t, n, d)) {
        return true;
    }
    n = vec3(0.0);
    n[axis_out] = sign(d[axis_out]);
    t = t_out;
    return visible(t, n, d);
}

float torus_distance(vec3 p, float R, float r) {
    return length(vec2(length(p.xz) - R, p.y)) - r;
}

vec3 torus_normal(vec3 p, float R, float r) {
    float ring = length(p.xz);
    vec2 centre = ring > 0.0 ? p.xz * (R / ring) : vec2(0.0);
    return (p - vec3(centre.x, 0.0, centre.y)) / r;
}

// (|x|^2 + R^2 - r^2)^2 = 4 R^2 (x^2 + z^2) is a quartic along the ray: sphere tracing on the exact distance never
// steps over the first root (it approaches it from outside, or from inside through |distance|), and Newton on the
// distance along the ray then takes the root to float32 precision. A step is kept only where it lowers the distance,
// so a grazing ray (a near-double root, where the slope vanishes) is not thrown off; a ray that never comes within
// TORUS_HIT of the surface misses.
bool hit_torus(vec3 o, vec3 d, float R, float r, out float t, out vec3 n) {
    float len = length(d);
    vec3 u = d / len;
    float bound = R + r;
    float sc = -dot(u, o);
    vec3 closest = o + sc * u;
    float h = bound * bound - dot(closest, closest);
    if (h < 0.0) {
        return false;
    }
    float half_chord = sqrt(h);
    float s = max(sc - half_chord, limits.x * len);
    float s_end = min(sc + half_chord, limits.y * len);
    for (int i = 0; i < TORUS_MAX_STEPS && s <= s_end; ++i) {
        float dist = torus_distance(o + s * u, R, r);
        if (abs(dist) > TORUS_NEAR * r) {
            s += abs(dist);
            continue;
        }
        float root = s;
        float best = abs(dist);
        for (int k = 0; k < TORUS_NEWTON_STEPS; ++k) {
            vec3 p = o + root * u;
            float slope = dot(torus_normal(p, R, r), u);
            if (slope == 0.0) {
                break;
            }
            float next = root - torus_distance(p, R, r) / slope;
            float next_dist = abs(torus_distance(o + next * u, R, r));
            if (next_dist >= best) {
                break;
            }
            root = next;
            best = next_dist;
        }
        if (best <= TORUS_HIT * bound) {
            t = root / len;
            n = torus_normal(o + root * u, R, r);
            if (visible(t, n, d)) {
                return true;
            }
            s = max(s, root) + TORUS_ESCAPE * r;
        } else {
            s += max(abs(dist), TORUS_HIT * bound);
        }
    }
    return false;
}

bool hit_surface(vec3 o, vec3 d, out float t, out vec3 n) {
    const int kind = SURFACE_KIND;
    if (kind == SPHERE) {
        return hit_sphere(o, d, shape.y, t, n);
    }
    if (kind == TORUS) {
        return hit_torus(o, d, shape.y, shape.z, t, n);
    }
    if (kind == PLANE) {
        return hit_plane(o, d, shape.yz, t, n);
    }
    return hit_box(o, d, shape.y, t, n);
}

void main() {
    vec2 ndc = 2.0 * (gl_FragCoord.xy - viewport.xy) / viewport.zw - 1.0;
    vec4 far_point = inverse_projection * vec4(ndc, -1.0, 1.0);
    vec3 e = far_point.xyz / far_point.w;
    vec3 d = e / -e.z;                          // eye-space ray on the plane z = -1: t is the depth below the eye
    float t;
    vec3 n;
    if (!hit_surface(eye_to_object[3].xyz, mat3(eye_to_object) * d, t, n)) {
        discard;
    }
    vec3 P = t * d;
    vec3 N = safe_normalize(mat3(normal_matrix) * n);
#ifdef TWO_SIDED
    if (dot(N, d) >= 0.0) {
        N = -N;
    }
#endif
#ifdef WRITE_DEPTH
    // Only where objects may overlap on screen: a depth written by the shader costs llvmpipe several times the
    // rest of the program.
    vec4 clip = projection * vec4(P, 1.0);
    gl_FragDepth = 0.5 * (clip.z / clip.w) + 0.5;
#endif
    vec3 color = shade(P, N, safe_normalize(-P));
#ifdef ERROR_MAP
    error_pixel(mode_value(), mode_covers(), color, true, heatmap, figures);
#else
    frag_color = vec4(color, 1.0);
#endif
}
