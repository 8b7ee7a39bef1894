#version 430
// Composites the splat image into the scene: colour from the height ramp, depth from the splat.
layout(r32ui, binding = 0) readonly uniform uimage2D splat;
uniform ivec2 viewport_origin;
uniform int splat_radius;
uniform vec3 color_low;
uniform vec3 color_high;
out vec4 f_color;

void main() {
    // Grow the one-pixel splats into discs of splat_radius pixels: the nearest value wins.
    ivec2 c = ivec2(gl_FragCoord.xy) - viewport_origin;
    ivec2 last = imageSize(splat) - 1;
    uint v = 0xFFFFFFFFu;
    for (int dy = -splat_radius; dy <= splat_radius; ++dy) {
        for (int dx = -splat_radius; dx <= splat_radius; ++dx) {
            if (dx * dx + dy * dy <= splat_radius * splat_radius + splat_radius) {
                v = min(v, imageLoad(splat, clamp(c + ivec2(dx, dy), ivec2(0), last)).r);
            }
        }
    }
    if (v == 0xFFFFFFFFu) discard;
    float t = float(v & 255u) / 255.0;
    float depth = float(v >> 8) / 16777215.0;
    gl_FragDepth = depth;
    f_color = vec4(mix(color_low, color_high, t) * (0.55 + 0.45 * (1.0 - depth) * 8.0 / (1.0 + 7.0 * (1.0 - depth))), 1.0);
}
