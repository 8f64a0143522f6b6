#pragma once
// The basis of the `learned` reflectance model (docs/method.md "Reflectance models"): a few light
// functions shared by every vertex of a project, learned from its samples
// (samples/basis_learning.h) instead of fixed in advance. Each function is tabulated on a
// G × G grid over the octahedral map of the hemisphere in the vertex's local frame and read by
// bilinear interpolation, as RelightLab's "bilinear" basis is (there in the image's frame):
//   (u, v, w) the light in the local frame, w clamped to ≥ 0 (below the horizon: the horizon;
//   straight below, u = v = 0: the horizon along +u),
//   a = u / (|u| + |v| + w), b = v / (|u| + |v| + w), s = a + b, t = a − b, both in [−1, 1],
//   node (i, j) at s = −1 + 2i / (G − 1), t = −1 + 2j / (G − 1), values[k G² + j G + i].
// The functions are ordered by how much of the vertices' smoothed light functions they carry
// (the eigenvalues of samples/basis_learning.h), so the leading ones make the lower levels.
#include <vector>

namespace relume::model {

struct LearnedBasis {
    int grid = 0;   // G
    int terms = 0;  // functions
    std::vector<float> values;  // terms × G × G

    bool valid() const {
        return grid >= 2 && terms > 0 && values.size() == static_cast<std::size_t>(terms * grid * grid);
    }
    // φ_0 .. φ_{terms−1} at the light (u, v, w) of the local frame.
    void evaluate(float u, float v, float w, float* phi) const;
    // φ_0 = 1, the others 0, on a 2 × 2 grid: what a project without samples holds.
    static LearnedBasis constant(int terms);
};

// The grid cell of a local light: the four nodes and their bilinear weights.
struct OctahedralCell {
    int node[4];
    float weight[4];
};
OctahedralCell octahedralCell(int grid, float u, float v, float w);

}  // namespace relume::model
