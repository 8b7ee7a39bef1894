#version 430
// A face's vertices for this frame: V = C + sum_i c_i G_i (the reconstruction's basis: C and the
// per-vertex bases, uploaded once), moved by the head's transform and the placement (world),
// written for the normal pass and the draw. Per frame only c and world change.
layout(local_size_x = 64) in;
#include "reconstruct.glsl"

layout(std430, binding = 3) writeonly buffer Positions { vec4 positions[]; };

void main() {
    int j = int(gl_GlobalInvocationID.x);
    if (j >= n_points) return;
    positions[j] = vec4(reconstruct(j), 1.0);
}
