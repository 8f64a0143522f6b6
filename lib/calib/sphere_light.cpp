#include "calib/sphere_light.h"

#include <cmath>
#include <opencv2/calib3d.hpp>

namespace relume::calib {

namespace {

// Unit ray (camera frame) through a pixel, through the lens distortion.
Eigen::Vector3d pixelRay(const model::Camera& c, const Eigen::Vector2d& px) {
    Eigen::Vector2d n((px.x() - c.cx) / c.fx, (px.y() - c.cy) / c.fy);
    if (c.hasDistortion()) {
        const cv::Matx33d K(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
        std::vector<cv::Point2d> in{{px.x(), px.y()}}, out;
        cv::undistortPoints(in, out, K, std::vector<double>(c.dist.begin(), c.dist.end()));
        n = {out[0].x, out[0].y};
    }
    return Eigen::Vector3d(n.x(), n.y(), 1.0).normalized();
}

Eigen::Vector3d reflect(const Eigen::Vector3d& view, const Eigen::Vector3d& n) {
    return (2.0 * n.dot(view) * n - view).normalized();
}

}  // namespace

Eigen::Vector3d lightFromHighlight(const Eigen::Vector2d& h, const SphereOutline& o,
                                   const std::optional<model::Camera>& camera) {
    if (!camera) {
        // Orthographic: the normal from the highlight's offset in the outline, seen along −z.
        const double r = o.radius > 0 ? o.radius : 1.0;
        const double nx = (h.x() - o.center.x()) / r, ny = (h.y() - o.center.y()) / r;
        const double nz = -std::sqrt(std::max(0.0, 1.0 - nx * nx - ny * ny));  // towards the camera
        const Eigen::Vector3d n = Eigen::Vector3d(nx, ny, nz).normalized();
        return reflect(Eigen::Vector3d(0, 0, -1), n);
    }
    // The two outline points on the line towards the principal point bound the cone in that plane
    // (for a perspective image of a sphere, the ellipse's major axis lies on it).
    Eigen::Vector2d u = o.center - Eigen::Vector2d(camera->cx, camera->cy);
    double semi = o.radius;
    if (o.isEllipse) {
        u = Eigen::Vector2d(std::cos(o.angle), std::sin(o.angle));
        semi = o.a;
    } else if (u.norm() < 1e-9) {
        u = Eigen::Vector2d(1, 0);
    }
    u.normalize();
    const Eigen::Vector3d r1 = pixelRay(*camera, o.center + semi * u);
    const Eigen::Vector3d r2 = pixelRay(*camera, o.center - semi * u);
    const Eigen::Vector3d axis = (r1 + r2).normalized();
    const double halfAngle = 0.5 * std::acos(std::clamp(r1.dot(r2), -1.0, 1.0));
    // Any scale will do: the sphere's centre at distance 1 along the axis, radius sin(half angle).
    const Eigen::Vector3d c = axis;
    const double radius = std::sin(halfAngle);
    const Eigen::Vector3d ray = pixelRay(*camera, h);
    const double b = ray.dot(c);
    const double disc = b * b - (c.squaredNorm() - radius * radius);
    const double t = b - std::sqrt(std::max(disc, 0.0));  // a highlight just off the fit: the tangent
    const Eigen::Vector3d n = (t * ray - c).normalized();
    return reflect(-ray, n);
}

CombinedLight combineLights(const std::vector<Eigen::Vector3d>& perSphere) {
    CombinedLight out{Eigen::Vector3d::Zero(), 0};
    for (const auto& d : perSphere) out.direction += d;
    out.direction.normalize();
    for (const auto& d : perSphere)
        out.disagreementDeg = std::max(out.disagreementDeg,
                                       std::acos(std::clamp(d.dot(out.direction), -1.0, 1.0)) * 180.0 / std::acos(-1.0));
    return out;
}

}  // namespace relume::calib
