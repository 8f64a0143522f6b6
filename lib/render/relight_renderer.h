#pragma once
// The CPU relighting renderer (the reference for the GPU renderer; METHOD.md "Rendering"): per
// pixel the surface point, the interpolated normal and coefficients, the light in the normal's
// local frame and x from the light and the eye, the model evaluated in its domain, clamped to
// [0, 1] and decoded to linear RGB, and the shadow map: a pixel in shadow (N·L ≤ 0 or occluded)
// gets ambient × the model without its cosine weight. Vertices without samples are left out of the
// interpolation; a pixel whose three vertices all lack samples shows the warning colour.
#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>

#include "base/job.h"
#include "fit/fitter.h"
#include "model/camera.h"
#include "model/mesh.h"

namespace relume::render {

struct RenderOptions {
    double ambient = 0.0;
    bool shadows = true;
    int shadowMapSize = 2048;
    std::array<float, 3> unobservedColour{1.0f, 0.0f, 1.0f};  // linear magenta
};

struct RenderResult {
    cv::Mat rgba;       // CV_32FC4, linear RGB, alpha 1 on the mesh and 0 off it
    cv::Mat modelled;   // CV_8U, 255 where all three vertices of the pixel's face have samples
};

RenderResult renderRelit(const model::Mesh& mesh, const fit::FitResult& fit,
                         const model::Camera& camera, const Eigen::Vector3d& light,
                         const RenderOptions& options = {}, const Job& job = Job::quiet());

}  // namespace relume::render
