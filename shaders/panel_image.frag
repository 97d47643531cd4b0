#version 330 core
// An 8-bit image (the error view's map or its legend) drawn pixel for pixel into the viewport it is drawn in:
// shading_lab/window/error_layer.py. The texel comes from the viewport's own coordinates, not gl_FragCoord: on
// Mesa 22.3 (llvmpipe) gl_FragCoord.y came out flipped in draws into a framebuffer object that followed draws into
// the window's screen with no other draw between (the window's kept picture of a reference map).

layout(std140) uniform Placement {
    vec4 texels;                // x, y: the texel at the viewport's bottom-left pixel; z, w: the viewport's size
};

uniform sampler2D image;

in vec2 viewport_uv;

layout(location = 0) out vec4 color;

void main() {
    color = texelFetch(image, ivec2(texels.xy + floor(viewport_uv * texels.zw)), 0);
}
