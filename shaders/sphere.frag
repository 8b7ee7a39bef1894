#version 430
#include "lighting.glsl"

in vec3 v_world;
flat in vec3 v_center;
flat in float v_radius;
flat in vec3 v_color;
uniform mat4 view_projection;
out vec4 f_color;

void main() {
    vec3 d = normalize(v_world - camera_position);
    vec3 oc = camera_position - v_center;
    float b = dot(oc, d);
    float disc = b * b - (dot(oc, oc) - v_radius * v_radius);
    if (disc < 0.0) discard;
    vec3 hit = camera_position + d * (-b - sqrt(disc));
    vec4 clip = view_projection * vec4(hit, 1.0);
    gl_FragDepth = 0.5 * (clip.z / clip.w) + 0.5;
    f_color = vec4(shade(v_color, hit - v_center, hit), 1.0);
}
