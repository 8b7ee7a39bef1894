#version 430
// Fast approximate antialiasing (after Lottes' FXAA): blends along the local edge direction.
in vec2 v_uv;
uniform sampler2D image;
out vec4 f_color;

const float REDUCE_MIN = 1.0 / 128.0;
const float REDUCE_MUL = 1.0 / 8.0;
const float SPAN_MAX = 8.0;
const float EDGE_MIN = 1.0 / 24.0;
const float EDGE_SHARE = 1.0 / 8.0;

float luma(vec3 c) { return dot(c, vec3(0.299, 0.587, 0.114)); }

vec3 tap(ivec2 c, ivec2 last) { return texelFetch(image, clamp(c, ivec2(0), last), 0).rgb; }

void main() {
    // Neighbour taps at texel centres, fetched (no filtering: far cheaper on a software
    // rasteriser) and clamped at the image's edges.
    ivec2 c = ivec2(gl_FragCoord.xy);
    ivec2 last = textureSize(image, 0) - 1;
    vec3 m = tap(c, last);
    float lnw = luma(tap(c + ivec2(-1, -1), last));
    float lne = luma(tap(c + ivec2(1, -1), last));
    float lsw = luma(tap(c + ivec2(-1, 1), last));
    float lse = luma(tap(c + ivec2(1, 1), last));
    float lm = luma(m);
    float lo = min(lm, min(min(lnw, lne), min(lsw, lse)));
    float hi = max(lm, max(max(lnw, lne), max(lsw, lse)));
    if (hi - lo < max(EDGE_MIN, hi * EDGE_SHARE)) {  // flat: most of the image stops here
        f_color = vec4(m, 1.0);
        return;
    }
    vec2 px = 1.0 / vec2(textureSize(image, 0));
    vec2 dir = vec2(-((lnw + lne) - (lsw + lse)), (lnw + lsw) - (lne + lse));
    float reduce = max((lnw + lne + lsw + lse) * 0.25 * REDUCE_MUL, REDUCE_MIN);
    float scale = 1.0 / (min(abs(dir.x), abs(dir.y)) + reduce);
    dir = clamp(dir * scale, vec2(-SPAN_MAX), vec2(SPAN_MAX)) * px;
    vec3 a = 0.5 * (texture(image, v_uv + dir * (1.0 / 3.0 - 0.5)).rgb + texture(image, v_uv + dir * (2.0 / 3.0 - 0.5)).rgb);
    vec3 b = 0.5 * a + 0.25 * (texture(image, v_uv - dir * 0.5).rgb + texture(image, v_uv + dir * 0.5).rgb);
    float lb = luma(b);
    f_color = vec4((lb < lo || lb > hi) ? a : b, 1.0);
}
