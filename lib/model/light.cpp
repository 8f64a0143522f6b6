#include "model/light.h"

#include <cmath>
#include <numbers>

namespace relume::model {

Expected<Eigen::Vector3d> normalizedDirection(const Eigen::Vector3d& d) {
    if (!d.allFinite()) return fail("light direction is not finite");
    const double len = d.norm();
    if (len < 1e-6) return fail("light direction has zero length");
    return Eigen::Vector3d(d / len);
}

Eigen::Vector3d lpToWorld(const Eigen::Vector3d& lp, const Camera& view) {
    const Eigen::Vector3d cv(lp.x(), -lp.y(), -lp.z());
    return (view.R.transpose() * cv).normalized();
}

Eigen::Vector3d worldToLp(const Eigen::Vector3d& world, const Camera& view) {
    const Eigen::Vector3d cv = view.R * world;
    return Eigen::Vector3d(cv.x(), -cv.y(), -cv.z()).normalized();
}

AzimuthElevation azimuthElevation(const Eigen::Vector3d& lp) {
    const double toDeg = 180.0 / std::numbers::pi;
    double az = std::atan2(lp.y(), lp.x()) * toDeg;
    if (az < 0) az += 360.0;
    const double el = std::asin(std::clamp(lp.z() / lp.norm(), -1.0, 1.0)) * toDeg;
    return {az, el};
}

}  // namespace relume::model
