#version 430
// One material of a face (MATERIAL, defined by the loader; each is drawn on its own so that no
// fragment runs another's code). SKIN: wrapped diffuse with a warm tint where the light wraps
// round (light through skin), sky and ground ambient, a weak broad specular rising at grazing
// angles; with a heat map the skin takes the influence ramp instead of its colour. CAVITY: the
// mouth and the eye sockets, dark and darker inside. EYE: sclera, iris, pupil and a sharp
// highlight. CAP: shaded skin, darker. TEETH: ivory, a dark line between teeth (v_aux.y counts
// them along the row), darker towards the back of the mouth (v_aux.x, 0 in front, 1 at the ends)
// and for the lower row (v_aux.z = 1), which the upper shades.
#define SKIN 0
#define CAVITY 1
#define EYE 2
#define CAP 3
#define TEETH 4

in vec3 v_world;
in vec3 v_normal;
in vec3 v_aux;
in float v_heat;

uniform vec3 camera_position;
uniform vec3 skin_color;
uniform vec3 forward_rest;  // the face's gaze in the rest frame, where v_aux is
uniform bool use_heat;

out vec4 f_color;

const vec3 KEY = vec3(0.4418, 0.5785, 0.6855);   // unit: from the front, above, the viewer's right
const vec3 FILL = vec3(-0.8549, 0.0570, 0.5155);

vec3 heat_ramp(float t) {
    // Dark blue -> magenta -> orange -> pale yellow (ordered in lightness, like "inferno").
    t = clamp(t, 0.0, 1.0);
    vec3 c0 = vec3(0.10, 0.07, 0.28);
    vec3 c1 = vec3(0.55, 0.12, 0.50);
    vec3 c2 = vec3(0.93, 0.40, 0.18);
    vec3 c3 = vec3(0.99, 0.93, 0.55);
    return t < 0.4 ? mix(c0, c1, t / 0.4) : t < 0.75 ? mix(c1, c2, (t - 0.4) / 0.35) : mix(c2, c3, (t - 0.75) / 0.25);
}

void main() {
    vec3 v = normalize(camera_position - v_world);
    vec3 n = normalize(v_normal);
    n = dot(n, v) < 0.0 ? -n : n;  // two-sided (a mesh that is not closed shows its inner side)
    float nl = dot(n, KEY);
    float wrapped = max((nl + 0.5) * (1.0 / 1.5), 0.0);
    vec3 h = normalize(KEY + v);
    float nh = max(dot(n, h), 0.0);
#if MATERIAL == EYE
    float c = dot(normalize(v_aux), forward_rest);
    float iris = smoothstep(0.845, 0.86, c);   // about 31 degrees from the gaze
    float pupil = smoothstep(0.962, 0.968, c); // about 15 degrees
    float limbus = smoothstep(0.80, 0.86, c) * (1.0 - smoothstep(0.86, 0.90, c));
    vec3 sclera = vec3(0.86, 0.84, 0.80) * (0.55 + 0.45 * smoothstep(-0.2, 0.7, c));
    vec3 iris_color = mix(vec3(0.30, 0.20, 0.12), vec3(0.45, 0.33, 0.20), smoothstep(0.86, 0.96, c));
    vec3 base = mix(mix(sclera, iris_color, iris) * (1.0 - 0.35 * limbus), vec3(0.02), pupil);
    float fill = max(dot(n, FILL), 0.0);
    f_color = vec4(base * (0.25 + 0.6 * wrapped + 0.15 * fill) + vec3(0.9 * pow(nh, 180.0)), 1.0);
#elif MATERIAL == TEETH
    float centre = 1.0 - 2.0 * abs(fract(v_aux.y) - 0.5);  // 0 where two teeth meet, 1 mid-tooth
    float between = 1.0 - 0.45 * (1.0 - smoothstep(0.0, 0.14, centre));
    vec3 base = vec3(0.86, 0.82, 0.72) * between * (1.0 - 0.65 * v_aux.x * v_aux.x) * (1.0 - 0.25 * v_aux.z);
    f_color = vec4(base * (0.30 + 0.55 * wrapped) + vec3(0.25 * pow(nh, 40.0)), 1.0);
#elif MATERIAL == CAVITY
    vec3 base = mix(vec3(0.36, 0.10, 0.10), vec3(0.03, 0.01, 0.01), smoothstep(0.0, 0.8, v_aux.x));
    f_color = vec4(base * (0.35 + 0.65 * wrapped), 1.0);
#else
    float lambert = max(nl, 0.0);
    float fill = max(dot(n, FILL), 0.0);
    float sky = 0.5 + 0.5 * n.y;
    float g = 1.0 - max(dot(n, v), 0.0);
    float grazing = g * g;
    grazing *= grazing * g;  // Schlick's (1 - n.v)^5
    vec3 albedo = use_heat ? heat_ramp(v_heat) : skin_color;
    vec3 diffuse = albedo * (0.72 * wrapped + 0.16 * fill + 0.10 + 0.16 * sky)
                 + vec3(0.18, 0.045, 0.018) * (wrapped - lambert);  // warm where the light wraps round
    float spec = pow(nh, 24.0) * (0.055 + 0.26 * grazing) * (use_heat ? 0.5 : 1.0);
    vec3 color = diffuse + vec3(spec);
#if MATERIAL == CAP
    color *= 0.7;
#endif
    f_color = vec4(color, 1.0);
#endif
}
