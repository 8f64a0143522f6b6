#pragma once
// Light directions from highlights on chrome spheres (METHOD.md "Calibration"). Perspective-
// correct when the view's intrinsics are known: the sphere is the cone of rays tangent to its
// outline, the ray through the highlight meets it, and the view ray reflected about the sphere's
// normal there is the light. Orthographic otherwise (the classic RTI formula). Results are unit
// vectors in the OpenCV camera frame of the view (x right, y down, z forward); convert with
// model/light.h.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "calib/sphere_outline.h"
#include "model/camera.h"

namespace relume::calib {

// camera: intrinsics and distortion of the view, or nullopt for the orthographic model.
Eigen::Vector3d lightFromHighlight(const Eigen::Vector2d& highlightPixel, const SphereOutline& outline,
                                   const std::optional<model::Camera>& camera);

struct CombinedLight {
    Eigen::Vector3d direction;  // camera frame, unit: the normalised mean
    double disagreementDeg = 0; // largest angle between any sphere's direction and the mean
};
CombinedLight combineLights(const std::vector<Eigen::Vector3d>& perSphere);

}  // namespace relume::calib
