#version 430
// Point splatting for large clouds: each invocation reconstructs one point (the same
// reconstruction as every other drawable), projects it and writes (depth << 8 | colour
// index) into its pixel with atomicMin, so the nearest point wins.
layout(local_size_x = 256) in;
#include "reconstruct.glsl"

layout(r32ui, binding = 0) uniform uimage2D splat;
uniform mat4 view_projection;
uniform ivec2 viewport_size;
uniform float height_low;
uniform float height_high;

void main() {
    int j = int(gl_GlobalInvocationID.x);
    if (j >= n_points) return;
    vec3 p = reconstruct(j);
    vec4 clip = view_projection * vec4(p, 1.0);
    if (clip.w <= 0.0) return;
    vec3 ndc = clip.xyz / clip.w;
    if (any(greaterThan(abs(ndc), vec3(1.05)))) return;
    vec2 pixel = (ndc.xy * 0.5 + 0.5) * vec2(viewport_size);
    uint depth = uint(clamp(ndc.z * 0.5 + 0.5, 0.0, 1.0) * 16777215.0);
    float t = clamp((p.y - height_low) / max(height_high - height_low, 1e-6), 0.0, 1.0);
    ivec2 q = ivec2(pixel);
    if (all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, viewport_size))) {
        // One atomic per point: the composite pass grows each splat to its size.
        imageAtomicMin(splat, q, (depth << 8) | uint(t * 255.0));
    }
}
