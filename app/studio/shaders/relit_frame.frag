#version 430 core
// The relit render (render_relit.comp's colour buffer, linear RGB and alpha per pixel, rows from
// the top) shown as sRGB over the background, with the encoding io::writeSrgbPng uses.
layout(std430, binding = 0) readonly buffer Colour { vec4 colour[]; };
uniform ivec2 uSize;        // the viewport's width and height, pixels
uniform ivec2 uFrameSize;   // the render's: the same, or smaller while the user drags (nearest pixel)
uniform vec3 uBackground;   // sRGB-encoded
out vec4 fragColour;

float encodeSrgb(float c) {
    c = clamp(c, 0.0, 1.0);
    return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

void main() {
    const int x = int(gl_FragCoord.x) * uFrameSize.x / uSize.x;
    const int y = (uSize.y - 1 - int(gl_FragCoord.y)) * uFrameSize.y / uSize.y;
    const vec4 c = colour[y * uFrameSize.x + x];
    const vec3 srgb = vec3(encodeSrgb(c.r), encodeSrgb(c.g), encodeSrgb(c.b));
    fragColour = vec4(mix(uBackground, srgb, clamp(c.a, 0.0, 1.0)), 1.0);
}
