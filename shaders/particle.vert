#version 430
#include "reconstruct.glsl"
#include "particle_look.glsl"

// Soft particle sprites: one point per particle.
out vec4 v_light;

void main() {
    vec4 clip;
    float size;
    if (!particle(gl_VertexID, clip, size, v_light)) {
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);  // outside the clip volume: not drawn
        gl_PointSize = 1.0;
        return;
    }
    gl_Position = clip;
    gl_PointSize = max(size, MIN_SIZE);
    v_light *= min(size * size / (MIN_SIZE * MIN_SIZE), 1.0);
}
