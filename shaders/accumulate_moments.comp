// The moments of a chunk of vertices from every photo's samples: the GPU twin of
// samples::Moments::rebuild (lib/samples/moments.cpp). One invocation per vertex walks the photos
// in the CPU's order (samples::accumulationOrder) and adds in double precision, with `precise`
// arithmetic in the CPU's operation order, so that the sums agree to rounding.
// With uAdd the chunk's moments hold the sums so far and one photo's samples are added to them
// with uSign (the twin of Moments::add and subtract): its contribution summed from zero, then
// added, as the CPU does.
layout(local_size_x = 64) in;

#include "common.glsl"

struct Photo {
    vec4 light;      // xyz: world light direction; w: the photo's range exponent
    uvec4 offsets;   // x: first bit word (pairs of uints), y: first rank, z: first 16-bit rgb value, w: centre group
};

layout(std430, binding = 0) readonly buffer Positions { float positions[]; };  // xyz per vertex of the chunk
layout(std430, binding = 1) readonly buffer Normals { float normals[]; };
layout(std430, binding = 2) readonly buffer Photos { Photo photos[]; };
layout(std430, binding = 3) readonly buffer Bits { uint bits[]; };    // 64-bit words as (low, high)
layout(std430, binding = 4) readonly buffer Ranks { uint ranks[]; };  // kept samples before each word, from the chunk's first
layout(std430, binding = 5) readonly buffer Rgb { uint rgb[]; };      // 16-bit linear values, two per uint
layout(std430, binding = 6) readonly buffer Centers { vec4 centers[]; };
layout(std430, binding = 7) buffer Moments { double moments[]; };  // 19 per vertex
layout(std430, binding = 8) buffer Counts { uint counts[]; };

uniform uint uCount;       // vertices in this chunk
uniform uint uPhotoCount;
uniform int uCosine;       // 1: the cos-cubic model's weight N·L
uniform int uAdd;          // 1: add to the moments there (one photo), 0: replace them
uniform double uSign;      // ±1 when adding

// samples/moments.cpp's dot3: (a0 b0 + a1 b1) + a2 b2.
float dot3(vec3 a, vec3 b) {
    precise float r = (a.x * b.x + a.y * b.y) + a.z * b.z;
    return r;
}

uint rgbValue(uint index) {
    const uint word = rgb[index >> 1];
    return (index & 1u) == 0u ? (word & 0xFFFFu) : (word >> 16);
}

void main() {
    const uint v = dispatchIndex();
    if (v >= uCount) return;
    const vec3 p = vec3(positions[3u * v], positions[3u * v + 1u], positions[3u * v + 2u]);
    const vec3 n = vec3(normals[3u * v], normals[3u * v + 1u], normals[3u * v + 2u]);
    precise double s[7] = double[7](0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    precise double t[12] = double[12](0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    uint count = 0u;
    const uint word = v >> 6, bit = v & 63u;
    for (uint k = 0u; k < uPhotoCount; ++k) {
        const Photo ph = photos[k];
        const uint low = bits[2u * (ph.offsets.x + word)], high = bits[2u * (ph.offsets.x + word) + 1u];
        const bool kept = bit < 32u ? ((low >> bit) & 1u) != 0u : ((high >> (bit - 32u)) & 1u) != 0u;
        if (!kept) continue;
        const uint below = bit < 32u ? bitCount(low & ((1u << bit) - 1u))
                                     : bitCount(low) + bitCount(high & ((1u << (bit - 32u)) - 1u));
        const uint index = ranks[ph.offsets.y + word] + uint(below);
        // V = 2 (N·E) N − E, x = L·V (samples::reflectedEye, in float as on the CPU).
        precise vec3 d = centers[ph.offsets.w].xyz - p;
        precise float len = sqrt(dot3(d, d));
        precise vec3 e = vec3(d.x / len, d.y / len, d.z / len);
        precise float twice = 2.0 * dot3(n, e);
        precise vec3 reflected = vec3(twice * n.x - e.x, twice * n.y - e.y, twice * n.z - e.z);
        const float x = dot3(ph.light.xyz, reflected);
        const float nl = dot3(n, ph.light.xyz);
        const double w = uCosine != 0 ? double(max(nl, 0.0)) : 1.0;
        precise double x1 = double(x);
        precise double x2 = x1 * x1;
        precise double x3 = x2 * x1;
        precise double x4 = x2 * x2;
        precise double w2 = w * w;
        s[0] += w2;
        s[1] += w2 * x1;
        s[2] += w2 * x2;
        s[3] += w2 * x3;
        s[4] += w2 * x4;
        s[5] += w2 * (x1 * x4);
        s[6] += w2 * (x2 * x4);
        // The photo's range scale 2^e (light.w = e): samples::PhotoSamples::rangeScale. Double
        // literals: 1.0 / 65535.0 would be a float.
        precise double ws = w * (double(1u << uint(ph.light.w)) / 65535.0lf);
        for (uint ch = 0u; ch < 3u; ++ch) {
            precise double y = ws * double(rgbValue(ph.offsets.z + 3u * index + ch));
            t[4u * ch] += y;
            t[4u * ch + 1u] += y * x1;
            t[4u * ch + 2u] += y * x2;
            t[4u * ch + 3u] += y * x3;
        }
        ++count;
    }
    if (uAdd != 0) {
        // ±(0 + c) is exactly the CPU's sign·c, so the sums agree as a rebuild's do.
        for (uint k = 0u; k < 7u; ++k) moments[19u * v + k] += uSign * s[k];
        for (uint k = 0u; k < 12u; ++k) moments[19u * v + 7u + k] += uSign * t[k];
        counts[v] = uSign > 0.0lf ? counts[v] + count : counts[v] - count;
        return;
    }
    for (uint k = 0u; k < 7u; ++k) moments[19u * v + k] = s[k];
    for (uint k = 0u; k < 12u; ++k) moments[19u * v + 7u + k] = t[k];
    counts[v] = count;
}
