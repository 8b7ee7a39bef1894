#version 430
#include "reconstruct.glsl"

// A unit tapered cylinder along +Y (y in [0, 1]), instanced once per bone.
in vec3 in_position;
in vec3 in_normal;
in ivec2 in_joints;   // parent joint, child joint
in vec2 in_radii;     // radius at the parent, at the child
in vec3 in_color;

uniform mat4 view_projection;

out vec3 v_normal;
out vec3 v_world;
out vec3 v_color;

void main() {
    vec3 a = reconstruct(in_joints.x);
    vec3 b = reconstruct(in_joints.y);
    vec3 axis = b - a;
    float len = length(axis);
    vec3 y = len > 1e-6 ? axis / len : vec3(0.0, 1.0, 0.0);
    vec3 helper = abs(y.y) < 0.95 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
    vec3 x = normalize(cross(helper, y));
    vec3 z = cross(y, x);
    float r = mix(in_radii.x, in_radii.y, in_position.y);
    vec3 p = a + y * (in_position.y * len) + (x * in_position.x + z * in_position.z) * r;
    v_normal = x * in_normal.x + y * in_normal.y + z * in_normal.z;
    v_world = p;
    v_color = in_color;
    gl_Position = view_projection * vec4(p, 1.0);
}
