#version 430
// A large square on the ground plane; the grid is drawn in the fragment stage.
in vec2 in_corner;
uniform mat4 view_projection;
uniform vec3 ground_center;
uniform float ground_size;
out vec3 v_world;

void main() {
    vec3 p = ground_center + vec3(in_corner.x, 0.0, in_corner.y) * ground_size;
    v_world = p;
    gl_Position = view_projection * vec4(p, 1.0);
}
