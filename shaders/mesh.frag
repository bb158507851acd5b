#version 450
layout(location = 0) in float shade;
layout(location = 0) out vec4 color;

void main() { color = vec4(vec3(0.47, 0.67, 0.78) * shade + vec3(0.08, 0.12, 0.12), 1.0); }
