// The normal equations of a basis model for a chunk of vertices from every photo's samples: the
// GPU twin of samples::NormalEquations::rebuild (lib/samples/normal_equations.cpp). One
// invocation per vertex walks the photos in the CPU's order (samples::accumulationOrder), reads
// each kept sample's basis input as samples::basisInput does, evaluates the basis with the
// renderers' functions (reflectance.glsl) and adds φφᵀ (upper triangle, row by row) and φ y_c
// in double precision, the layout of NormalEquations::row.
// With uAdd the rows hold the sums so far and one photo's samples are added to them with uSign
// (the twin of NormalEquations::add and subtract).
layout(local_size_x = 64) in;

#include "common.glsl"

struct Photo {
    vec4 light;      // xyz: world light direction; w: the photo's range exponent
    uvec4 offsets;   // x: first bit word (pairs of uints), y: first rank, z: first 16-bit rgb value, w: centre group
};

layout(std430, binding = 0) readonly buffer Vertices { vec4 vertices[]; };  // position, normal, frame normal
layout(std430, binding = 1) readonly buffer Photos { Photo photos[]; };
layout(std430, binding = 2) readonly buffer Bits { uint bits[]; };    // 64-bit words as (low, high)
layout(std430, binding = 3) readonly buffer Ranks { uint ranks[]; };  // kept samples before each word, from the chunk's first
layout(std430, binding = 4) readonly buffer Rgb { uint rgb[]; };      // 16-bit linear values, two per uint
layout(std430, binding = 5) readonly buffer Centers { vec4 centers[]; };
layout(std430, binding = 6) buffer Rows { double rows[]; };          // uStride per vertex
layout(std430, binding = 7) buffer Counts { uint counts[]; };
layout(std430, binding = 8) readonly buffer Learned { float learned[]; };  // the learned model's basis
layout(std430, binding = 9) readonly buffer SrgbTable { float srgbTable[]; };  // sRGB of every 16-bit value, per range exponent

uniform uint uCount;       // vertices in this chunk
uniform uint uPhotoCount;
uniform uint uStride;      // doubles a row: K (K + 1) / 2 + 3 K
uniform int uModel;        // model::ReflectanceModel
uniform int uTerms;        // K
uniform int uSrgb;         // 1: the sRGB fit domain
uniform int uLearnedGrid;  // G of the learned basis
uniform int uAdd;          // 1: add to the rows there (one photo), 0: replace them
uniform double uSign;      // ±1 when adding

float dot3(vec3 a, vec3 b) {
    precise float r = (a.x * b.x + a.y * b.y) + a.z * b.z;
    return r;
}

#define RELUME_LEARNED_BASIS
int learnedGrid() { return uLearnedGrid; }
int learnedTerms() { return uTerms; }
#include "reflectance.glsl"

uint rgbValue(uint index) {
    const uint word = rgb[index >> 1];
    return (index & 1u) == 0u ? (word & 0xFFFFu) : (word >> 16);
}

void main() {
    const uint v = dispatchIndex();
    if (v >= uCount) return;
    const vec3 p = vertices[3u * v].xyz, n = vertices[3u * v + 1u].xyz;
    const mat3 frame = tangentFrame(vertices[3u * v + 2u].xyz);
    const uint base = v * uStride;
    if (uAdd == 0)
        for (uint i = 0u; i < uStride; ++i) rows[base + i] = 0.0lf;
    const int k = uTerms;
    const uint bOffset = base + uint(k * (k + 1) / 2);
    uint count = 0u;
    const uint word = v >> 6, bit = v & 63u;
    for (uint q = 0u; q < uPhotoCount; ++q) {
        const Photo ph = photos[q];
        const uint low = bits[2u * (ph.offsets.x + word)], high = bits[2u * (ph.offsets.x + word) + 1u];
        const bool kept = bit < 32u ? ((low >> bit) & 1u) != 0u : ((high >> (bit - 32u)) & 1u) != 0u;
        if (!kept) continue;
        const uint below = bit < 32u ? bitCount(low & ((1u << bit) - 1u))
                                     : bitCount(low) + bitCount(high & ((1u << (bit - 32u)) - 1u));
        const uint index = ranks[ph.offsets.y + word] + uint(below);
        // samples::basisInput: E from the vertex to the camera centre, the light in the frame,
        // x = 2 (N·L)(N·E) − L·E, N·L.
        const vec3 l = ph.light.xyz;
        precise vec3 d = centers[ph.offsets.w].xyz - p;
        const vec3 e = d / sqrt(dot3(d, d));
        const vec3 local = vec3(dot3(l, frame[0]), dot3(l, frame[1]), dot3(l, frame[2]));
        const float nl = dot3(n, l);
        const float x = 2.0 * nl * dot3(n, e) - dot3(l, e);
        float phi[kMaxBasis];
        evaluateBasis(uModel, local, x, nl, false, phi);
        double y[3];
        for (uint ch = 0u; ch < 3u; ++ch) {
            const uint value = rgbValue(ph.offsets.z + 3u * index + ch);
            // The photo's range exponent e = light.w (samples::PhotoSamples::rangeExponent): one
            // sRGB table per exponent, 65536 entries each.
            const uint e = uint(ph.light.w);
            y[ch] = uSrgb != 0 ? double(srgbTable[65536u * e + value]) : double(value) * (double(1u << e) / 65535.0lf);
        }
        // samples::addSampleToRow.
        uint g = base;
        for (int i = 0; i < k; ++i) {
            const double si = uSign * double(phi[i]);
            for (int j = i; j < k; ++j) rows[g++] += si * double(phi[j]);
        }
        for (uint ch = 0u; ch < 3u; ++ch) {
            const double sy = uSign * y[ch];
            for (int i = 0; i < k; ++i) rows[bOffset + ch * uint(k) + uint(i)] += sy * double(phi[i]);
        }
        ++count;
    }
    counts[v] = uAdd == 0 ? count : uSign > 0.0lf ? counts[v] + count : counts[v] - count;
}
