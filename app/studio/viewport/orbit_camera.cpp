#include "viewport/orbit_camera.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace relume::studio {

model::Camera fitCameraToWidget(const model::Camera& view, int width, int height, Eigen::Vector4d* placed) {
    const double s = std::min(static_cast<double>(width) / view.width, static_cast<double>(height) / view.height);
    model::Camera c = view;
    // Pixel centres scale about the image's corner (model::Camera::scaled), then shift to the middle.
    const double offsetX = (width - view.width * s) / 2, offsetY = (height - view.height * s) / 2;
    c.fx = view.fx * s;
    c.fy = view.fy * s;
    c.cx = (view.cx + 0.5) * s - 0.5 + offsetX;
    c.cy = (view.cy + 0.5) * s - 0.5 + offsetY;
    c.width = width;
    c.height = height;
    if (placed) *placed = {offsetX, offsetY, view.width * s, view.height * s};
    return c;
}

void OrbitCamera::reset(const model::Camera& camera, const Eigen::Vector3d& target) {
    m_camera = camera;
    m_target = target;
}

void OrbitCamera::resize(int width, int height) {
    m_camera.cx += (width - m_camera.width) / 2.0;
    m_camera.cy += (height - m_camera.height) / 2.0;
    m_camera.width = width;
    m_camera.height = height;
}

void OrbitCamera::orbit(double dx, double dy, double degreesPerPixel) {
    const double k = degreesPerPixel * std::numbers::pi / 180;
    // Turning the world about the target, in the camera's frame: the target keeps its place in
    // the image, the object turns under the mouse.
    const Eigen::Matrix3d Q = (Eigen::AngleAxisd(-dy * k, Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(dx * k, Eigen::Vector3d::UnitY())).toRotationMatrix();
    const Eigen::Vector3d p = m_camera.toCamera(m_target);
    m_camera.R = Q * m_camera.R;
    m_camera.t = p - m_camera.R * m_target;
}

void OrbitCamera::pan(double dx, double dy) {
    const double depth = std::max(1e-9, m_camera.toCamera(m_target).z());
    m_camera.t.x() += dx * depth / m_camera.fx;
    m_camera.t.y() += dy * depth / m_camera.fy;
}

void OrbitCamera::zoom(double factor) {
    const double depth = m_camera.toCamera(m_target).z();
    m_camera.t.z() += depth * (std::clamp(factor, 0.05, 20.0) - 1.0);
}

}  // namespace relume::studio
