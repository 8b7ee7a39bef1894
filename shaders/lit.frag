#version 430
#include "lighting.glsl"

in vec3 v_normal;
in vec3 v_world;
in vec3 v_color;
out vec4 f_color;

void main() {
    f_color = vec4(shade(v_color, v_normal, v_world), 1.0);
}
