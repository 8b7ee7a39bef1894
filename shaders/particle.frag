#version 430
// A soft round sprite, premultiplied: glowing fire adds its light (low opacity), smoke hides
// what is behind it (high opacity); drawn with blend (ONE, ONE_MINUS_SRC_ALPHA), no sorting.
in vec4 v_color;
in float v_cover;
in float v_glow;
uniform float intensity;       // one sprite's light and opacity at its centre
out vec4 f_color;

void main() {
    vec2 c = gl_PointCoord * 2.0 - 1.0;
    float r2 = dot(c, c);
    if (r2 >= 1.0) discard;
    float falloff = exp(-4.0 * r2) * (1.0 - r2);  // near-Gaussian, zero at the rim
    float a = falloff * intensity * v_cover;
    f_color = vec4(v_color.rgb * a * mix(v_color.a, 1.0, v_glow), v_color.a * a);
}
