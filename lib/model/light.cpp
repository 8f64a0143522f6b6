#include "model/light.h"

#include <cmath>
#include <limits>
#include <numbers>

namespace relume::model {

Expected<Eigen::Vector3d> normalizedDirection(const Eigen::Vector3d& d) {
    if (!d.allFinite()) return fail("light direction is not finite");
    const double largest = d.cwiseAbs().maxCoeff();
    if (!(largest >= 1e-6)) return fail("light direction has zero length");
    // Far from 1, scaled by the largest component first: the norm of (1e200, 0, 0) overflows to
    // infinity and would normalise to zero. Near 1 as it is, so that a unit vector read back
    // normalises to itself (the sample cache is keyed by it).
    const Eigen::Vector3d scaled = largest > 1e100 ? Eigen::Vector3d(d / largest) : d;
    const double length = scaled.norm();
    if (std::abs(length - 1.0) <= 4 * std::numeric_limits<double>::epsilon()) return scaled;  // unit already: itself
    const Eigen::Vector3d unit = scaled / length;
    if (!unit.allFinite() || std::abs(unit.norm() - 1.0) > 1e-9)
        return fail("light direction cannot be normalised");
    return unit;
}

Eigen::Vector3d cameraToLp(const Eigen::Vector3d& cv) { return Eigen::Vector3d(cv.x(), -cv.y(), -cv.z()); }

Eigen::Vector3d lpToWorld(const Eigen::Vector3d& lp, const Camera& view) {
    return (view.R.transpose() * cameraToLp(lp)).normalized();  // the flip is its own inverse
}

Eigen::Vector3d worldToLp(const Eigen::Vector3d& world, const Camera& view) {
    return cameraToLp(view.R * world).normalized();
}

AzimuthElevation azimuthElevation(const Eigen::Vector3d& lp) {
    const double toDeg = 180.0 / std::numbers::pi;
    double az = std::atan2(lp.y(), lp.x()) * toDeg;
    if (az < 0) az += 360.0;
    const double el = std::asin(std::clamp(lp.z() / lp.norm(), -1.0, 1.0)) * toDeg;
    return {az, el};
}

}  // namespace relume::model
