#version 430
// A face's markers as sphere impostors on the deformed skin (the marker's vertex, lifted
// half a radius along its normal), drawn with sphere.frag.
layout(std430, binding = 3) readonly buffer Positions { vec4 positions[]; };
layout(std430, binding = 4) readonly buffer Normals { vec4 normals[]; };

in vec2 in_corner;
in int in_vertex;

uniform mat4 view_projection;
uniform vec3 camera_right;
uniform vec3 camera_up;
uniform float radius;
uniform vec3 marker_color;

out vec3 v_world;
flat out vec3 v_center;
flat out float v_radius;
flat out vec3 v_color;

void main() {
    vec3 c = positions[in_vertex].xyz + normals[in_vertex].xyz * radius * 0.5;
    vec3 p = c + (camera_right * in_corner.x + camera_up * in_corner.y) * radius * 1.4;
    v_world = p;
    v_center = c;
    v_radius = radius;
    v_color = marker_color;
    gl_Position = view_projection * vec4(p, 1.0);
}
