#version 430
// The rectangle of pixels particle_splat.comp wrote (a triangle strip of 4), nothing when it wrote none: the
// composite reads only those.
layout(std430, binding = 4) readonly buffer Covered { ivec4 covered; };  // lowest x, y and highest x, y
uniform ivec2 viewport_size;

void main() {
    if (covered.x > covered.z) {
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);  // outside the clip volume: not drawn
        return;
    }
    vec2 corner = vec2(gl_VertexID & 1, gl_VertexID >> 1);
    vec2 p = mix(vec2(covered.xy), vec2(covered.zw + 1), corner) / vec2(viewport_size);
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
