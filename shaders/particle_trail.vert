#version 430
// Trails: line segments of followed particles and of the plume's top, each vertex with its frame.
in vec3 in_position;
in float in_frame;
in float in_kind;            // 0: a particle's trajectory, 1: the plume's top

uniform mat4 view_projection;
uniform mat4 world;          // the particle layer's placement
uniform float frame;         // the frame shown: later segments are not drawn
uniform float n_frames;
uniform float kind;          // the kind this pass draws

out float v_age;             // frames behind the one shown, over the clip
out float v_later;           // > 0 for a vertex after the frame shown
flat out int v_other;        // a vertex of the other kind (not this pass's)

void main() {
    gl_Position = view_projection * (world * vec4(in_position, 1.0));
    v_age = (frame - in_frame) / max(n_frames, 1.0);
    v_later = in_frame - frame;
    v_other = int(abs(in_kind - kind) > 0.5);
}
