// The fitted model relit: the GPU twin of render::renderRelit (lib/render/relight_renderer.cpp).
// One invocation per pixel: the triangle the id pass (rasterize_depth.comp with TRIANGLE_IDS) left
// at the pixel's undistorted position, the pixel ray's exact hit on it (Möller–Trumbore), the
// coefficients, normals and frame normals interpolated over the observed vertices, the model
// evaluated (reflectance.glsl), the shadow map tested (depth_maps.glsl), clamped and decoded.
layout(local_size_x = 64) in;

#include "common.glsl"

layout(std430, binding = 0) readonly buffer Vertices { vec4 vertices[]; };  // position, normal, frame normal
layout(std430, binding = 1) readonly buffer Triangles { uint triangles[]; };
layout(std430, binding = 2) readonly buffer Ids { uint ids[]; };           // per pixel; 0xFFFFFFFF: none
layout(std430, binding = 3) readonly buffer Undistorted { vec2 undistorted[]; };  // per pixel, with distortion
layout(std430, binding = 4) readonly buffer Coefficients { float coefficients[]; };  // uFloats a vertex
layout(std430, binding = 5) readonly buffer States { uint states[]; };     // 0: unobserved (or degrees: < 0)
layout(std430, binding = 6) readonly buffer ShadowDepth { uint shadowDepth[]; };
layout(std430, binding = 7) readonly buffer Params { float pf[]; };
layout(std430, binding = 8) writeonly buffer Colour { vec4 colour[]; };    // linear RGB, alpha
layout(std430, binding = 9) writeonly buffer Modelled { uint modelled[]; };
layout(std430, binding = 10) readonly buffer Learned { float learned[]; };  // the learned model's basis

#include "depth_maps.glsl"
#define RELUME_LEARNED_BASIS
int learnedGrid() { return int(pf[48]); }
int learnedTerms() { return int(pf[39]); }
#include "reflectance.glsl"

// Param slots (render/gpu_relight_renderer.cpp): 0..8 camera→world rotation (rows), 9..11 centre,
// 12..14 light, 15..17 shadow u, 18..20 shadow v, 21 originU, 22 originV, 23 scale, 24 normal
// offset, 25 slope scale, 26 max tan, 27 shadow constant bias, 28 ambient, 29..32 fx fy cx cy,
// 33..35 unobserved colour; then small integers: 36 width, 37 height, 38 model, 39 terms,
// 40 floats, 41 luminance, 42 srgb domain, 43 fits shadows, 44 shadow map, 45 shadow size,
// 46 distortion, 47 states are the GPU fitter's degrees (int, −1: unobserved), 48 the learned
// model's grid G (its G² × terms values in `learned`).
vec3 pfVec(int i) { return vec3(pf[i], pf[i + 1], pf[i + 2]); }
int pint(int i) { return int(pf[i]); }

bool observed(uint v) { return pint(47) != 0 ? int(states[v]) >= 0 : states[v] != 0u; }

vec3 vertexPosition(uint v) { return vertices[3u * v].xyz; }
vec3 vertexNormal(uint v) { return vertices[3u * v + 1u].xyz; }
vec3 vertexFrameNormal(uint v) { return vertices[3u * v + 2u].xyz; }

