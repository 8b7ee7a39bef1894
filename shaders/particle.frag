#version 430
// A soft round sprite, premultiplied: glowing fire adds its light, smoke hides what is behind it;
// drawn with blend (ONE, ONE_MINUS_SRC_ALPHA), no sorting.
in vec4 v_light;
out vec4 f_color;

void main() {
    vec2 c = gl_PointCoord * 2.0 - 1.0;
    float q = 1.0 - dot(c, c);
    if (q <= 0.0) discard;
    f_color = v_light * (q * q * q);  // near-Gaussian (exp(-3 r^2) within 5 %), zero at the rim
}
