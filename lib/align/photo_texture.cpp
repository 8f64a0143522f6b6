#include "align/photo_texture.h"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "raster/surface_hit.h"
#include "raster/views.h"

namespace relume::align {

namespace {

// A surface point hidden by less than this share of its depth still counts as seen: the depth
// map and the point come from different rasterisations of the same triangles.
constexpr float kDepthTolerance = 0.01f;

float bilinear(const cv::Mat& image, float u, float v) {
    const int x0 = static_cast<int>(std::floor(u)), y0 = static_cast<int>(std::floor(v));
    const float fx = u - static_cast<float>(x0), fy = v - static_cast<float>(y0);
    const float* r0 = image.ptr<float>(y0);
    const float* r1 = image.ptr<float>(y0 + 1);
    return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
}

}  // namespace

cv::Mat undistortedPhoto(const cv::Mat& photo, const model::Camera& camera) {
    if (!camera.hasDistortion()) return photo;
    const cv::Matx33d K(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
    cv::Mat out;
    cv::undistort(photo, out, K, std::vector<double>(camera.dist.begin(), camera.dist.end()));
    return out;
}

void PhotoTexture::add(const model::Mesh& mesh, const model::Camera& camera, const cv::Mat& gray, int threads,
                       int maxSide) {
    const cv::Mat undistorted = undistortedPhoto(gray, camera);
    model::Camera pinhole = camera;
    pinhole.dist = {0, 0, 0, 0, 0};
    Photo p;
    // Halving down to about 128 px (the coarsest scale an alignment starts at is twice that); a
    // photo smaller than that keeps its one level.
    double side = std::min<double>(maxSide, std::max(camera.width, camera.height));
    do {
        const double s = side / std::max(camera.width, camera.height);
        Level level;
        level.camera = pinhole.resampled(std::max(2, static_cast<int>(std::lround(camera.width * s))),
                                         std::max(2, static_cast<int>(std::lround(camera.height * s))));
        cv::Mat resized = undistorted;
        if (level.camera.width != undistorted.cols)
            cv::resize(undistorted, resized, cv::Size(level.camera.width, level.camera.height), 0, 0, cv::INTER_AREA);
        resized.convertTo(level.gray, CV_32F, 1.0 / 255);
        level.depth = raster::rasterize(raster::projectPinhole(mesh, level.camera), mesh.triangles,
                                        level.camera.width, level.camera.height, {false, threads});
        p.levels.push_back(std::move(level));
        side /= 2;
    } while (side >= 128);
    m_photos.push_back(std::move(p));
}

const PhotoTexture::Level& PhotoTexture::Photo::sharpAs(double focal) const {
    std::size_t i = 0;
    while (i + 1 < levels.size() && levels[i + 1].camera.fx >= focal) ++i;
    return levels[i];
}

GeometricImage PhotoTexture::render(const model::Mesh& mesh, const model::Camera& camera, int threads,
                                    const raster::IdRaster& raster) const {
    model::Camera pinhole = camera;
    pinhole.dist = {0, 0, 0, 0, 0};
    const raster::SurfaceCaster caster(mesh, pinhole, threads, 1e-5f, raster);

    struct Projector {
        Eigen::Matrix3f R;
        Eigen::Vector3f t;
        float fx, fy, cx, cy;
        const Level* level;
        double facing;  // cosine between its axis and this camera's
    };
    std::vector<Projector> sources;
    const Eigen::Vector3d axis = camera.R.row(2).transpose();
    for (const Photo& p : m_photos) {
        const Level& l = p.sharpAs(camera.fx);
        const model::Camera& c = l.camera;
        sources.push_back({c.R.cast<float>(), c.t.cast<float>(), static_cast<float>(c.fx), static_cast<float>(c.fy),
                           static_cast<float>(c.cx), static_cast<float>(c.cy), &l, c.R.row(2).dot(axis)});
    }
    // The photo looking most like this camera first.
    std::sort(sources.begin(), sources.end(), [](const Projector& a, const Projector& b) { return a.facing > b.facing; });

    return shadePixels(camera.width, camera.height, threads, [&](int x, int y, float& value) {
        const auto hit = caster.hit(x, y);
        if (!hit) return false;
        for (const Projector& s : sources) {
            const Eigen::Vector3f q = s.R * hit->point + s.t;
            if (q.z() <= 0) continue;
            const float u = s.fx * q.x() / q.z() + s.cx, v = s.fy * q.y() / q.z() + s.cy;
            const raster::DepthBuffer& depth = s.level->depth;
            if (!(u >= 0 && v >= 0 && u < static_cast<float>(depth.width - 1) && v < static_cast<float>(depth.height - 1)))
                continue;
            const float nearest = depth.at(static_cast<int>(u + 0.5f), static_cast<int>(v + 0.5f));
            // Hidden from that photo, or beside its silhouette (the background is not the mesh).
            if (!std::isfinite(nearest) || q.z() * nearest > 1 + kDepthTolerance) continue;
            value = bilinear(s.level->gray, u, v);
            return true;
        }
        return false;
    });
}

double PhotoTexture::texturedShare(const model::Mesh& mesh, const model::Camera& camera, int threads) const {
    model::Camera pinhole = camera;
    pinhole.dist = {0, 0, 0, 0, 0};
    const raster::DepthBuffer seen =
        raster::rasterize(raster::projectPinhole(mesh, pinhole), mesh.triangles, camera.width, camera.height, {false, threads});
    const auto onMesh = std::count_if(seen.w.begin(), seen.w.end(), [](float w) { return std::isfinite(w); });
    if (onMesh == 0) return 0;
    return render(mesh, camera, threads).coverage * camera.width * camera.height / static_cast<double>(onMesh);
}

}  // namespace relume::align
