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

// True when some part of the pixel may see the sphere (its centre ray passes within the sphere's
// radius plus a pixel and a half).
bool nearSphere(const model::Camera& camera, const Sphere& sphere, int x, int y) {
    const Eigen::Vector3d dir = pixelRay(camera, x, y);
    const Eigen::Vector3d oc = sphere.center - camera.center();
    const double along = oc.dot(dir);
    if (along <= 0) return false;
    const double footprint = along / camera.fx;
    return (oc - along * dir).norm() <= sphere.radius + 1.5 * footprint;
}

// A mirror ball reflecting a small disc light (full radiance inside, a soft edge) in a dim room,
// averaged over sub-pixel rays so that its rim and highlight are anti-aliased as in a real photo.
cv::Vec3f sphereRadiance(const model::Camera& camera, const Sphere& sphere, const Eigen::Vector3d& light, int x,
                         int y, const SyntheticPhotoOptions& o, double cosHighlight, const cv::Vec3f& behind) {
    const int n = std::max(1, o.sphereSamples);
    const Eigen::Vector3d center = camera.center();
    double sum = 0;
    int onSphere = 0;
    for (int sy = 0; sy < n; ++sy)
        for (int sx = 0; sx < n; ++sx) {
            const double u = x - 0.5 + (sx + 0.5) / n, v = y - 0.5 + (sy + 0.5) / n;
            const Eigen::Vector3d dir = pixelRay(camera, u, v);
            const auto t = intersectSphere(center, dir, sphere);
            if (!t) continue;
            ++onSphere;
            const Eigen::Vector3d p = center + *t * dir;
            const Eigen::Vector3d nrm = (p - sphere.center).normalized();
            const Eigen::Vector3d r = dir - 2 * dir.dot(nrm) * nrm;
            const double c = r.dot(light);
            const double edge = std::clamp((c - cosHighlight) / (1 - cosHighlight) * 4.0 + 0.5, 0.0, 1.0);
            sum += o.environment * (0.6 + 0.4 * r.y()) + edge * o.highlightRadiance;
        }
    const float coverage = static_cast<float>(onSphere) / (n * n);
    const float value = onSphere ? static_cast<float>(sum / onSphere) : 0.0f;
    return behind * (1.0f - coverage) + cv::Vec3f(value, value, value) * coverage;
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

    // The object's radiance at a pixel: the analytic sphere standing in for the mesh, or the mesh.
    auto objectRadiance = [&](int x, int y) -> cv::Vec3f {
        if (options.analyticObject) {
            const Eigen::Vector3d dir = pixelRay(camera, x, y);
            const auto t = intersectSphere(center, dir, *options.analyticObject);
            if (!t) return {0, 0, 0};
            const Eigen::Vector3f p = (center + *t * dir).cast<float>();
            const Eigen::Vector3f n = (p - options.analyticObject->center.cast<float>()).normalized();
            const Eigen::Vector3f e = (center.cast<float>() - p).normalized();
            Eigen::Vector3f c = material.shade({p, n, l, e, nullptr, Eigen::Vector3f::Zero()});
            c.array() += static_cast<float>(options.ambient);
            return {c.x(), c.y(), c.z()};
        }
        const auto hit = caster.hit(x, y);
        if (!hit) return {0, 0, 0};
        const auto& tri = mesh.triangles[hit->triangle];
        Eigen::Vector3f n = hit->bary[0] * mesh.normals[tri[0]] + hit->bary[1] * mesh.normals[tri[1]] +
                            hit->bary[2] * mesh.normals[tri[2]];
        n.normalize();
        const Eigen::Vector3f e = (center.cast<float>() - hit->point).normalized();
        Eigen::Vector3f c = Eigen::Vector3f::Zero();
        if (!shadow || shadow->unoccluded(hit->point, n)) c = material.shade({hit->point, n, l, e, &tri, hit->bary});
        c.array() += static_cast<float>(options.ambient);
        return {c.x(), c.y(), c.z()};
    };
    const cv::Rect region = options.region.value_or(cv::Rect(0, 0, camera.width, camera.height)) &
                            cv::Rect(0, 0, camera.width, camera.height);
    parallelRanges(static_cast<std::size_t>(region.height), threads, [&](std::size_t y0, std::size_t y1) {
        for (int y = region.y + static_cast<int>(y0); y < region.y + static_cast<int>(y1); ++y) {
            auto* row = out.ptr<cv::Vec3f>(y);
            for (int x = region.x; x < region.x + region.width; ++x) {
                row[x] = objectRadiance(x, y);
                // The chrome sphere is drawn over the object (it sits beside it, never behind).
                if (options.sphere && nearSphere(camera, *options.sphere, x, y))
                    row[x] = sphereRadiance(camera, *options.sphere, light.normalized(), x, y, options, cosHighlight,
                                            row[x]);
            }
        }
    });
    return out;
}

std::vector<Eigen::Vector2d> sphereSilhouette(const model::Camera& camera, const Sphere& sphere, int points) {
    const Eigen::Vector3d c = camera.R * sphere.center + camera.t;
    const Eigen::Vector3d axis = c.normalized();
    const double alpha = std::asin(sphere.radius / c.norm());
    const Eigen::Vector3d u = axis.cross(Eigen::Vector3d::UnitX()).normalized(), v = axis.cross(u);
    std::vector<Eigen::Vector2d> rim;
    for (int k = 0; k < points; ++k) {
        const double phi = 2 * std::numbers::pi * k / points;
        const Eigen::Vector3d d = std::cos(alpha) * axis + std::sin(alpha) * (std::cos(phi) * u + std::sin(phi) * v);
        rim.emplace_back(camera.fx * d.x() / d.z() + camera.cx, camera.fy * d.y() / d.z() + camera.cy);
    }
    return rim;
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
