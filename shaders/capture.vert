#version 430
#include "reconstruct.glsl"

// Transform feedback: writes reconstructed positions so tests can compare them with the CPU.
out vec3 out_position;

void main() {
    out_position = reconstruct(gl_VertexID);
}
