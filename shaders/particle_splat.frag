#version 430
// Composites particle_splat.comp's sums, premultiplied: light L over opacity A gives L (1 - e^-A) / A with
// e^-A of what is behind (A small: L added, A of it hidden, as sprites drawn one over another). Each sum
// read is set back to zero for the next frame's splat (no clearing pass, no upload).
layout(r32ui, binding = 0) uniform uimage2D light_rg;
layout(r32ui, binding = 1) uniform uimage2D light_ba;
uniform ivec2 viewport_origin;
out vec4 f_color;

void main() {
    ivec2 c = ivec2(gl_FragCoord.xy) - viewport_origin;
    uint rg = imageLoad(light_rg, c).r;
    uint ba = imageLoad(light_ba, c).r;
    if ((rg | ba) == 0u) discard;
    imageStore(light_rg, c, uvec4(0u));
    imageStore(light_ba, c, uvec4(0u));
    vec4 sum = vec4(uvec4(rg & 0xFFFFu, rg >> 16, ba & 0xFFFFu, ba >> 16)) / SPLAT_UNIT;
    float kept = 1.0 - exp(-sum.a);
    f_color = vec4(sum.rgb * (sum.a > 1e-4 ? kept / sum.a : 1.0), kept);
}
