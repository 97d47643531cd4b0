#version 330 core
// The window's image for a scene with gamma or edited shaders: clamp(R, 0, 1)^(1/gamma), as `render` writes its PNG,
// and a pixel with a NaN or infinite channel in the lab's marked colour (shading_lab/nonfinite.py).

uniform sampler2D radiance;
uniform float inverse_gamma;
uniform vec3 nonfinite_mark;

layout(location = 0) out vec4 frag_color;

void main() {
    vec3 r = texelFetch(radiance, ivec2(gl_FragCoord.xy), 0).rgb;
    if (any(isnan(r)) || any(isinf(r))) {
        frag_color = vec4(nonfinite_mark, 1.0);
        return;
    }
    frag_color = vec4(pow(clamp(r, 0.0, 1.0), vec3(inverse_gamma)), 1.0);
}
