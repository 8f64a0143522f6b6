#pragma once
// Renders of the mesh's geometry alone, to compare with a photo by mutual information
// (Corsini et al. 2009): the normal map, the ambient-occlusion-like shading, and their product.
// Values are scalars in [0, 1]; pixels the mesh does not cover are marked in `covered`.
//   normals:   the camera-frame normal encoded as a normal-map colour (x right, y up, z towards
//              the camera, each mapped from [−1, 1] to [0, 1]) and reduced to its luminance;
//   occlusion: the vertex occlusion of the side facing the camera;
//   combined:  normals × occlusion.
// The camera is used as a pinhole (photos are undistorted before they are compared).
#include <opencv2/core.hpp>
#include <optional>
#include <string_view>

#include "align/occlusion.h"
#include "base/parallel.h"
#include "raster/id_raster.h"
#include "model/camera.h"
#include "model/mesh.h"

namespace relume::align {

enum class GeometricKind { Normals, Occlusion, Combined };
const char* geometricKindName(GeometricKind k);  // "normals" | "occlusion" | "combined"
std::optional<GeometricKind> parseGeometricKind(std::string_view s);

struct GeometricImage {
    cv::Mat value;    // CV_32F, [0, 1]
    cv::Mat covered;  // CV_8U, 1 where the mesh covers the pixel
    double coverage = 0;  // share of covered pixels
};

// raster: where the mesh is rasterised (the CPU by default; the GPU's ids are the same).
GeometricImage renderGeometric(const model::Mesh& mesh, const VertexOcclusion& occlusion,
                               const model::Camera& camera, GeometricKind kind, int threads,
                               const raster::IdRaster& raster = raster::IdRaster());
// The same, rendered at `factor` × the resolution and averaged down (anti-aliased): at coarse
// scales a dense mesh's triangles are smaller than a pixel, and point samples would make the
// comparison noisy. A pixel counts as covered when most of it is.
GeometricImage renderGeometricSupersampled(const model::Mesh& mesh, const VertexOcclusion& occlusion,
                                           const model::Camera& camera, GeometricKind kind, int factor,
                                           int threads, const raster::IdRaster& raster = raster::IdRaster());
// A render filled pixel by pixel, rows in parallel: shade(x, y, value) returns whether the mesh
// covers pixel (x, y), and then sets its value.
template <class Shade>
GeometricImage shadePixels(int width, int height, int threads, const Shade& shade) {
    GeometricImage out;
    out.value = cv::Mat(height, width, CV_32F, cv::Scalar(0));
    out.covered = cv::Mat(height, width, CV_8U, cv::Scalar(0));
    parallelRanges(static_cast<std::size_t>(height), threads, [&](std::size_t begin, std::size_t end) {
        for (int y = static_cast<int>(begin); y < static_cast<int>(end); ++y) {
            float* value = out.value.ptr<float>(y);
            std::uint8_t* covered = out.covered.ptr<std::uint8_t>(y);
            for (int x = 0; x < width; ++x) covered[x] = shade(x, y, value[x]) ? 1 : 0;
        }
    });
    out.coverage = static_cast<double>(cv::countNonZero(out.covered)) / (static_cast<double>(width) * height);
    return out;
}

// A render made at a multiple of width × height, averaged down to it: a pixel is covered when
// most of it is, and its value is the mean over its covered part.
GeometricImage averagedDown(const GeometricImage& big, int width, int height);

}  // namespace relume::align
