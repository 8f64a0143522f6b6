#include "synth/photo_renderer.h"

#include <cmath>
#include <numbers>

#include "base/parallel.h"
#include "raster/surface_hit.h"
#include "raster/views.h"

namespace relume::synth {

namespace {

// Distance along the unit ray to the sphere's front surface, or nullopt.
std::optional<double> intersectSphere(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                      const Sphere& s) {
    const Eigen::Vector3d oc = origin - s.center;
    const double b = oc.dot(dir), c = oc.squaredNorm() - s.radius * s.radius;
    const double disc = b * b - c;
    if (disc < 0) return std::nullopt;
    const double t = -b - std::sqrt(disc);
    return t > 0 ? std::optional<double>(t) : std::nullopt;
}

Eigen::Vector3d pixelRay(const model::Camera& cam, double u, double v) {
    return (cam.R.transpose() * Eigen::Vector3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0)).normalized();
}

}  // namespace

cv::Mat renderSyntheticPhoto(const model::Mesh& mesh, const Material& material,
                             const model::Camera& camera, const Eigen::Vector3d& light,
                             const SyntheticPhotoOptions& options, const Job& job) {
    const int threads = job.threads();
    const Eigen::Vector3f l = light.cast<float>().normalized();
    const raster::SurfaceCaster caster(mesh, camera, threads);
    std::optional<raster::ShadowMap> shadow;
    if (material.castsShadows()) shadow.emplace(mesh, l, options.shadowMapSize, threads);
    const Eigen::Vector3d center = camera.center();
    const double cosHighlight = std::cos(options.lightAngularRadiusDeg * std::numbers::pi / 180.0);
    cv::Mat out(camera.height, camera.width, CV_32FC3, cv::Scalar(0, 0, 0));

    parallelRanges(static_cast<std::size_t>(camera.height), threads, [&](std::size_t y0, std::size_t y1) {
        for (int y = static_cast<int>(y0); y < static_cast<int>(y1); ++y) {
            auto* row = out.ptr<cv::Vec3f>(y);
            for (int x = 0; x < camera.width; ++x) {
                const auto hit = caster.hit(x, y);
                double meshDistance = hit ? (hit->point.cast<double>() - center).norm() : 1e300;
                if (options.sphere) {
                    // The synthetic sphere ignores distortion: it sits away from the image edges.
                    const Eigen::Vector3d dir = pixelRay(camera, x, y);
                    const auto t = intersectSphere(center, dir, *options.sphere);
                    if (t && *t < meshDistance) {
                        const Eigen::Vector3d p = center + *t * dir;
                        const Eigen::Vector3d n = (p - options.sphere->center).normalized();
                        const Eigen::Vector3d r = dir - 2 * dir.dot(n) * n;
                        const double c = r.dot(light.normalized());
                        // A soft-edged disc: full radiance inside, a one-pixel-ish falloff.
                        const double edge = std::clamp((c - cosHighlight) / (1 - cosHighlight) * 4.0 + 0.5, 0.0, 1.0);
                        const double env = options.environment * (0.6 + 0.4 * r.y());
                        const float value = static_cast<float>(env + edge * options.highlightRadiance);
                        row[x] = cv::Vec3f(value, value, value);
                        continue;
                    }
                }
                if (options.analyticObject) {
                    const Eigen::Vector3d dir = pixelRay(camera, x, y);
                    const auto t = intersectSphere(center, dir, *options.analyticObject);
                    if (!t) continue;
                    const Eigen::Vector3f p = (center + *t * dir).cast<float>();
                    const Eigen::Vector3f n = (p - options.analyticObject->center.cast<float>()).normalized();
                    const Eigen::Vector3f e = (center.cast<float>() - p).normalized();
                    Eigen::Vector3f c = material.shade({p, n, l, e, nullptr, Eigen::Vector3f::Zero()});
                    c.array() += static_cast<float>(options.ambient);
                    row[x] = cv::Vec3f(c.x(), c.y(), c.z());
                    continue;
                }
                if (!hit) continue;
                const auto& tri = mesh.triangles[hit->triangle];
                Eigen::Vector3f n = hit->bary[0] * mesh.normals[tri[0]] + hit->bary[1] * mesh.normals[tri[1]] +
                                    hit->bary[2] * mesh.normals[tri[2]];
                n.normalize();
                const Eigen::Vector3f e = (center.cast<float>() - hit->point).normalized();
                Eigen::Vector3f c = Eigen::Vector3f::Zero();
                if (!shadow || shadow->unoccluded(hit->point, n))
                    c = material.shade({hit->point, n, l, e, &tri, hit->bary});
                c.array() += static_cast<float>(options.ambient);
                row[x] = cv::Vec3f(c.x(), c.y(), c.z());
            }
        }
    });
    return out;
}

Sphere placeSphereInCorner(const model::Mesh& mesh, const model::Camera& camera,
                                 double radiusFraction) {
    const auto b = model::bounds(mesh);
    const double depth = camera.toCamera(b.center().cast<double>()).z();
    const double rPix = radiusFraction * camera.height;
    const double u = camera.width - 2.0 * rPix, v = camera.height - 2.0 * rPix;
    const Eigen::Vector3d camPoint((u - camera.cx) / camera.fx * depth, (v - camera.cy) / camera.fy * depth, depth);
    return Sphere{camera.R.transpose() * (camPoint - camera.t), rPix / camera.fy * depth};
}

}  // namespace relume::synth
