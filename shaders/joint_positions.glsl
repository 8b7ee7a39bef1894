// Joint positions reconstructed once per frame (capture.vert into a small buffer):
// bones, joints and shadows read them here instead of reconstructing per vertex.
layout(std430, binding = 3) readonly buffer Joints { float joint_xyz[]; };

vec3 joint_position(int j) {
    return vec3(joint_xyz[3 * j], joint_xyz[3 * j + 1], joint_xyz[3 * j + 2]);
}
