#pragma once
// The coverage view of METHOD.md "Rendering": the mesh seen by a view's camera, each face coloured
// by its vertices' state and largest angular gap. Unobserved (magenta) and under-determined
// (orange) faces stand out; fitted faces run green (gap ≤ 10°) → yellow (25°) → red (≥ 40°).
// Faces take the mean gap of their vertices (a face with any vertex not fitted shows that state).
#include <opencv2/core.hpp>
#include <vector>

#include "fit/coverage.h"
#include "fit/fitter.h"
#include "model/camera.h"
#include "model/mesh.h"

namespace relume::render {

// 8-bit RGB at the camera's size scaled to at most maxSize on the longest side, with a legend.
cv::Mat renderCoverageImage(const model::Mesh& mesh, const model::Camera& camera,
                            const std::vector<fit::VertexCoverage>& coverage, const fit::FitResult& fit,
                            int maxSize = 1600, int threads = 1);

}  // namespace relume::render
