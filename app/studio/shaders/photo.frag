#version 430 core
uniform sampler2D uPhoto;
uniform float uOpacity;
in vec2 vUv;
out vec4 fragColour;
void main() { fragColour = vec4(texture(uPhoto, vUv).rgb, uOpacity); }
