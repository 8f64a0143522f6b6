// One photo projected onto the mesh's vertices: the GPU twin of samples::projectPhoto
// (lib/samples/projection.cpp), given the camera depth map and the shadow map that
// rasterize_depth.comp rendered. One invocation per vertex runs the CPU's tests in its order and
// arithmetic (float where the CPU uses float, double where it uses double, `precise` throughout):
// facing the camera, visible in the depth map, inside the image with its four bilinear taps on its
// own surface, outside the mask, lit and not in cast shadow, no tap clipped. It writes the
// bilinear colour and the outcome; the colour correction and the 16-bit quantisation follow on
// the CPU (projection::finishSample), as the samples are assembled.
layout(local_size_x = 64) in;

#include "common.glsl"

layout(std430, binding = 0) readonly buffer Vertices { vec4 vertices[]; };  // position, normal, frame normal
layout(std430, binding = 2) readonly buffer CameraDepth { uint cameraDepth[]; };  // ordered bits of 1/z
layout(std430, binding = 3) readonly buffer ShadowDepth { uint shadowDepth[]; };  // ordered bits of p·l
layout(std430, binding = 4) readonly buffer Photo { float photo[]; };             // linear RGB, row-major
layout(std430, binding = 5) readonly buffer Mask { uint mask[]; };                // bytes, four a word
layout(std430, binding = 6) readonly buffer ParamsF { float pf[]; };
layout(std430, binding = 7) readonly buffer ParamsD { double pd[]; };
layout(std430, binding = 8) readonly buffer ParamsI { int pi[]; };
layout(std430, binding = 9) writeonly buffer Result { vec4 result[]; };  // rgb, outcome

#include "depth_maps.glsl"

// Parameter slots (samples/gpu_projection.cpp writes them in this order).
// pf: 0..8 R (rows), 9..11 t, 12..14 camera centre, 15..17 light, 18..20 shadow u, 21..23 shadow v,
//     24 shadow originU, 25 originV, 26 scale, 27 normal offset, 28 slope scale, 29 max tan,
//     30 camera constant bias, 31 shadow constant bias, 32 min cos view, 33 min cos light, 34 saturation
// pd: 0..3 map fx fy cx cy, 4..7 photo camera fx fy cx cy, 8..12 k1 k2 p1 p2 k3
// pi: 0 map width, 1 map height, 2 photo width, 3 photo height, 4 shadow size, 5 has mask,
//     6 vertices, 7 keep shadowed, 8 has distortion, 9 first row of the photo band in `photo`,
//     10 first and 11 end row of the band's own rows
// A photo larger than one storage block comes in bands of rows, one dispatch each: a band holds
// its own rows and the next one (a bilinear sample reads rows y0 and y0 + 1), and a dispatch
// writes the vertices whose y0 is its own, and every vertex that fails before sampling (the same
// outcome in every dispatch).
const float kBack = 0.0, kHidden = 1.0, kOutside = 2.0, kUnlit = 3.0, kSaturated = 4.0, kKept = 5.0;

vec3 pfVec(int i) { return vec3(pf[i], pf[i + 1], pf[i + 2]); }
vec3 normalized(vec3 v) {
    precise float n = sqrt(dot3(v, v));
    precise vec3 r = vec3(v.x / n, v.y / n, v.z / n);
    return r;
}
vec3 cameraPoint(vec3 p) {  // R p + t
    precise vec3 q = vec3(dot3(pfVec(0), p), dot3(pfVec(3), p), dot3(pfVec(6), p));
    precise vec3 r = q + pfVec(9);
    return r;
}
int lround(double x) { return int(x >= 0.0LF ? floor(x + 0.5LF) : ceil(x - 0.5LF)); }

