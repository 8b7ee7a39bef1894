#version 430
// Area-weighted vertex normals of the deformed face: the sum over each vertex's triangles of
// cross(b - a, c - a), a the vertex and (b, c) the triangle's other two corners in winding order
// (incident[incident_offsets[j] .. incident_offsets[j + 1]]), normalised.
layout(local_size_x = 64) in;

layout(std430, binding = 3) readonly buffer Positions { vec4 positions[]; };
layout(std430, binding = 4) writeonly buffer Normals { vec4 normals[]; };
layout(std430, binding = 7) readonly buffer Offsets { int incident_offsets[]; };
layout(std430, binding = 8) readonly buffer Incident { ivec2 incident[]; };

uniform int n_vertices;

void main() {
    int j = int(gl_GlobalInvocationID.x);
    if (j >= n_vertices) return;
    vec3 a = positions[j].xyz;
    vec3 n = vec3(0.0);
    for (int k = incident_offsets[j]; k < incident_offsets[j + 1]; ++k) {
        ivec2 bc = incident[k];
        n += cross(positions[bc.x].xyz - a, positions[bc.y].xyz - a);
    }
    float len = length(n);
    normals[j] = vec4(len > 0.0 ? n / len : vec3(0.0, 0.0, 1.0), 0.0);
}
