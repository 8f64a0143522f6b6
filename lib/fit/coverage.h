#pragma once
// Per-vertex angular coverage (METHOD.md "Coverage and the next light"): in θ = acos(x), the
// vertex's sample angles plus the anchors 0 and ∠(E, N) + margin, sorted; the largest gap between
// neighbours and its mid-point (the wanted angle α). E is the eye vector of the view asked about;
// samples of every photo count, whatever their view.
#include <Eigen/Core>
#include <numbers>
#include <vector>

#include "base/job.h"
#include "model/mesh.h"
#include "samples/sample_store.h"

namespace relume::fit {

struct CoverageOptions {
    double margin = std::numbers::pi / 4;  // the paper's π/4 beyond ∠(E, N)
};

struct VertexCoverage {
    float gap = 0;          // radians; NaN when the vertex faces away from the view
    float wantedAngle = 0;  // α, radians
};

std::vector<VertexCoverage> computeCoverage(const model::Mesh& mesh,
                                            const samples::SampleStore& store,
                                            const Eigen::Vector3d& viewCenter,
                                            const CoverageOptions& options = {},
                                            const Job& job = Job::quiet());

}  // namespace relume::fit
