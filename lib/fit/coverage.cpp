#include "fit/coverage.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "base/parallel.h"

namespace relume::fit {

std::vector<VertexCoverage> computeCoverage(const model::Mesh& mesh,
                                            const samples::SampleStore& store,
                                            const Eigen::Vector3d& viewCenter,
                                            const CoverageOptions& options, const Job& job) {
    const std::size_t n = mesh.vertexCount();
    std::vector<VertexCoverage> out(n);
    const Eigen::Vector3f c = viewCenter.cast<float>();
    const float margin = static_cast<float>(options.margin);
    parallelRanges(n, job.threads(), [&](std::size_t begin, std::size_t end) {
        std::vector<float> angles;
        for (std::size_t v = begin; v < end; ++v) {
            const Eigen::Vector3f& nrm = mesh.normals[v];
            const Eigen::Vector3f e = (c - mesh.positions[v]).normalized();
            const float ne = nrm.dot(e);
            if (!(ne > 0)) {
                out[v] = {std::numeric_limits<float>::quiet_NaN(), 0};
                continue;
            }
            const float thetaMax = std::acos(std::min(ne, 1.0f)) + margin;
            angles.assign({0.0f, thetaMax});
            for (const auto& photo : store.photos()) {
                if (!photo.has(static_cast<std::uint32_t>(v))) continue;
                const Eigen::Vector3f ep = (photo.cameraCenter() - mesh.positions[v]).normalized();
                const float x = samples::reflectedDotEye(nrm, photo.light(), ep);
                angles.push_back(std::min(std::acos(std::clamp(x, -1.0f, 1.0f)), thetaMax));
            }
            std::sort(angles.begin(), angles.end());
            VertexCoverage best{0, 0};
            for (std::size_t i = 1; i < angles.size(); ++i) {
                const float g = angles[i] - angles[i - 1];
                if (g > best.gap) best = {g, 0.5f * (angles[i] + angles[i - 1])};
            }
            out[v] = best;
        }
    });
    return out;
}

}  // namespace relume::fit
