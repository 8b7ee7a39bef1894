#version 430
// A face: vertices and normals from the compute passes (or the CPU path); in_aux holds an eye's
// direction from its centre or a cavity's depth share (face.frag).
layout(std430, binding = 3) readonly buffer Positions { vec4 positions[]; };
layout(std430, binding = 4) readonly buffer Normals { vec4 normals[]; };
layout(std430, binding = 5) readonly buffer Heat { float heat[]; };

in vec3 in_aux;
uniform mat4 view_projection;
uniform bool use_heat;

out vec3 v_world;
out vec3 v_normal;
out vec3 v_aux;
out float v_heat;

void main() {
    int j = gl_VertexID;
    vec3 p = positions[j].xyz;
    v_world = p;
    v_normal = normals[j].xyz;
    v_aux = in_aux;
    v_heat = use_heat ? heat[j] : 0.0;
    gl_Position = view_projection * vec4(p, 1.0);
}
