#version 430
in vec2 v_uv;
in float v_strength;
out vec4 f_color;

void main() {
    float r2 = dot(v_uv, v_uv);
    if (r2 > 1.0) discard;
    float a = v_strength * (1.0 - smoothstep(0.0, 1.0, r2));
    f_color = vec4(0.0, 0.0, 0.0, a);
}
