// Reconstruction on the GPU: p_j = E{x}_j + sum_i c_i (P A)_{j,i} + frame_j + root.
// basis[i * n_points + j] holds the mean (i = 0) and mixing column i (i >= 1) of point j;
// only the per-frame coefficients c (weights * u(t) + offsets), the root offset and,
// where a per-frame residual is kept, frame[] change from frame to frame.
layout(std430, binding = 0) readonly buffer Basis { vec4 basis[]; };
layout(std430, binding = 1) readonly buffer Frame { vec4 frame_data[]; };

uniform int n_points;
uniform int n_coeffs;
uniform float coeffs[MAX_COEFFS];
uniform bool use_frame_data;
uniform vec3 root_offset;
uniform mat4 world;  // up-axis conversion and side-by-side placement

// The sum before placement, w included: basis and frame w are 0 except where a layer carries a
// per-point scalar reconstructed with the position (a particle's temperature).
vec4 reconstruct_sum(int j) {
    vec4 p = basis[j];
    for (int i = 0; i < n_coeffs; ++i) {
        p += coeffs[i] * basis[(i + 1) * n_points + j];
    }
    if (use_frame_data) {
        p += frame_data[j];
    }
    return p;
}

vec3 placed(vec3 p) {
    return (world * vec4(p + root_offset, 1.0)).xyz;
}

vec3 reconstruct(int j) {
    return placed(reconstruct_sum(j).xyz);
}
