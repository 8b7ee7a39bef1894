#version 430
#include "reconstruct.glsl"

// A deforming mesh: vertex positions through the reconstruction; per-vertex normals
// from the reconstructed one-ring: rings[j * (ring_size + 1)] holds the neighbour count,
// negative for an open ring (a boundary vertex), then the neighbours in order around j.
layout(std430, binding = 2) readonly buffer Rings { int rings[]; };

uniform mat4 view_projection;
uniform int ring_size;
uniform vec3 mesh_color;

out vec3 v_normal;
out vec3 v_world;
out vec3 v_color;

void main() {
    int j = gl_VertexID;
    vec3 p = reconstruct(j);
    vec3 n = vec3(0.0);
    int stored = rings[j * (ring_size + 1)];
    int count = abs(stored);
    int fans = stored < 0 ? count - 1 : count;
    for (int k = 0; k < fans; ++k) {
        vec3 a = reconstruct(rings[j * (ring_size + 1) + 1 + k]) - p;
        vec3 b = reconstruct(rings[j * (ring_size + 1) + 1 + (k + 1) % count]) - p;
        n += cross(a, b);
    }
    v_normal = length(n) > 0.0 ? n : vec3(0.0, 0.0, 1.0);
    v_world = p;
    v_color = mesh_color;
    gl_Position = view_projection * vec4(p, 1.0);
}
