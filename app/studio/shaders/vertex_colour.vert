#version 430 core
// The mesh with a colour per vertex (the display modes other than relit), projected by the
// viewport's pinhole camera (uMvp from its intrinsics and pose).
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 colour;
uniform mat4 uMvp;
out vec3 vColour;
void main() {
    vColour = colour;
    gl_Position = uMvp * vec4(position, 1.0);
}
