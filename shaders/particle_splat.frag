#version 430
// Composites particle_splat.comp's sums, premultiplied: light L over opacity A gives L (1 - e^-A) / A with
// e^-A of what is behind (A small: L added, A of it hidden, as sprites drawn one over another).
uniform usampler2D light_rg;
uniform usampler2D light_ba;
uniform ivec2 viewport_origin;
out vec4 f_color;

void main() {
    ivec2 c = ivec2(gl_FragCoord.xy) - viewport_origin;
    uint rg = texelFetch(light_rg, c, 0).r;
    uint ba = texelFetch(light_ba, c, 0).r;
    if ((rg | ba) == 0u) discard;
    vec4 sum = vec4(uvec4(rg & 0xFFFFu, rg >> 16, ba & 0xFFFFu, ba >> 16)) / SPLAT_UNIT;
    float kept = 1.0 - exp(-sum.a);
    f_color = vec4(sum.rgb * (sum.a > 1e-4 ? kept / sum.a : 1.0), kept);
}
