#version 430
#include "reconstruct.glsl"

// Point sprites: one vertex per particle or marker, positions reconstructed here.
uniform mat4 view_projection;
uniform float point_size;    // world units
uniform float viewport_height;
uniform float focal;         // 1 / tan(fov / 2)
uniform vec3 color_low;
uniform vec3 color_high;
uniform float height_low;
uniform float height_high;

out vec3 v_color;

void main() {
    vec3 p = reconstruct(gl_VertexID);
    vec4 clip = view_projection * vec4(p, 1.0);
    gl_Position = clip;
    gl_PointSize = max(1.5, point_size * focal * viewport_height * 0.5 / max(clip.w, 1e-6));
    float t = clamp((p.y - height_low) / max(height_high - height_low, 1e-6), 0.0, 1.0);
    v_color = mix(color_low, color_high, t);
}
