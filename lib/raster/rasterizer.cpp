#include "raster/rasterizer.h"

#include <algorithm>
#include <cmath>

#include "base/parallel.h"

namespace relume::raster {

namespace {

void rasterizeBand(const std::vector<ScreenVertex>& v, const std::vector<model::Triangle>& tris,
                   int width, int yBegin, int yEnd, DepthBuffer& out, bool keepIds, float slack) {
    for (std::size_t ti = 0; ti < tris.size(); ++ti) {
        const auto& t = tris[ti];
        const ScreenVertex& a = v[t[0]];
        const ScreenVertex& b = v[t[1]];
        const ScreenVertex& c = v[t[2]];
        if (!(a.valid && b.valid && c.valid)) continue;
        // The box is widened by the slack in pixels, like the edge tests below (RasterOptions::edgeSlack).
        const float box = slack > 1e-5f ? slack : 0.0f;
        const float minYf = std::min({a.y, b.y, c.y}) - box, maxYf = std::max({a.y, b.y, c.y}) + box;
        int y0 = static_cast<int>(std::ceil(minYf)), y1 = static_cast<int>(std::floor(maxYf));
        y0 = std::max(y0, yBegin);
        y1 = std::min(y1, yEnd - 1);
        if (y0 > y1) continue;
        const float minXf = std::min({a.x, b.x, c.x}) - box, maxXf = std::max({a.x, b.x, c.x}) + box;
        int x0 = std::max(static_cast<int>(std::ceil(minXf)), 0);
        int x1 = std::min(static_cast<int>(std::floor(maxXf)), width - 1);
        if (x0 > x1) continue;
        const float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
        if (area == 0.0f || !std::isfinite(area)) continue;
        const float inv = 1.0f / area;
        // Barycentrics relative to vertex a, so that pixel coordinates in the thousands do not
        // cancel away the precision: a pixel centre exactly on a shared vertex or edge (regular
        // grids, relief meshes) must land inside at least one triangle, not fall into a hole.
        const float abx = b.x - a.x, aby = b.y - a.y, acx = c.x - a.x, acy = c.y - a.y;
        // The slack in pixels as a barycentric weight: about slack / (the triangle's smallest
        // altitude), at least the 1e-5 that rounding needs.
        float eps = -1e-5f;
        if (slack > 1e-5f) {
            const float longest = std::sqrt(std::max({abx * abx + aby * aby, acx * acx + acy * acy,
                                                      (c.x - b.x) * (c.x - b.x) + (c.y - b.y) * (c.y - b.y)}));
            eps = -std::max(1e-5f, slack * longest / std::abs(area));
        }
        for (int y = y0; y <= y1; ++y) {
            const float dy = static_cast<float>(y) - a.y;
            float* row = &out.w[static_cast<std::size_t>(y) * width];
            std::uint32_t* ids = keepIds ? &out.triangle[static_cast<std::size_t>(y) * width] : nullptr;
            for (int x = x0; x <= x1; ++x) {
                const float dx = static_cast<float>(x) - a.x;
                const float e1 = (dx * acy - dy * acx) * inv;  // weight of b
                const float e2 = (abx * dy - aby * dx) * inv;  // weight of c
                const float e0 = 1.0f - e1 - e2;
                if (e0 < eps || e1 < eps || e2 < eps) continue;
                const float w = e0 * a.w + e1 * b.w + e2 * c.w;
                if (w > row[x]) {
                    row[x] = w;
                    if (ids) ids[x] = static_cast<std::uint32_t>(ti);
                }
            }
        }
    }
}

}  // namespace

DepthBuffer rasterize(const std::vector<ScreenVertex>& vertices,
                      const std::vector<model::Triangle>& triangles, int width, int height,
                      const RasterOptions& options) {
    DepthBuffer out;
    out.width = width;
    out.height = height;
    const std::size_t n = static_cast<std::size_t>(width) * height;
    out.w.assign(n, -std::numeric_limits<float>::infinity());
    if (options.keepTriangleIds) out.triangle.assign(n, kNoTriangle);
    // Horizontal bands, one per thread: every thread walks all triangles but writes only its rows.
    const int bands = std::max(1, std::min(options.threads, height));
    const int bandHeight = (height + bands - 1) / bands;
    parallelTasks(bands, bands, [&](int band) {
        const int y0 = band * bandHeight;
        rasterizeBand(vertices, triangles, width, y0, std::min(height, y0 + bandHeight), out,
                      options.keepTriangleIds, options.edgeSlack);
    });
    return out;
}

}  // namespace relume::raster
