#pragma once
// A photo's light from the chrome spheres of its view: the highlight on each sphere, its
// direction, and the spheres combined (their disagreement flags the photo when it is large).
#include <opencv2/core.hpp>
#include <vector>

#include "model/camera.h"
#include "model/project.h"
#include "model/sphere_outline.h"
#include "pipeline/session.h"

namespace relume::pipeline {

struct LightDetectionOptions {
    double maxDisagreementDeg = 2.0;  // spheres disagreeing by more make the photo doubtful
    bool orthographic = false;        // ignore the view's intrinsics (unknown or untrusted)
};

// photo: the decoded photo, linear RGB float. The direction is in the view's camera frame (lp).
LightDetection detectLight(const cv::Mat& photo, const std::vector<model::SphereOutline>& spheres,
                           const model::Camera& camera, const LightDetectionOptions& options = {});

// The found outlines that behave like chrome balls on this photo (not round matte objects).
std::vector<model::SphereOutline> mirrorBallsAmong(const std::vector<model::SphereOutline>& found, const cv::Mat& photo);

// The direction (lp frame) from highlights found earlier, with the view's current intrinsics: the
// detection's arithmetic without the photo. Nullopt when no sphere has a highlight or the
// highlights are not one per sphere.
std::optional<Eigen::Vector3d> lightFromHighlights(const std::vector<std::optional<Eigen::Vector2d>>& highlights,
                                                   const std::vector<model::SphereOutline>& spheres,
                                                   const model::Camera& camera);

// Copies a detection into the photo's light fields.
void applyDetection(model::Photo& photo, const LightDetection& detection);

}  // namespace relume::pipeline
