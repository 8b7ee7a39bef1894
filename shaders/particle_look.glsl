// A particle as drawn: where it is, how large, its light and opacity (particle.vert, particle_splat.comp).
// Position and temperature (the w of the reconstruction) come from the live coefficients; colour and opacity
// from the ramp texture (rtedit.motion.temperature_ramp.ramp_table).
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
uniform sampler2D ramp;        // RAMP_SIZE x 1
uniform vec2 glow;             // ramp positions where particles begin to glow and glow fully (GLOW)
uniform float intensity;       // one sprite's light and opacity at its centre

// A sprite of S pixels holds ENERGY S^2 of its centre value (the falloff (1 - r^2)^3 over its disc, pi / 16);
// one narrower than MIN_SIZE pixels is drawn MIN_SIZE wide with its light scaled down to hold as much.
const float ENERGY = 0.19635;
const float MIN_SIZE = 2.26;   // sqrt(1 / ENERGY): a sprite this wide holds its centre value

// False for a particle not alive at the frame. ``light`` is premultiplied, at the sprite's centre: the light
// it adds (smoke's colour weighted by its opacity, fire's whole colour) and its opacity; ``size`` in pixels.
bool particle(int j, out vec4 clip, out float size, out vec4 light) {
    if (use_lifetimes) {
        vec2 life = lifetimes[j];
        if (frame < life.x || frame > life.y) {
            return false;
        }
    }
    vec4 sum = reconstruct_sum(j);
    clip = view_projection * vec4(placed(sum.xyz), 1.0);
    float s = clamp((sum.w - cold) / max(hot - cold, 1e-6), 0.0, 1.0);
    size = sprite_size * mix(smoke_growth, 1.0, s) * focal * viewport_height * 0.5 / max(clip.w, 1e-6);
    vec4 c = texture(ramp, vec2((s * (RAMP_SIZE - 1) + 0.5) / RAMP_SIZE, 0.5));
    light = vec4(c.rgb * mix(c.a, 1.0, smoothstep(glow.x, glow.y, s)), c.a) * intensity;
    return true;
}
