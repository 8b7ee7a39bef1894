#version 430
// Composites the splat image into the scene: colour from the height ramp, depth from the splat.
uniform usampler2D splat;
uniform ivec2 viewport_origin;
uniform int splat_radius;
uniform vec3 color_low;
uniform vec3 color_high;
out vec4 f_color;

void main() {
    // Grow the one-pixel splats into 3-pixel discs (a plus; each tap costs on a software
    // rasteriser): the nearest value wins.
    ivec2 c = ivec2(gl_FragCoord.xy) - viewport_origin;
    uint v = texelFetch(splat, c, 0).r;
    if (splat_radius > 0) {
        ivec2 last = textureSize(splat, 0) - 1;
        v = min(v, texelFetch(splat, clamp(c + ivec2(1, 0), ivec2(0), last), 0).r);
        v = min(v, texelFetch(splat, clamp(c - ivec2(1, 0), ivec2(0), last), 0).r);
        v = min(v, texelFetch(splat, clamp(c + ivec2(0, 1), ivec2(0), last), 0).r);
        v = min(v, texelFetch(splat, clamp(c - ivec2(0, 1), ivec2(0), last), 0).r);
    }
    if (v == 0xFFFFFFFFu) discard;
    float t = float(v & 255u) / 255.0;
    float depth = float(v >> 8) / 16777215.0;
    gl_FragDepth = depth;
    f_color = vec4(mix(color_low, color_high, t) * (0.55 + 0.45 * (1.0 - depth) * 8.0 / (1.0 + 7.0 * (1.0 - depth))), 1.0);
}
