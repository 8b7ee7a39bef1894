#version 430
in float v_age;
in float v_later;
flat in int v_other;
uniform vec4 color;
out vec4 f_color;

void main() {
    if (v_later > 0.0 || v_other != 0) discard;
    f_color = vec4(color.rgb, color.a * mix(1.0, 0.35, clamp(v_age, 0.0, 1.0)));
}
