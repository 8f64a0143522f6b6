#pragma once
// Which surface point each pixel of a camera sees: the first triangle along the pixel's ray, with
// its barycentric coordinates. The triangle comes from a triangle-id buffer rasterised in the
// undistorted pinhole image; the point is the exact intersection of the pixel's ray (through the
// lens distortion, undistorted by OpenCV) with that triangle's plane, so interpolation is
// perspective-correct. The CPU twin of a GPU G-buffer pass.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "model/camera.h"
#include "model/mesh.h"
#include "raster/id_raster.h"
#include "raster/rasterizer.h"

namespace relume::raster {

struct SurfaceHit {
    std::uint32_t triangle;
    Eigen::Vector3f bary;   // weights of the triangle's vertices, ≥ 0, summing to 1
    Eigen::Vector3f point;  // world
};

// Where each pixel of the camera's (distorted) image lies in its undistorted pinhole image, row
// by row; empty when the camera has no distortion.
std::vector<Eigen::Vector2f> undistortedPixels(const model::Camera& camera);

class SurfaceCaster {
public:
    // edgeSlack: RasterOptions::edgeSlack (renders of fitted models take kSamplingSlack);
    // raster: where the triangle ids are rasterised (the CPU by default).
    SurfaceCaster(const model::Mesh& mesh, const model::Camera& camera, int threads, float edgeSlack = 1e-5f,
                  const IdRaster& raster = IdRaster());

    // Pixel (x, y) of the camera's (distorted) image.
    std::optional<SurfaceHit> hit(int x, int y) const;
    const model::Camera& camera() const { return m_camera; }

private:
    const model::Mesh& m_mesh;
    model::Camera m_camera;
    Eigen::Matrix3f m_Rt;  // camera → world rotation
    Eigen::Vector3f m_center;
    DepthBuffer m_ids;
    std::vector<Eigen::Vector2f> m_undistorted;  // per pixel, only when the lens distorts
};

}  // namespace relume::raster
