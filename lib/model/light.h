#pragma once
// Light directions. A light direction L is a unit vector in world coordinates pointing from the
// surface towards the (directional) light. RTI `.lp` files and `--light X,Y,Z` give directions in
// the view's camera frame with the RTI convention: x right, y up, z towards the camera. OpenCV's
// camera frame has y down and z away from the camera, so lp (x, y, z) = cv (x, -y, -z).
#include <Eigen/Core>

#include "base/error.h"
#include "model/camera.h"

namespace relume::model {

// Checks that a direction is finite and not (nearly) zero, and normalises it without overflow
// (1e200 or 1e-200 components are fine); the result is unit length to 1e-9. Non-unit inputs
// are accepted (many real .lp files are 0.8–1.06 long); the caller may report the length.
Expected<Eigen::Vector3d> normalizedDirection(const Eigen::Vector3d& d);

// OpenCV camera frame (x right, y down, z forward) ↔ lp frame (x right, y up, z towards the
// camera): (x, y, z) ↦ (x, −y, −z), its own inverse.
Eigen::Vector3d cameraToLp(const Eigen::Vector3d& cv);

Eigen::Vector3d lpToWorld(const Eigen::Vector3d& lp, const Camera& view);
Eigen::Vector3d worldToLp(const Eigen::Vector3d& world, const Camera& view);

// Azimuth (degrees, 0 = image right, 90 = image up, counter-clockwise as seen by the camera) and
// elevation (degrees, 90 = along the optical axis towards the camera) of an lp-frame direction.
struct AzimuthElevation {
    double azimuthDeg, elevationDeg;
};
AzimuthElevation azimuthElevation(const Eigen::Vector3d& lp);

}  // namespace relume::model
