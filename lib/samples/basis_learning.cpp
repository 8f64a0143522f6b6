#include "samples/basis_learning.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "base/parallel.h"
#include "samples/normal_equations.h"

namespace relume::samples {

namespace {

// A symmetric positive definite system on the grid whose couplings reach at most `band` nodes
// away, factored as LDLᵀ within the band: O(n band²) instead of O(n³) for the dense one.
class BandedSystem {
public:
    BandedSystem(int n, int band) : m_n(n), m_band(band), m_a(static_cast<std::size_t>(n) * (band + 1)) {}

    void clear() { std::fill(m_a.begin(), m_a.end(), 0.0); }
    // A(i, j) += value, i ≥ j ≥ i − band.
    double& at(int i, int j) { return m_a[static_cast<std::size_t>(i) * (m_band + 1) + (i - j)]; }

    // In place: L below the diagonal, D on it. False when not positive definite.
    bool factor() {
        for (int j = 0; j < m_n; ++j) {
            const int lo = std::max(0, j - m_band);
            double d = at(j, j);
            for (int k = lo; k < j; ++k) d -= at(j, k) * at(j, k) * at(k, k);
            if (!(d > 0)) return false;
            at(j, j) = d;
            for (int i = j + 1; i <= std::min(m_n - 1, j + m_band); ++i) {
                double v = at(i, j);
                for (int k = std::max(lo, i - m_band); k < j; ++k) v -= at(i, k) * at(j, k) * at(k, k);
                at(i, j) = v / d;
            }
        }
        return true;
    }
    void solve(double* x) {
        for (int i = 0; i < m_n; ++i)
            for (int k = std::max(0, i - m_band); k < i; ++k) x[i] -= at(i, k) * x[k];
        for (int i = 0; i < m_n; ++i) x[i] /= at(i, i);
        for (int i = m_n - 1; i >= 0; --i)
            for (int k = i + 1; k <= std::min(m_n - 1, i + m_band); ++k) x[i] -= at(k, i) * x[k];
    }

private:
    int m_n, m_band;
    std::vector<double> m_a;
};

// μ Σ (first differences)² + ν Σ (second differences)² over the grid, and a tiny ridge, as a
// quadratic form: the same for every vertex. Second differences along t reach 2G nodes.
BandedSystem smoothnessPrior(int G, const BasisLearningOptions& o) {
    BandedSystem prior(G * G, 2 * G);
    // Adds weight · (Σ c_i g_i)² for the stencil {(node i, c_i)}.
    auto add = [&](double weight, std::initializer_list<std::pair<int, double>> stencil) {
        for (const auto& [a, ca] : stencil)
            for (const auto& [b, cb] : stencil)
                if (b <= a) prior.at(a, b) += weight * ca * cb;
    };
    const double r = std::numbers::sqrt2;  // the cross term counts twice in the thin plate
    for (int j = 0; j < G; ++j)
        for (int i = 0; i < G; ++i) {
            const int k = j * G + i;
            prior.at(k, k) += 1e-9;
            if (i + 1 < G) add(o.smoothness, {{k, 1.0}, {k + 1, -1.0}});
            if (j + 1 < G) add(o.smoothness, {{k, 1.0}, {k + G, -1.0}});
            if (i + 2 < G) add(o.curvature, {{k, 1.0}, {k + 1, -2.0}, {k + 2, 1.0}});
            if (j + 2 < G) add(o.curvature, {{k, 1.0}, {k + G, -2.0}, {k + 2 * G, 1.0}});
            if (i + 1 < G && j + 1 < G) add(o.curvature, {{k, r}, {k + 1, -r}, {k + G, -r}, {k + G + 1, r}});
        }
    return prior;
}

}  // namespace

model::LearnedBasis learnBasis(const std::vector<std::vector<LightSample>>& vertices,
                               const BasisLearningOptions& o, int threads) {
    const int G = o.grid, n = G * G;
    // The vertices with minSamples samples teach; while none has that many (the first photos),
    // those with the most do, and the fits fall back to lower levels (fit/basis_fitter.h).
    std::size_t most = 0;
    for (const auto& v : vertices) most = std::max(most, v.size());
    const std::size_t need = std::min(most, static_cast<std::size_t>(std::max(o.minSamples, 1)));
    if (need == 0 || G < 2 || o.terms < 1 || o.terms > n) return {};
    std::vector<std::size_t> teachers;
    for (std::size_t v = 0; v < vertices.size(); ++v)
        if (vertices[v].size() >= need) teachers.push_back(v);
    const std::size_t stride = (teachers.size() + o.maxVertices - 1) / std::max<std::size_t>(o.maxVertices, 1);
    std::vector<std::size_t> chosen;
    for (std::size_t i = 0; i < teachers.size(); i += std::max<std::size_t>(stride, 1)) chosen.push_back(teachers[i]);

    const BandedSystem prior = smoothnessPrior(G, o);
    // Fixed blocks of vertices, each summed on its own and then in order: the same basis
    // whatever the number of threads.
    const std::size_t blocks = std::min<std::size_t>(16, chosen.size());
    std::vector<Eigen::MatrixXd> partial(blocks, Eigen::MatrixXd::Zero(n, n));
    parallelRanges(blocks, threads, [&](std::size_t firstBlock, std::size_t endBlock) {
        BandedSystem system = prior;
        Eigen::MatrixXd g(n, 3);
        for (std::size_t block = firstBlock; block < endBlock; ++block) {
            const std::size_t begin = chosen.size() * block / blocks, end = chosen.size() * (block + 1) / blocks;
            for (std::size_t c = begin; c < end; ++c) {
                // The vertex's least-squares system on the grid: its samples' bilinear weights.
                system = prior;
                g.setZero();
                for (const LightSample& s : vertices[chosen[c]]) {
                    const auto cell = model::octahedralCell(G, s.u, s.v, s.w);
                    for (int i = 0; i < 4; ++i) {
                        for (int j = 0; j < 4; ++j)
                            if (cell.node[j] <= cell.node[i])
                                system.at(cell.node[i], cell.node[j]) += cell.weight[i] * cell.weight[j];
                        for (int ch = 0; ch < 3; ++ch) g(cell.node[i], ch) += cell.weight[i] * s.y[ch];
                    }
                }
                if (!system.factor()) continue;
                for (int ch = 0; ch < 3; ++ch) system.solve(g.col(ch).data());
                partial[block].selfadjointView<Eigen::Lower>().rankUpdate(g);
            }
        }
    });
    Eigen::MatrixXd moment = Eigen::MatrixXd::Zero(n, n);
    for (const auto& p : partial) moment += p;
    moment = moment.selfadjointView<Eigen::Lower>();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(moment);
    if (eigen.info() != Eigen::Success) return {};

    model::LearnedBasis basis;
    basis.grid = G;
    basis.terms = o.terms;
    basis.values.resize(static_cast<std::size_t>(o.terms) * n);
    for (int k = 0; k < o.terms; ++k) {
        Eigen::VectorXd f = eigen.eigenvectors().col(n - 1 - k);  // eigenvalues ascend
        if (f.sum() < 0) f = -f;
        f *= G;  // unit norm over n = G² nodes: RMS 1/G
        for (int i = 0; i < n; ++i) basis.values[static_cast<std::size_t>(k) * n + i] = static_cast<float>(f[i]);
    }
    return basis;
}

model::LearnedBasis learnBasis(const model::Mesh& mesh, const SampleStore& store, model::FitDomain domain,
                               const BasisLearningOptions& o, int threads) {
    // Two to four times the vertices asked for are read, so that those with too few samples can
    // be left out.
    const std::size_t count = mesh.vertexCount();
    const std::size_t stride = std::max<std::size_t>(1, count / std::max<std::size_t>(2 * o.maxVertices, 1));
    std::vector<std::uint32_t> picked;
    for (std::size_t v = 0; v < count; v += stride) picked.push_back(static_cast<std::uint32_t>(v));
    std::vector<std::vector<LightSample>> samples(picked.size());
    parallelRanges(picked.size(), threads, [&](std::size_t begin, std::size_t end) {
        double y[3];
        for (std::size_t i = begin; i < end; ++i) {
            const std::uint32_t v = picked[i];
            for (const PhotoSamples& photo : store.photos()) {
                if (!photo.has(v)) continue;
                const model::BasisInput in = basisInput(mesh, v, photo.cameraCenter(), photo.light());
                sampleInDomain(photo.rgb()[photo.indexOf(v)], domain, y, photo.rangeExponent());
                samples[i].push_back({in.u, in.v, in.w,
                                      {static_cast<float>(y[0]), static_cast<float>(y[1]), static_cast<float>(y[2])}});
            }
        }
    });
    return learnBasis(samples, o, threads);
}

}  // namespace relume::samples
