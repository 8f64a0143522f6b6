// One candidate light scored over the view's voting vertices: the GPU twin of the scoring in
// lib/suggest/next_light.cpp. Per vertex: lit (N·L above the threshold, not in the shadow map
// rasterize_depth.comp left), then θ of the sample the light would give (the same polynomial
// acos), and its distance to the closest existing sample angle (binary search in the vertex's
// sorted angles); a vertex without samples gains its whole range θ_max. With the light measure
// (pf[19] = 1): the angle to the nearest light that gave the vertex a kept sample (the first of
// the photos nearest the candidate, in the CPU's order and with its cosines, that kept it), at
// most π/2.
layout(local_size_x = 64) in;

#include "common.glsl"

layout(std430, binding = 0) readonly buffer Vertices { vec4 vertices[]; };  // position, normal, frame normal
layout(std430, binding = 1) readonly buffer Voting { uint voting[]; };      // mesh vertex of each voter
layout(std430, binding = 2) readonly buffer Eyes { vec4 eyes[]; };
layout(std430, binding = 3) readonly buffer ThetaMax { float thetaMax[]; };
layout(std430, binding = 4) readonly buffer Offsets { uint offsets[]; };
layout(std430, binding = 5) readonly buffer Angles { float angles[]; };
layout(std430, binding = 6) readonly buffer ShadowDepth { uint shadowDepth[]; };
layout(std430, binding = 7) readonly buffer Params { float pf[]; };
layout(std430, binding = 8) writeonly buffer Partial { float partial[]; };
layout(std430, binding = 9) writeonly buffer Lit { uint lit[]; };
layout(std430, binding = 10) readonly buffer PhotoBits { uint photoBits[]; };  // per voter, pf[21] words
layout(std430, binding = 11) readonly buffer NearerPhotos { uint nearerPhotos[]; };  // within π/2, nearest first
layout(std430, binding = 12) readonly buffer PhotoCosines { float photoCosines[]; };  // candidate · photo light

#include "depth_maps.glsl"

// pf: 0..2 light, 3..5 shadow u, 6..8 shadow v, 9 originU, 10 originV, 11 scale, 12 normal offset,
// 13 slope scale, 14 max tan, 15 constant bias, 16 min cos light, 17 shadow size, 18 voters,
// 19 measure (0 reflection, 1 light), 20 nearer photos, 21 photo words per voter.
vec3 pfVec(int i) { return vec3(pf[i], pf[i + 1], pf[i + 2]); }

float acosFast(float x) {  // suggest/view_samples.h
    const float a = abs(x);
    precise float p = 1.5707963050 + a * (-0.2145988016 + a * (0.0889789874 + a * (-0.0501743046 +
                      a * (0.0308918810 + a * (-0.0170881256 + a * (0.0066700901 + a * -0.0012624911))))));
    precise float r = sqrt(1.0 - a) * p;
    return x >= 0.0 ? r : 3.14159265358979323846 - r;
}

void main() {
    const uint k = dispatchIndex();
    if (k >= uint(pf[18])) return;
    partial[k] = 0.0;
    lit[k] = 0u;
    const uint v = voting[k];
    const vec3 p = vertices[3u * v].xyz, n = vertices[3u * v + 1u].xyz;
    const vec3 l = pfVec(0);
    const ShadowTest shadow = ShadowTest(l, pfVec(3), pfVec(6), pf[9], pf[10], pf[11], pf[12], pf[13], pf[14], pf[15],
                                         int(pf[17]));
    if (!(dot3(n, l) > pf[16]) || !shadowUnoccluded(shadow, p, n)) return;
    if (pf[19] > 0.5) {
        float nearest = 0.0;  // cos(π/2)
        const uint words = uint(pf[21]);
        for (uint j = 0u; j < uint(pf[20]); ++j) {
            const uint i = nearerPhotos[j];
            if (((photoBits[k * words + i / 32u] >> (i % 32u)) & 1u) != 0u) {
                nearest = photoCosines[i];
                break;
            }
        }
        partial[k] = acosFast(min(nearest, 1.0));
        lit[k] = 1u;
        return;
    }
    const vec3 e = eyes[k].xyz;
    precise float x = 2.0 * dot3(n, l) * dot3(n, e) - dot3(l, e);
    const float theta = min(acosFast(clamp(x, -1.0, 1.0)), thetaMax[k]);
    float closest = thetaMax[k];
    uint lo = offsets[k], hi = offsets[k + 1u];
    const uint first = lo, last = hi;
    while (lo < hi) {  // the first angle ≥ theta
        const uint mid = (lo + hi) / 2u;
        if (angles[mid] < theta) lo = mid + 1u;
        else hi = mid;
    }
    if (lo != last) closest = min(closest, angles[lo] - theta);
    if (lo != first) closest = min(closest, theta - angles[lo - 1u]);
    partial[k] = closest;
    lit[k] = 1u;
}
