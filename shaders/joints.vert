#version 430
#include "reconstruct.glsl"

// Joints as sphere impostors: a camera-facing quad per joint, ray-cast in the fragment stage.
in vec2 in_corner;
in int in_joint;
in float in_radius;
in vec3 in_color;

uniform mat4 view_projection;
uniform vec3 camera_right;
uniform vec3 camera_up;

out vec3 v_world;
flat out vec3 v_center;
flat out float v_radius;
flat out vec3 v_color;

void main() {
    vec3 c = reconstruct(in_joint);
    vec3 p = c + (camera_right * in_corner.x + camera_up * in_corner.y) * in_radius * 1.4;
    v_world = p;
    v_center = c;
    v_radius = in_radius;
    v_color = in_color;
    gl_Position = view_projection * vec4(p, 1.0);
}