float cameraW(int x, int y) { return decode(cameraDepth[uint(y) * uint(pi[0]) + uint(x)]); }
// raster/views.cpp localStep on the camera map: values 1/z, compared as depths.
float cameraLocalStep(int x, int y) {
    precise float c = 1.0 / cameraW(x, y);
    float step = 0.0;
    const int dx[4] = int[4](1, -1, 0, 0), dy[4] = int[4](0, 0, 1, -1);
    for (int k = 0; k < 4; ++k) {
        const int nx = x + dx[k], ny = y + dy[k];
        if (nx < 0 || ny < 0 || nx >= pi[0] || ny >= pi[1]) continue;
        const float w = cameraW(nx, ny);
        if (!finite(w)) continue;
        precise float d = abs(1.0 / w - c);
        step = max(step, d);
    }
    return step;
}

float depthAt(int x, int y) {
    if (x < 0 || y < 0 || x >= pi[0] || y >= pi[1]) return inf();
    const float w = cameraW(x, y);
    precise float z = 1.0 / w;
    return finite(w) ? z : inf();
}

ivec2 mapPixel(vec3 q) {
    const double u = pd[0] * double(q.x) / double(q.z) + pd[2];
    const double v = pd[1] * double(q.y) / double(q.z) + pd[3];
    return ivec2(lround(u), lround(v));
}

// CameraDepthMap::bias
float cameraBias(vec3 p, vec3 n, vec3 q) {
    const ivec2 i = mapPixel(q);
    precise float footprint = q.z / float(pd[0]);
    precise float slope = footprint * tanOfAngle(dot3(n, normalized(pfVec(12) - p)), pf[29]);
    if (i.x >= 0 && i.y >= 0 && i.x < pi[0] && i.y < pi[1] && finite(cameraW(i.x, i.y)))
        slope = max(slope, min(cameraLocalStep(i.x, i.y), footprint * pf[29]));
    precise float b = pf[28] * slope + pf[30];
    return b;
}

// CameraDepthMap::visible
bool visible(vec3 p, vec3 n, vec3 q) {
    if (q.z <= 0.0) return false;
    const ivec2 i = mapPixel(q);
    const float zMap = depthAt(i.x, i.y);
    if (!finite(zMap)) return true;
    precise float limit = zMap + cameraBias(p, n, q);
    return q.z <= limit;
}

// Camera::projectCamera
bool projectPixel(vec3 q, out dvec2 pixel) {
    if (!(q.z > 0.0)) return false;
    double x = double(q.x) / double(q.z), y = double(q.y) / double(q.z);
    if (pi[8] != 0) {
        const double k1 = pd[8], k2 = pd[9], p1 = pd[10], p2 = pd[11], k3 = pd[12];
        const double r2 = x * x + y * y;
        const double radial = 1.0LF + r2 * (k1 + r2 * (k2 + r2 * k3));
        const double xd = x * radial + 2.0LF * p1 * x * y + p2 * (r2 + 2.0LF * x * x);
        const double yd = y * radial + p1 * (r2 + 2.0LF * y * y) + 2.0LF * p2 * x * y;
        x = xd;
        y = yd;
    }
    pixel = dvec2(pd[4] * x + pd[6], pd[5] * y + pd[7]);
    return true;
}

// projection.cpp bilinearAt
bool bilinearAt(dvec2 pixel, out ivec2 p0, out vec2 f) {
    const double slack = 1e-3LF;
    const int width = pi[2], height = pi[3];
    if (!(pixel.x >= -slack && pixel.y >= -slack && pixel.x <= double(width - 1) + slack &&
          pixel.y <= double(height - 1) + slack))
        return false;
    const double px = clamp(pixel.x, 0.0LF, double(width) - 1.0LF), py = clamp(pixel.y, 0.0LF, double(height) - 1.0LF);
    p0 = ivec2(min(int(px), width - 2), min(int(py), height - 2));
    f = vec2(float(px - double(p0.x)), float(py - double(p0.y)));
    return true;
}

