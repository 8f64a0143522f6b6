#include "model/learned_basis.h"

#include <algorithm>
#include <cmath>

namespace relume::model {

OctahedralCell octahedralCell(int grid, float u, float v, float w) {
    w = std::max(w, 0.0f);
    const float norm = std::abs(u) + std::abs(v) + w;
    // Straight below the surface (no horizon direction): the horizon along +u.
    const float a = norm > 0 ? u / norm : 1.0f, b = norm > 0 ? v / norm : 0.0f;
    const float last = static_cast<float>(grid - 1);
    const float fs = (std::clamp(a + b, -1.0f, 1.0f) + 1.0f) * 0.5f * last;
    const float ft = (std::clamp(a - b, -1.0f, 1.0f) + 1.0f) * 0.5f * last;
    const int i = std::min(static_cast<int>(fs), grid - 2), j = std::min(static_cast<int>(ft), grid - 2);
    const float di = fs - i, dj = ft - j;
    const int n = j * grid + i;
    return {{n, n + 1, n + grid, n + grid + 1},
            {(1 - di) * (1 - dj), di * (1 - dj), (1 - di) * dj, di * dj}};
}

LearnedBasis LearnedBasis::constant(int terms) {
    LearnedBasis b;
    b.grid = 2;
    b.terms = terms;
    b.values.assign(static_cast<std::size_t>(4 * terms), 0.0f);
    std::fill_n(b.values.begin(), 4, 1.0f);
    return b;
}

void LearnedBasis::evaluate(float u, float v, float w, float* phi) const {
    if (!valid()) {
        std::fill(phi, phi + std::max(terms, 0), 0.0f);
        return;
    }
    const OctahedralCell cell = octahedralCell(grid, u, v, w);
    const std::size_t plane = static_cast<std::size_t>(grid) * grid;
    for (int k = 0; k < terms; ++k) {
        const float* f = values.data() + k * plane;
        phi[k] = cell.weight[0] * f[cell.node[0]] + cell.weight[1] * f[cell.node[1]] +
                 cell.weight[2] * f[cell.node[2]] + cell.weight[3] * f[cell.node[3]];
    }
}

}  // namespace relume::model
