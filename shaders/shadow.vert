#version 430
#include "reconstruct.glsl"

// A blob shadow on the ground under each joint: a unit quad, instanced per joint.
in vec2 in_corner;
in int in_joint;
in float in_radius;

uniform mat4 view_projection;
uniform float ground_height;

out vec2 v_uv;
out float v_strength;

void main() {
    vec3 p = reconstruct(in_joint);
    // World space is Y-up: the world matrix has already turned Z-up data.
    float height = max(p.y - ground_height, 0.0);
    float spread = in_radius * (1.0 + 0.35 * height / max(in_radius * 8.0, 1e-6));
    vec3 ground = vec3(p.x, ground_height + 0.002 * in_radius, p.z);
    v_uv = in_corner;
    v_strength = 0.55 / (1.0 + height / max(in_radius * 6.0, 1e-6));
    gl_Position = view_projection * vec4(ground + vec3(in_corner.x, 0.0, in_corner.y) * spread, 1.0);
}
