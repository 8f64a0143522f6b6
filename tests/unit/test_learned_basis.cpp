// The learned model's basis (model/learned_basis.h) and its learning from samples
// (samples/basis_learning.h): the octahedral grid read bilinearly, and light functions that
// a set of vertices share recovered from their samples alone.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>

#include "model/learned_basis.h"
#include "samples/basis_learning.h"

using namespace relume;

namespace {

Eigen::Vector3f hemisphere(float azimuth, float elevation) {
    return {std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth), std::sin(elevation)};
}

// The functions the vertices share, of the light in the local frame: ambient, Lambert, and a
// lobe towards +u (a glint that only some vertices show).
std::array<float, 3> hidden(const Eigen::Vector3f& l) {
    const float w = std::max(l.z(), 0.0f), u = std::max(l.x(), 0.0f);
    return {0.3f, 0.6f * w, 0.5f * u * u * u};
}

// Vertices mixing the hidden functions with their own non-negative weights per channel, each
// seen under `lights` lights of its own (a dome turned a little per vertex, as local frames are).
struct Scene {
    std::vector<std::vector<samples::LightSample>> samples;
    std::vector<std::array<std::array<float, 3>, 3>> weights;  // [channel][function]
};

Scene makeScene(int vertices, int lights, unsigned seed) {
    Scene s;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    for (int v = 0; v < vertices; ++v) {
        std::array<std::array<float, 3>, 3> w;
        for (auto& ch : w)
            for (auto& x : ch) x = 0.8f * unit(rng);
        s.weights.push_back(w);
        const float turn = 2.0f * std::numbers::pi_v<float> * unit(rng);
        std::vector<samples::LightSample> row;
        for (int i = 0; i < lights; ++i) {
            // A spiral dome from 15° to 85° elevation.
            const float f = (i + 0.5f) / lights;
            const auto l = hemisphere(turn + 2.4f * i, 0.26f + 1.22f * f);
            const auto h = hidden(l);
            samples::LightSample sample{l.x(), l.y(), l.z(), {}};
            for (int c = 0; c < 3; ++c) sample.y[c] = w[c][0] * h[0] + w[c][1] * h[1] + w[c][2] * h[2];
            row.push_back(sample);
        }
        s.samples.push_back(std::move(row));
    }
    return s;
}

// RMS error at new lights of each vertex's least-squares fit on the learned basis.
double heldOutRms(const model::LearnedBasis& basis, const Scene& s) {
    const int k = basis.terms;
    double squared = 0;
    std::size_t count = 0;
    std::vector<float> phi(k);
    for (std::size_t v = 0; v < s.samples.size(); ++v) {
        Eigen::MatrixXd A(s.samples[v].size(), k);
        Eigen::MatrixXd y(s.samples[v].size(), 3);
        for (std::size_t i = 0; i < s.samples[v].size(); ++i) {
            const auto& x = s.samples[v][i];
            basis.evaluate(x.u, x.v, x.w, phi.data());
            for (int j = 0; j < k; ++j) A(i, j) = phi[j];
            for (int c = 0; c < 3; ++c) y(i, c) = x.y[c];
        }
        const Eigen::MatrixXd c = A.colPivHouseholderQr().solve(y);
        for (int t = 0; t < 12; ++t) {
            const auto l = hemisphere(0.9f * t + 0.3f, 0.35f + 0.09f * t);
            basis.evaluate(l.x(), l.y(), l.z(), phi.data());
            const auto h = hidden(l);
            for (int ch = 0; ch < 3; ++ch) {
                double want = 0, got = 0;
                for (int f = 0; f < 3; ++f) want += s.weights[v][ch][f] * h[f];
                for (int j = 0; j < k; ++j) got += c(j, ch) * phi[j];
                squared += (want - got) * (want - got);
                ++count;
            }
        }
    }
    return std::sqrt(squared / static_cast<double>(count));
}

}  // namespace