void main() {
    const int width = pint(36), height = pint(37);
    const uint pixel = dispatchIndex();
    if (pixel >= uint(width * height)) return;
    colour[pixel] = vec4(0.0);
    modelled[pixel] = 0u;
    vec2 uv = vec2(float(pixel % uint(width)), float(pixel / uint(width)));
    if (pint(46) != 0) uv = undistorted[pixel];
    const int ix = lroundf(uv.x), iy = lroundf(uv.y);
    if (ix < 0 || iy < 0 || ix >= width || iy >= height) return;
    const uint tri = ids[uint(iy) * uint(width) + uint(ix)];
    if (tri == 0xFFFFFFFFu) return;
    const uint t0 = triangles[3u * tri], t1 = triangles[3u * tri + 1u], t2 = triangles[3u * tri + 2u];
    const vec3 a = vertexPosition(t0);
    precise vec3 ab = vertexPosition(t1) - a;
    precise vec3 ac = vertexPosition(t2) - a;
    precise vec3 dirCam = vec3((uv.x - pf[31]) / pf[29], (uv.y - pf[32]) / pf[30], 1.0);
    precise vec3 dir = vec3(dot3(pfVec(0), dirCam), dot3(pfVec(3), dirCam), dot3(pfVec(6), dirCam));
    precise vec3 pvec = cross(dir, ac);
    precise float det = dot3(ab, pvec);
    if (abs(det) < 1e-20) return;
    precise vec3 tvec = pfVec(9) - a;
    precise float b1 = dot3(tvec, pvec) / det;
    precise vec3 qvec = cross(tvec, ab);
    precise float b2 = dot3(dir, qvec) / det;
    precise float b0 = 1.0 - b1 - b2;
    b0 = max(b0, 0.0);
    b1 = max(b1, 0.0);
    b2 = max(b2, 0.0);
    precise float sum = b0 + b1 + b2;
    if (!(sum > 0.0)) return;
    const float bary[3] = float[3](b0 / sum, b1 / sum, b2 / sum);
    const uint corner[3] = uint[3](t0, t1, t2);
    precise vec3 point = bary[0] * a + bary[1] * vertexPosition(t1) + bary[2] * vertexPosition(t2);

    const int floats = pint(40);
    float c[27];
    for (int i = 0; i < 27; ++i) c[i] = 0.0;
    vec3 n = vec3(0.0), frameNormal = vec3(0.0);
    float observedWeight = 0.0;
    bool anyObserved = false, allObserved = true;
    for (int k = 0; k < 3; ++k) {
        const float b = bary[k];
        n += b * vertexNormal(corner[k]);
        frameNormal += b * vertexFrameNormal(corner[k]);
        if (!observed(corner[k])) {
            allObserved = false;
            continue;
        }
        anyObserved = true;
        observedWeight += b;
        for (int i = 0; i < floats; ++i) c[i] += b * coefficients[uint(floats) * corner[k] + uint(i)];
    }
    if (!anyObserved) {
        colour[pixel] = vec4(pfVec(33), 1.0);
        return;
    }
    const float inv = observedWeight > 0.0 ? 1.0 / observedWeight : 1.0;
    for (int i = 0; i < floats; ++i) c[i] *= inv;
    n = n / sqrt(dot3(n, n));
    const vec3 l = pfVec(12);
    const vec3 e = normalize(pfVec(9) - point);
    const vec3 fn = frameNormal / sqrt(dot3(frameNormal, frameNormal));
    const mat3 frame = tangentFrame(fn);
    const vec3 local = vec3(dot3(l, frame[0]), dot3(l, frame[1]), dot3(l, frame[2]));
    const float x = 2.0 * dot3(n, l) * dot3(n, e) - dot3(l, e);
    const float nl = dot3(n, l);
    const ShadowTest shadow = ShadowTest(l, pfVec(15), pfVec(18), pf[21], pf[22], pf[23], pf[24], pf[25], pf[26],
                                         pf[27], pint(45));
    const bool lit = pint(43) != 0 || (nl > 0.0 && (pint(44) == 0 || shadowUnoccluded(shadow, point, n)));
    float phi[kMaxBasis];
    evaluateBasis(pint(38), local, x, nl, !lit, phi);
    const int terms = pint(39);
    vec3 rgb;
    if (pint(41) != 0) {
        float y = 0.0;
        for (int j = 0; j < terms; ++j) y += c[j] * phi[j];
        rgb = vec3(c[terms] * y, c[terms + 1] * y, c[terms + 2] * y);
    } else {
        for (int ch = 0; ch < 3; ++ch) {
            float acc = 0.0;
            for (int j = 0; j < terms; ++j) acc += c[ch * terms + j] * phi[j];
            rgb[ch] = acc;
        }
    }
    const float scale = lit ? 1.0 : pf[28];
    for (int ch = 0; ch < 3; ++ch) {
        float v = clamp(rgb[ch], 0.0, 1.0);
        if (pint(42) != 0) v = srgbToLinear(v);
        rgb[ch] = v * scale;
    }
    colour[pixel] = vec4(rgb, 1.0);
    if (allObserved) modelled[pixel] = 255u;
}
