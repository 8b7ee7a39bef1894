#version 430
in vec3 v_world;
uniform vec3 ground_center;
uniform float ground_size;
uniform float grid_step;
uniform vec3 ground_color;
uniform vec3 line_color;
out vec4 f_color;

float grid(vec2 coord) {
    vec2 g = abs(fract(coord - 0.5) - 0.5) / fwidth(coord);
    return 1.0 - min(min(g.x, g.y), 1.0);
}

void main() {
    vec2 c = v_world.xz;
    float minor = grid(c / grid_step);
    float major = grid(c / (grid_step * 5.0));
    float fade = 1.0 - smoothstep(0.35, 1.0, length(v_world - ground_center) / ground_size);
    vec3 color = mix(ground_color, line_color, max(0.45 * minor, 0.9 * major) * fade);
    f_color = vec4(color, fade);
}
