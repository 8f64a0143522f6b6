#include "raster/surface_hit.h"

#include <cmath>
#include <opencv2/calib3d.hpp>

#include "raster/views.h"

namespace relume::raster {

std::vector<Eigen::Vector2f> undistortedPixels(const model::Camera& camera) {
    std::vector<Eigen::Vector2f> out;
    if (!camera.hasDistortion()) return out;
    std::vector<cv::Point2f> pixels;
    pixels.reserve(static_cast<std::size_t>(camera.width) * camera.height);
    for (int y = 0; y < camera.height; ++y)
        for (int x = 0; x < camera.width; ++x) pixels.emplace_back(static_cast<float>(x), static_cast<float>(y));
    const cv::Matx33d K(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
    std::vector<cv::Point2f> undistorted;
    cv::undistortPoints(pixels, undistorted, K, std::vector<double>(camera.dist.begin(), camera.dist.end()), cv::noArray(), K);
    out.reserve(undistorted.size());
    for (const auto& p : undistorted) out.emplace_back(p.x, p.y);
    return out;
}

SurfaceCaster::SurfaceCaster(const model::Mesh& mesh, const model::Camera& camera, int threads, float edgeSlack,
                             const IdRaster& raster)
    : m_mesh(mesh), m_camera(camera) {
    m_Rt = camera.R.transpose().cast<float>();
    m_center = camera.center().cast<float>();
    model::Camera pinhole = camera;
    pinhole.dist = {0, 0, 0, 0, 0};
    m_ids = raster.ids(mesh, projectPinhole(mesh, pinhole), camera.width, camera.height, threads, edgeSlack);
    m_undistorted = undistortedPixels(camera);
}

std::optional<SurfaceHit> SurfaceCaster::hit(int x, int y) const {
    float u = static_cast<float>(x), v = static_cast<float>(y);
    if (!m_undistorted.empty()) {
        const auto& p = m_undistorted[static_cast<std::size_t>(y) * m_camera.width + x];
        u = p.x();
        v = p.y();
    }
    const int ix = static_cast<int>(std::lround(u)), iy = static_cast<int>(std::lround(v));
    if (ix < 0 || iy < 0 || ix >= m_ids.width || iy >= m_ids.height) return std::nullopt;
    const std::uint32_t tri = m_ids.triangle[static_cast<std::size_t>(iy) * m_ids.width + ix];
    if (tri == kNoTriangle) return std::nullopt;
    const auto& t = m_mesh.triangles[tri];
    const Eigen::Vector3f& a = m_mesh.positions[t[0]];
    const Eigen::Vector3f ab = m_mesh.positions[t[1]] - a, ac = m_mesh.positions[t[2]] - a;
    const Eigen::Vector3f dirCam((u - static_cast<float>(m_camera.cx)) / static_cast<float>(m_camera.fx),
                                 (v - static_cast<float>(m_camera.cy)) / static_cast<float>(m_camera.fy), 1.0f);
    const Eigen::Vector3f dir = m_Rt * dirCam;
    // Möller–Trumbore without the inside test: the raster already chose the triangle.
    const Eigen::Vector3f pvec = dir.cross(ac);
    const float det = ab.dot(pvec);
    if (std::abs(det) < 1e-20f) return std::nullopt;
    const Eigen::Vector3f tvec = m_center - a;
    float b1 = tvec.dot(pvec) / det;
    const Eigen::Vector3f qvec = tvec.cross(ab);
    float b2 = dir.dot(qvec) / det;
    float b0 = 1.0f - b1 - b2;
    b0 = std::max(b0, 0.0f);
    b1 = std::max(b1, 0.0f);
    b2 = std::max(b2, 0.0f);
    const float sum = b0 + b1 + b2;
    if (!(sum > 0)) return std::nullopt;
    const Eigen::Vector3f bary(b0 / sum, b1 / sum, b2 / sum);
    const Eigen::Vector3f point = bary[0] * a + bary[1] * m_mesh.positions[t[1]] + bary[2] * m_mesh.positions[t[2]];
    return SurfaceHit{tri, bary, point};
}

}  // namespace relume::raster