TEST(LearnedBasis, TheOctahedralGridIsReadBilinearly) {
    // A function linear in the octahedral coordinates (s, t) is read back exactly anywhere.
    model::LearnedBasis b;
    b.grid = 5;
    b.terms = 1;
    for (int j = 0; j < 5; ++j)
        for (int i = 0; i < 5; ++i) b.values.push_back(1.0f + 0.5f * (-1 + 0.5f * i) - 0.25f * (-1 + 0.5f * j));
    ASSERT_TRUE(b.valid());
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> az(0.0f, 6.28f), el(0.0f, 1.57f);
    for (int n = 0; n < 200; ++n) {
        const auto l = hemisphere(az(rng), el(rng));
        const float norm = std::abs(l.x()) + std::abs(l.y()) + l.z();
        const float s = (l.x() + l.y()) / norm, t = (l.x() - l.y()) / norm;
        float phi = 0;
        b.evaluate(l.x(), l.y(), l.z(), &phi);
        EXPECT_NEAR(phi, 1.0f + 0.5f * s - 0.25f * t, 1e-5f);
    }
    // The zenith is the grid's centre; the horizon along +u its corner (s = t = 1); a light
    // below the horizon reads the horizon.
    auto cell = model::octahedralCell(5, 0, 0, 1);
    EXPECT_FLOAT_EQ(cell.weight[0], 1.0f);
    EXPECT_EQ(cell.node[0], 2 * 5 + 2);
    cell = model::octahedralCell(5, 1, 0, 0);
    EXPECT_FLOAT_EQ(cell.weight[3], 1.0f);
    EXPECT_EQ(cell.node[3], 24);
    float below = 0, horizon = 0;
    b.evaluate(0.6f, 0.8f, -0.3f, &below);
    b.evaluate(0.6f, 0.8f, 0.0f, &horizon);
    EXPECT_FLOAT_EQ(below, horizon);
}

TEST(LearnedBasis, LearnsTheLightFunctionsTheVerticesShare) {
    const Scene scene = makeScene(600, 60, 11);
    samples::BasisLearningOptions o;
    o.terms = 3;
    const auto basis = samples::learnBasis(scene.samples, o, 2);
    ASSERT_TRUE(basis.valid());
    EXPECT_EQ(basis.terms, 3);
    EXPECT_EQ(basis.grid, 16);
    // Three functions learned from the samples predict every vertex at lights it never saw.
    const double three = heldOutRms(basis, scene);
    // Two cannot carry three independent ones.
    o.terms = 2;
    const double two = heldOutRms(samples::learnBasis(scene.samples, o, 2), scene);
    std::cout << "held-out RMS: 3 learned functions " << three << ", 2 learned functions " << two << "\n";
    EXPECT_LT(three, 0.006);
    EXPECT_GT(two, 3 * three);
    // Ordered by energy, each with a positive sum.
    for (int k = 0; k < 3; ++k) {
        double sum = 0;
        for (int i = 0; i < 256; ++i) sum += basis.values[k * 256 + i];
        EXPECT_GT(sum, 0) << k;
    }
}

TEST(LearnedBasis, LearningIsDeterministicAndSkipsVerticesWithFewSamples) {
    Scene scene = makeScene(200, 40, 5);
    samples::BasisLearningOptions o;
    const auto a = samples::learnBasis(scene.samples, o, 2);
    const auto b = samples::learnBasis(scene.samples, o, 1);
    ASSERT_TRUE(a.valid());
    EXPECT_EQ(a.values, b.values);  // threads do not change the result
    // A vertex with fewer than minSamples samples teaches nothing, however wild its values.
    scene.samples.push_back({{0, 0, 1, {50, -50, 9}}, {1, 0, 0, {-40, 7, 3}}});
    EXPECT_EQ(samples::learnBasis(scene.samples, o, 2).values, a.values);
    // While no vertex has 9 samples, those with the most teach; without any sample there is
    // nothing to learn: an invalid basis, not a made-up one.
    Scene first = makeScene(50, 4, 8);
    first.samples[7].pop_back();
    o.terms = 3;
    const auto early = samples::learnBasis(first.samples, o, 2);
    ASSERT_TRUE(early.valid());
    first.samples[7].clear();  // a vertex with fewer than the most samples teaches nothing
    EXPECT_EQ(samples::learnBasis(first.samples, o, 2).values, early.values);
    const std::vector<std::vector<samples::LightSample>> none(10);
    EXPECT_FALSE(samples::learnBasis(none, o, 2).valid());
}
