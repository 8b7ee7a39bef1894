#version 430
#include "reconstruct.glsl"

// Soft particle sprites: one point per particle, its position and its temperature (the w of the
// reconstruction) rebuilt here from the live coefficients; colour and opacity from the ramp texture.
layout(std430, binding = 3) readonly buffer Lifetimes { vec2 lifetimes[]; };  // first and last frame alive

uniform mat4 view_projection;
uniform float sprite_size;     // world units across, at the ramp's hot end
uniform float smoke_growth;    // how much wider a sprite is at the cold end
uniform float viewport_height;
uniform float focal;           // 1 / tan(fov / 2)
uniform float frame;           // the frame drawn (fractional between frames)
uniform bool use_lifetimes;
uniform float cold;
uniform float hot;
uniform sampler2D ramp;        // RAMP_SIZE x 1, rtedit.motion.temperature_ramp.ramp_table
uniform vec2 glow;             // ramp positions where particles begin to glow and glow fully (GLOW)

out vec4 v_color;              // ramp colour, and opacity
out float v_glow;              // 0: smoke, composited over; 1: fire, its light added
out float v_cover;             // the sprite's share of a pixel when it is smaller than one

void main() {
    int j = gl_VertexID;
    if (use_lifetimes) {
        vec2 life = lifetimes[j];
        if (frame < life.x || frame > life.y) {
            gl_Position = vec4(2.0, 2.0, 2.0, 1.0);  // outside the clip volume: not drawn
            gl_PointSize = 1.0;
            return;
        }
    }
    vec4 sum = reconstruct_sum(j);
    vec4 clip = view_projection * vec4(placed(sum.xyz), 1.0);
    gl_Position = clip;
    float s = clamp((sum.w - cold) / max(hot - cold, 1e-6), 0.0, 1.0);
    float size = sprite_size * mix(smoke_growth, 1.0, s) * focal * viewport_height * 0.5 / max(clip.w, 1e-6);
    gl_PointSize = max(size, 1.0);
    v_cover = min(size * size, 1.0);
    v_glow = smoothstep(glow.x, glow.y, s);
    v_color = texture(ramp, vec2((s * (RAMP_SIZE - 1) + 0.5) / RAMP_SIZE, 0.5));
}
