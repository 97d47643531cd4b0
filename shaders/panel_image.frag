#version 330 core
// An 8-bit image (the error view's map or its legend) drawn pixel for pixel into the viewport it is drawn in, whose
// bottom-left pixel is `origin`: shading_lab/window/error_layer.py.

layout(std140) uniform Placement {
    vec4 origin;                // x, y: the window pixel of the image's bottom-left texel
};

uniform sampler2D image;

layout(location = 0) out vec4 color;

void main() {
    color = texelFetch(image, ivec2(gl_FragCoord.xy - origin.xy), 0);
}
