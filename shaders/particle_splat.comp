#version 430
// Large particle clouds: each invocation draws one particle's sprite, added with integer atomics in fixed
// point, 16 bits a channel (red | green << 16, blue | opacity << 16), in any order; particle_splat.frag
// composites the sums (order-independent: light L over an opacity sum A lets exp(-A) of the background
// through). A sprite is drawn as its energy, spread bilinearly over the 2 x 2 pixels about its centre (one
// under NEAREST_BELOW pixels across: into the pixel it is in).
// The rectangle of pixels written goes to `covered`, so the composite reads those only.
layout(local_size_x = 256) in;
#include "reconstruct.glsl"
#include "particle_look.glsl"

layout(r32ui, binding = 0) uniform uimage2D light_rg;
layout(r32ui, binding = 1) uniform uimage2D light_ba;
layout(std430, binding = 4) coherent buffer Covered { ivec4 covered; };  // lowest x, y and highest x, y written
uniform ivec2 viewport_size;
const float NEAREST_BELOW = 2.5;  // pixels

void add(ivec2 at, vec4 units) {
    uvec4 v = min(uvec4(units + 0.5), uvec4(0xFFFFu));
    if (v == uvec4(0)) return;
    imageAtomicAdd(light_rg, at, v.r | (v.g << 16));
    imageAtomicAdd(light_ba, at, v.b | (v.a << 16));
}

// The sprite of particle j, and the pixels it may write (lowest x, y, highest x, y); false when none.
bool splat(int j, out ivec4 box) {
    box = ivec4(0);
    if (j >= n_points) return false;
    vec4 clip, light;
    float size;
    if (!particle(j, clip, size, light) || clip.w <= 0.0) return false;
    vec3 ndc = clip.xyz / clip.w;
    if (any(greaterThan(abs(ndc.xy), vec2(1.02))) || abs(ndc.z) > 1.0) return false;
    vec2 p = (ndc.xy * 0.5 + 0.5) * vec2(viewport_size) - 0.5;
    vec4 units = light * (ENERGY * size * size * SPLAT_UNIT);
    if (size < NEAREST_BELOW) {  // a small sprite: all of it in its pixel (a quarter of the atomics)
        ivec2 at = ivec2(p + 0.5);
        box = ivec4(at, at);
        add(at, units);
        return all(greaterThanEqual(at, ivec2(0))) && all(lessThan(at, viewport_size));
    }
    ivec2 q = ivec2(floor(p));
    box = ivec4(max(q, ivec2(0)), min(q + 1, viewport_size - 1));
    vec2 f = p - vec2(q);
    for (int k = 0; k < 4; ++k) {
        ivec2 o = ivec2(k & 1, k >> 1);
        ivec2 at = q + o;
        if (any(lessThan(at, ivec2(0))) || any(greaterThanEqual(at, viewport_size))) continue;
        vec2 w2 = mix(1.0 - f, f, vec2(o));
        add(at, units * (w2.x * w2.y));
    }
    return box.x <= box.z && box.y <= box.w;
}

void main() {
    ivec4 box;
    if (!splat(int(gl_GlobalInvocationID.x), box)) return;
    ivec4 known = covered;  // most sprites fall inside what is known already: no atomics for them
    if (box.x < known.x) atomicMin(covered.x, box.x);
    if (box.y < known.y) atomicMin(covered.y, box.y);
    if (box.z > known.z) atomicMax(covered.z, box.z);
    if (box.w > known.w) atomicMax(covered.w, box.w);
}
