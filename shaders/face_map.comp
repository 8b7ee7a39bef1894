#version 430
// A marker take's face for this frame: V = V0 + W (X - X0) (the rig's rest vertices in the
// reconstruction's basis and its marker-to-mesh map W, both extended to the parts and uploaded
// once), moved by the head's transform and the placement (world). Per frame only the markers'
// displacements X - X0 (in the head's frame) and world change. W's rows and the displacements'
// coordinates are packed four markers to a vec4 (zero past the last marker).
layout(local_size_x = 64) in;
#include "reconstruct.glsl"

layout(std430, binding = 3) writeonly buffer Positions { vec4 positions[]; };
layout(std430, binding = 9) readonly buffer Map { vec4 map_weights[]; };  // row j: W[j, 4q .. 4q + 4)
layout(std430, binding = 10) readonly buffer Moves { vec4 moves[]; };     // x of 4 markers, y, z; then the next 4

uniform int n_quads;  // ceil(n_markers / 4)

void main() {
    int j = int(gl_GlobalInvocationID.x);
    if (j >= n_points) return;
    vec3 d = vec3(0.0);
    int row = j * n_quads;
    for (int q = 0; q < n_quads; ++q) {
        vec4 w = map_weights[row + q];
        d += vec3(dot(w, moves[3 * q]), dot(w, moves[3 * q + 1]), dot(w, moves[3 * q + 2]));
    }
    positions[j] = vec4((world * vec4(basis[j].xyz + d, 1.0)).xyz, 1.0);
}
