// A depth map rasterised from screen vertices: the GPU twin of raster::rasterize
// (lib/raster/rasterizer.cpp). One invocation per triangle walks its pixel box with the CPU's
// edge tests and interpolation, in the same operation order (`precise`), and keeps the largest
// value per pixel with an atomic max on order-preserving bits: the result does not depend on the
// order in which triangles run, so it equals the CPU's map. With TRIANGLE_IDS defined, a second
// pass over the finished map writes each pixel's triangle: of the triangles whose value there
// equals the map's, the lowest index, as the CPU's strict comparison in index order keeps.
layout(local_size_x = 64) in;

#include "common.glsl"

layout(std430, binding = 0) readonly buffer Screen { vec4 screen[]; };  // x, y, value, valid (1 or 0)
layout(std430, binding = 1) readonly buffer Triangles { uint triangles[]; };  // 3 vertex indices each
layout(std430, binding = 2) buffer Depth { uint depth[]; };  // ordered bits of the value; 0: empty
#ifdef TRIANGLE_IDS
layout(std430, binding = 3) buffer Ids { uint ids[]; };  // per pixel; 0xFFFFFFFF: none
#endif

uniform uint uTriangles;
uniform int uWidth;
uniform int uHeight;
uniform float uSlack;  // raster::RasterOptions::edgeSlack

// Float bits reordered so that unsigned comparison follows the float order; every value maps
// above 0, which marks an empty pixel.
uint orderedBits(float f) {
    const uint b = floatBitsToUint(f);
    return (b & 0x80000000u) != 0u ? ~b : (b | 0x80000000u);
}

void main() {
    const uint ti = dispatchIndex();
    if (ti >= uTriangles) return;
    const vec4 a = screen[triangles[3u * ti]];
    const vec4 b = screen[triangles[3u * ti + 1u]];
    const vec4 c = screen[triangles[3u * ti + 2u]];
    if (a.w == 0.0 || b.w == 0.0 || c.w == 0.0) return;
    const float box = uSlack > 1e-5 ? uSlack : 0.0;
    precise float minYf = min(min(a.y, b.y), c.y) - box;
    precise float maxYf = max(max(a.y, b.y), c.y) + box;
    const int y0 = max(int(ceil(minYf)), 0);
    const int y1 = min(int(floor(maxYf)), uHeight - 1);
    if (y0 > y1) return;
    precise float minXf = min(min(a.x, b.x), c.x) - box;
    precise float maxXf = max(max(a.x, b.x), c.x) + box;
    const int x0 = max(int(ceil(minXf)), 0);
    const int x1 = min(int(floor(maxXf)), uWidth - 1);
    if (x0 > x1) return;
    precise float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (area == 0.0 || isinf(area) || isnan(area)) return;
    precise float inv = 1.0 / area;
    precise float abx = b.x - a.x;
    precise float aby = b.y - a.y;
    precise float acx = c.x - a.x;
    precise float acy = c.y - a.y;
    precise float bcx = c.x - b.x;
    precise float bcy = c.y - b.y;
    precise float longest = sqrt(max(max(abx * abx + aby * aby, acx * acx + acy * acy), bcx * bcx + bcy * bcy));
    precise float eps = uSlack > 1e-5 ? -max(1e-5, uSlack * longest / abs(area)) : -1e-5;
    for (int y = y0; y <= y1; ++y) {
        precise float dy = float(y) - a.y;
        for (int x = x0; x <= x1; ++x) {
            precise float dx = float(x) - a.x;
            precise float e1 = (dx * acy - dy * acx) * inv;
            precise float e2 = (abx * dy - aby * dx) * inv;
            precise float e0 = 1.0 - e1 - e2;
            if (e0 < eps || e1 < eps || e2 < eps) continue;
            precise float w = e0 * a.z + e1 * b.z + e2 * c.z;
            const uint index = uint(y) * uint(uWidth) + uint(x);
#ifdef TRIANGLE_IDS
            if (depth[index] == orderedBits(w)) atomicMin(ids[index], ti);
#else
            atomicMax(depth[index], orderedBits(w));
#endif
        }
    }
}
