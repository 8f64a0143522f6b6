#include "align/geometric_render.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "base/parallel.h"
#include "raster/rasterizer.h"
#include "raster/views.h"

namespace relume::align {

const char* geometricKindName(GeometricKind k) {
    switch (k) {
        case GeometricKind::Normals: return "normals";
        case GeometricKind::Occlusion: return "occlusion";
        case GeometricKind::Combined: return "combined";
    }
    return "?";
}

std::optional<GeometricKind> parseGeometricKind(std::string_view s) {
    for (auto k : {GeometricKind::Normals, GeometricKind::Occlusion, GeometricKind::Combined})
        if (s == geometricKindName(k)) return k;
    return std::nullopt;
}

namespace {

// The scalar a vertex contributes, for the side of the surface that faces the camera.
struct VertexShade {
    Eigen::Vector3f normal;  // camera frame, towards the camera
    float occlusion = 1;
};

float normalLuminance(const Eigen::Vector3f& n) {
    // Normal-map colour with y up and z towards the camera (camera frame has y down, z forward).
    const float r = 0.5f * (n.x() + 1), g = 0.5f * (1 - n.y()), b = 0.5f * (1 - n.z());
    return 0.299f * r + 0.587f * g + 0.114f * b;
}

}  // namespace

GeometricImage renderGeometric(const model::Mesh& mesh, const VertexOcclusion& occlusion,
                               const model::Camera& camera, GeometricKind kind, int threads,
                               const raster::IdRaster& raster) {
    model::Camera pinhole = camera;
    pinhole.dist = {0, 0, 0, 0, 0};
    const auto screen = raster::projectPinhole(mesh, pinhole);
    const raster::DepthBuffer depth = raster.ids(mesh, screen, camera.width, camera.height, threads);

    const Eigen::Matrix3f R = camera.R.cast<float>();
    const Eigen::Vector3f t = camera.t.cast<float>();
    std::vector<VertexShade> shade(mesh.positions.size());
    parallelRanges(shade.size(), threads, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
            const Eigen::Vector3f q = R * mesh.positions[i] + t;
            Eigen::Vector3f n = R * mesh.normals[i];
            const bool front = n.dot(q) <= 0;  // q points from the camera to the vertex
            if (!front) n = -n;
            shade[i] = {n, front ? occlusion.front[i] : occlusion.back[i]};
        }
    });

    return shadePixels(camera.width, camera.height, threads, [&](int x, int y, float& value) {
        const std::uint32_t tri = depth.triangle[static_cast<std::size_t>(y) * camera.width + x];
        if (tri == raster::kNoTriangle) return false;
        const auto& f = mesh.triangles[tri];
        const raster::ScreenVertex &a = screen[f[0]], &b = screen[f[1]], &c = screen[f[2]];
        // Screen-space barycentrics, then perspective-correct weights (w = 1/z).
        const float px = static_cast<float>(x), py = static_cast<float>(y);
        const float area = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
        if (area == 0) return false;
        const float la = ((b.x - px) * (c.y - py) - (c.x - px) * (b.y - py)) / area;
        const float lb = ((c.x - px) * (a.y - py) - (a.x - px) * (c.y - py)) / area;
        const float lc = 1 - la - lb;
        float wa = la * a.w, wb = lb * b.w, wc = lc * c.w;
        const float sum = wa + wb + wc;
        if (!(sum > 0)) return false;
        wa /= sum, wb /= sum, wc /= sum;
        const VertexShade &sa = shade[f[0]], &sb = shade[f[1]], &sc = shade[f[2]];
        float v = 1;
        if (kind != GeometricKind::Occlusion) {
            const Eigen::Vector3f n = wa * sa.normal + wb * sb.normal + wc * sc.normal;
            v = n.squaredNorm() > 1e-12f ? normalLuminance(n.normalized()) : 0.5f;
        }
        if (kind != GeometricKind::Normals) v *= wa * sa.occlusion + wb * sb.occlusion + wc * sc.occlusion;
        value = std::clamp(v, 0.0f, 1.0f);
        return true;
    });
}

GeometricImage averagedDown(const GeometricImage& big, int width, int height) {
    cv::Mat coverage, value;
    big.covered.convertTo(coverage, CV_32F);
    cv::resize(big.value, value, cv::Size(width, height), 0, 0, cv::INTER_AREA);  // uncovered pixels are 0
    cv::resize(coverage, coverage, cv::Size(width, height), 0, 0, cv::INTER_AREA);
    GeometricImage out;
    out.value = cv::Mat(height, width, CV_32F, cv::Scalar(0));
    out.covered = cv::Mat(height, width, CV_8U, cv::Scalar(0));
    std::size_t total = 0;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const float c = coverage.at<float>(y, x);
            if (c < 0.5f) continue;
            out.value.at<float>(y, x) = value.at<float>(y, x) / c;  // mean over the covered part
            out.covered.at<std::uint8_t>(y, x) = 1;
            ++total;
        }
    out.coverage = static_cast<double>(total) / (static_cast<double>(width) * height);
    return out;
}

GeometricImage renderGeometricSupersampled(const model::Mesh& mesh, const VertexOcclusion& occlusion,
                                           const model::Camera& camera, GeometricKind kind, int factor,
                                           int threads, const raster::IdRaster& raster) {
    if (factor <= 1) return renderGeometric(mesh, occlusion, camera, kind, threads, raster);
    const model::Camera fine = camera.resampled(camera.width * factor, camera.height * factor);
    return averagedDown(renderGeometric(mesh, occlusion, fine, kind, threads, raster), camera.width, camera.height);
}

}  // namespace relume::align
