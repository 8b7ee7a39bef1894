#version 430
// Large particle clouds: each invocation draws one particle's sprite as the energy of a soft sprite of its
// size, spread bilinearly over the 2 x 2 pixels about its centre (one under NEAREST_BELOW pixels across: into
// the pixel it is in) and added with integer atomics in fixed point, 16 bits a channel (red | green << 16,
// blue | opacity << 16), in any order; particle_splat.frag composites the sums (order-independent: light L
// over an opacity sum A lets exp(-A) of the background through).
layout(local_size_x = 256) in;
#include "reconstruct.glsl"
#include "particle_look.glsl"

layout(r32ui, binding = 0) uniform uimage2D light_rg;
layout(r32ui, binding = 1) uniform uimage2D light_ba;
uniform ivec2 viewport_size;
const float NEAREST_BELOW = 2.5;  // pixels

void main() {
    int j = int(gl_GlobalInvocationID.x);
    if (j >= n_points) return;
    vec4 clip, light;
    float size;
    if (!particle(j, clip, size, light) || clip.w <= 0.0) return;
    vec3 ndc = clip.xyz / clip.w;
    if (any(greaterThan(abs(ndc.xy), vec2(1.02))) || abs(ndc.z) > 1.0) return;
    float energy = ENERGY * size * size;
    vec2 p = (ndc.xy * 0.5 + 0.5) * vec2(viewport_size) - 0.5;
    vec4 units = light * energy * SPLAT_UNIT;
    if (size < NEAREST_BELOW) {  // a small sprite: all of it in its pixel (a quarter of the atomics)
        ivec2 at = ivec2(p + 0.5);
        uvec4 v = min(uvec4(units + 0.5), uvec4(0xFFFFu));
        imageAtomicAdd(light_rg, at, v.r | (v.g << 16));
        imageAtomicAdd(light_ba, at, v.b | (v.a << 16));
        return;
    }
    ivec2 q = ivec2(floor(p));
    vec2 f = p - vec2(q);
    for (int k = 0; k < 4; ++k) {
        ivec2 o = ivec2(k & 1, k >> 1);
        ivec2 at = q + o;
        if (any(lessThan(at, ivec2(0))) || any(greaterThanEqual(at, viewport_size))) continue;
        vec2 w2 = mix(1.0 - f, f, vec2(o));
        uvec4 v = min(uvec4(units * (w2.x * w2.y) + 0.5), uvec4(0xFFFFu));
        if (v == uvec4(0)) continue;
        imageAtomicAdd(light_rg, at, v.r | (v.g << 16));
        imageAtomicAdd(light_ba, at, v.b | (v.a << 16));
    }
}