// projection.cpp tapsOnSameSurface
bool tapsOnSameSurface(vec3 q, dvec2 pix, ivec2 p0, vec2 f, float bias) {
    const double scale = pd[0] / pd[4];
    const double u = pd[0] * double(q.x) / double(q.z) + pd[2];
    const double v = pd[1] * double(q.y) / double(q.z) + pd[3];
    for (int k = 0; k < 4; ++k) {
        precise float wx = (k & 1) != 0 ? f.x : 1.0 - f.x;
        precise float wy = (k >> 1) != 0 ? f.y : 1.0 - f.y;
        precise float ww = wx * wy;
        if (ww < 1e-6) continue;
        const double tx = double(p0.x + (k & 1)) - pix.x, ty = double(p0.y + (k >> 1)) - pix.y;
        const float z = depthAt(lround(u + tx * scale), lround(v + ty * scale));
        if (!finite(z)) return false;
        precise float limit = q.z - bias;
        if (z < limit) return false;
    }
    return true;
}

ShadowTest shadowTest() {
    return ShadowTest(pfVec(15), pfVec(18), pfVec(21), pf[24], pf[25], pf[26], pf[27], pf[28], pf[29], pf[31], pi[4]);
}

vec3 texel(int x, int y) {
    const uint i = 3u * (uint(y - pi[9]) * uint(pi[2]) + uint(x));
    return vec3(photo[i], photo[i + 1u], photo[i + 2u]);
}

bool masked(dvec2 pix) {
    if (pi[5] == 0) return false;
    const uint i = uint(lround(pix.y)) * uint(pi[2]) + uint(lround(pix.x));
    return ((mask[i >> 2] >> (8u * (i & 3u))) & 0xFFu) != 0u;
}

// The outcome of vertex v up to the sample; true when it reached the sample (p0, f set).
bool testsPassed(uint v, out float outcome, out ivec2 p0, out vec2 f) {
    const vec3 p = vertices[3u * v].xyz, n = vertices[3u * v + 1u].xyz;
    outcome = kBack;
    const vec3 e = normalized(pfVec(12) - p);
    if (!(dot3(n, e) > pf[32])) return false;
    const vec3 q = cameraPoint(p);
    outcome = kHidden;
    if (!visible(p, n, q)) return false;
    outcome = kOutside;
    dvec2 pix;
    if (!projectPixel(q, pix) || !bilinearAt(pix, p0, f)) return false;
    precise float tapBias = 2.0 * cameraBias(p, n, q);
    if (!tapsOnSameSurface(q, pix, p0, f, tapBias)) return false;
    if (masked(pix)) return false;
    outcome = kUnlit;
    if (pi[7] == 0 && (!(dot3(n, pfVec(15)) > pf[33]) || !shadowUnoccluded(shadowTest(), p, n))) return false;
    return true;
}

void main() {
    const uint v = dispatchIndex();
    if (v >= uint(pi[6])) return;
    float outcome;
    ivec2 p0;
    vec2 f;
    if (!testsPassed(v, outcome, p0, f)) {
        result[v] = vec4(0.0, 0.0, 0.0, outcome);
        return;
    }
    if (p0.y < pi[10] || p0.y >= pi[11]) return;  // another band's vertex
    const vec3 c00 = texel(p0.x, p0.y), c10 = texel(p0.x + 1, p0.y);
    const vec3 c01 = texel(p0.x, p0.y + 1), c11 = texel(p0.x + 1, p0.y + 1);
    const float sat = pf[34];
    for (int ch = 0; ch < 3; ++ch)
        if (c00[ch] >= sat || c10[ch] >= sat || c01[ch] >= sat || c11[ch] >= sat) {
            result[v] = vec4(0.0, 0.0, 0.0, kSaturated);
            return;
        }
    precise vec3 top = c00 + f.x * (c10 - c00);
    precise vec3 bottom = c01 + f.x * (c11 - c01);
    precise vec3 value = top + f.y * (bottom - top);
    result[v] = vec4(value, kKept);
}
