#include "model/sphere_outline.h"

#include <cmath>

namespace relume::model {

bool SphereOutline::contains(const Eigen::Vector2d& p, double margin) const {
    const Eigen::Vector2d d = p - center;
    if (!isEllipse) return d.norm() <= radius + margin;
    const double c = std::cos(angle), s = std::sin(angle);
    const double u = c * d.x() + s * d.y(), v = -s * d.x() + c * d.y();
    const double ea = a + margin, eb = b + margin;
    if (ea <= 0 || eb <= 0) return false;
    return (u * u) / (ea * ea) + (v * v) / (eb * eb) <= 1.0;
}

}  // namespace relume::model
