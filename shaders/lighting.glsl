// Soft studio lighting: a key light, a cool fill from below the horizon, rim, ambient.
uniform vec3 camera_position;

vec3 shade(vec3 base, vec3 n, vec3 world_pos) {
    vec3 v = normalize(camera_position - world_pos);
    n = normalize(n);
    n = dot(n, v) < 0.0 ? -n : n;  // two-sided: meshes from files do not always agree on winding
    vec3 key = normalize(vec3(0.45, 0.85, 0.35));
    float diffuse = max(dot(n, key), 0.0);
    float hemi = 0.5 + 0.5 * n.y;
    float rim = pow(1.0 - max(dot(n, v), 0.0), 3.0);
    vec3 h = normalize(key + v);
    float spec = pow(max(dot(n, h), 0.0), 32.0) * 0.25;
    vec3 color = base * (0.28 + 0.62 * diffuse + 0.22 * hemi) + vec3(spec) + 0.18 * rim * vec3(0.8, 0.9, 1.0);
    return color;
}
