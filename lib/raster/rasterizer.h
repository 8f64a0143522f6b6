#pragma once
// A CPU triangle rasterizer: the reference (CPU twin) for the GPU's depth maps, shadow maps and
// renders. Pixel (0,0) is the centre of the top-left pixel. Each vertex carries a value `w` that
// is interpolated linearly in screen space; the largest `w` wins (for a perspective camera w = 1/z,
// for an orthographic light view w = height towards the light), so "larger is nearer".
#include <cstdint>
#include <limits>
#include <vector>

#include "model/mesh.h"

namespace relume::raster {

struct ScreenVertex {
    float x = 0, y = 0;  // pixels
    float w = 0;         // interpolated, larger = nearer
    bool valid = false;  // false: behind the camera; triangles using it are skipped
};

constexpr std::uint32_t kNoTriangle = std::numeric_limits<std::uint32_t>::max();

struct DepthBuffer {
    int width = 0, height = 0;
    std::vector<float> w;                  // -inf where no triangle covers the pixel
    std::vector<std::uint32_t> triangle;   // kNoTriangle where empty; filled only on request

    float at(int x, int y) const { return w[static_cast<std::size_t>(y) * width + x]; }
};

struct RasterOptions {
    bool keepTriangleIds = false;
    int threads = 1;
    // How far outside a triangle, in pixels, a pixel centre still counts as covered. Views of the mesh used for sampling and rendering take
    // kSamplingSlack, so that a pixel centre on a border vertex (an RTI relief's first row) is
    // not lost to rounding in the vertex's projection.
    float edgeSlack = 1e-5f;
};
constexpr float kSamplingSlack = 1e-3f;

DepthBuffer rasterize(const std::vector<ScreenVertex>& vertices,
                      const std::vector<model::Triangle>& triangles, int width, int height,
                      const RasterOptions& options = {});

}  // namespace relume::raster
