#version 430 core
// The view's photo over the render: a quad on the image's rectangle in the viewport (uRect: x, y,
// width, height in pixels from the top left).
uniform vec4 uRect;
uniform ivec2 uSize;
out vec2 vUv;
void main() {
    const vec2 corner = vec2(gl_VertexID & 1, gl_VertexID >> 1);
    vUv = corner;
    const vec2 pixel = uRect.xy + corner * uRect.zw;
    gl_Position = vec4(2.0 * pixel.x / float(uSize.x) - 1.0, 1.0 - 2.0 * pixel.y / float(uSize.y), 0.0, 1.0);
}
