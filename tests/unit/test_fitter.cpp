#include <gtest/gtest.h>

#include <random>

#include "fit/coverage.h"
#include "fit/fitter.h"
#include "samples/moments.h"
#include "synth/shapes.h"

using namespace relume;

namespace {
struct Sample {
    double x, w, y[3];
};

samples::VertexMoments momentsOf(const std::vector<Sample>& s) {
    samples::VertexMoments m;
    for (const auto& p : s) {
        for (int k = 0; k < 7; ++k) m.s[k] += p.w * p.w * std::pow(p.x, k);
        for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 4; ++k) m.t[c * 4 + k] += p.w * p.y[c] * std::pow(p.x, k);
    }
    return m;
}

const model::Coefficients kTruth = {0.45f, 0.12f, -0.08f, 0.05f, 0.3f, -0.1f, 0.05f, 0.02f, 0.6f, 0.0f, 0.1f, -0.06f};

std::vector<Sample> samplesOf(const model::Coefficients& c, bool cosine, double x0, double x1, int n) {
    std::vector<Sample> out;
    for (int i = 0; i < n; ++i) {
        const double x = x0 + (x1 - x0) * i / (n - 1);
        const double w = cosine ? 0.2 + 0.8 * std::abs(std::sin(3.0 * i)) : 1.0;
        Sample s{x, w, {}};
        for (int ch = 0; ch < 3; ++ch) s.y[ch] = w * model::evalCubic(&c[ch * 4], static_cast<float>(x));
        out.push_back(s);
    }
    return out;
}
}  // namespace

TEST(Fitter, RecoversAnExactCubic) {
    for (const bool cosine : {false, true}) {
        const auto s = samplesOf(kTruth, cosine, -0.2, 0.95, 12);
        const auto f = fit::fitVertex(momentsOf(s), 12);
        ASSERT_EQ(f.degree, 3);
        for (int i = 0; i < 12; ++i) EXPECT_NEAR(f.coefficients[i], kTruth[i], 1e-5) << "cosine " << cosine << " i " << i;
    }
}

TEST(Fitter, StaysAccurateOnANarrowRange) {
    // x in [0.80, 0.95]: the monomial normal matrix is badly conditioned; centring keeps it exact.
    const auto s = samplesOf(kTruth, false, 0.80, 0.95, 20);
    const auto f = fit::fitVertex(momentsOf(s), 20);
    ASSERT_EQ(f.degree, 3);
    for (double x : {0.8, 0.87, 0.95})
        EXPECT_NEAR(model::evalCubic(&f.coefficients[0], static_cast<float>(x)),
                    model::evalCubic(&kTruth[0], static_cast<float>(x)), 1e-5);
}

TEST(Fitter, DegreeFallsBackWhenSamplesDoNotDetermineACubic) {
    EXPECT_EQ(fit::fitVertex(momentsOf(samplesOf(kTruth, false, 0.1, 0.9, 3)), 3).degree, 2);
    EXPECT_EQ(fit::fitVertex(momentsOf(samplesOf(kTruth, false, 0.1, 0.9, 2)), 2).degree, 1);
    const auto one = fit::fitVertex(momentsOf(samplesOf(kTruth, false, 0.5, 0.5, 2)), 1);
    EXPECT_EQ(one.degree, 0);
    EXPECT_NEAR(one.coefficients[0], model::evalCubic(&kTruth[0], 0.5f), 1e-6);
    // Many samples over a tiny spread: only the mean is trustworthy.
    const auto narrow = fit::fitVertex(momentsOf(samplesOf(kTruth, false, 0.600, 0.604, 10)), 10);
    EXPECT_EQ(narrow.degree, 0);
    EXPECT_EQ(fit::fitVertex({}, 0).degree, -1);
}

TEST(Fitter, StatesAndMaxDegree) {
    samples::Moments m(model::ReflectanceModel::Cubic, 3);
    model::Mesh mesh;
    mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    mesh.normals.assign(3, Eigen::Vector3f(0, 0, 1));
    // Ten photos for vertex 0, two for vertex 1, none for vertex 2.
    for (int i = 0; i < 10; ++i) {
        const float a = 0.15f * i;
        samples::PhotoSamples p(i + 1, 3, {0, 0, 5}, Eigen::Vector3f(std::sin(a), 0, std::cos(a)));
        p.append(0, {30000, 20000, 10000});
        if (i < 2) p.append(1, {30000, 20000, 10000});
        p.finish();
        m.add(mesh, p, 1);
    }
    auto r = fit::fitVertices(m);
    EXPECT_EQ(r.state[0], fit::VertexState::Fitted);
    EXPECT_EQ(r.state[1], fit::VertexState::UnderDetermined);
    EXPECT_EQ(r.state[2], fit::VertexState::Unobserved);
    EXPECT_EQ(r.sampleCount[0], 10);
    fit::FitOptions constant;
    constant.maxDegree = 0;
    auto c = fit::fitVertices(m, constant);
    EXPECT_EQ(c.state[0], fit::VertexState::Fitted);
    EXPECT_NEAR(c.coefficients[0][0], 30000 / 65535.0, 1e-6);
    EXPECT_EQ(c.coefficients[0][1], 0.0f);
}

TEST(Moments, AddSubtractAndBuildAgree) {
    const auto mesh = synth::makeIcosphere(2);
    samples::SampleStore store(mesh.vertexCount());
    std::mt19937 rng(1);
    std::uniform_int_distribution<int> value(0, 65535);
    for (int i = 0; i < 6; ++i) {
        samples::PhotoSamples p(i + 1, mesh.vertexCount(), {0, 0, 4}, Eigen::Vector3f(0.1f * i, 0.2f, 1).normalized());
        for (std::uint32_t v = 0; v < mesh.vertexCount(); v += 1 + (i % 3))
            p.append(v, {static_cast<std::uint16_t>(value(rng)), static_cast<std::uint16_t>(value(rng)), 5});
        p.finish();
        store.add(std::move(p));
    }
    const auto model = model::ReflectanceModel::CosCubic;
    const auto built = samples::Moments::build(model, mesh, store, 2);
    samples::Moments incremental(model, mesh.vertexCount());
    for (const auto& p : store.photos()) incremental.add(mesh, p, 3);
    incremental.subtract(mesh, store.photos()[2], 1);
    incremental.add(mesh, store.photos()[2], 1);
    for (std::size_t v = 0; v < mesh.vertexCount(); ++v) {
        EXPECT_EQ(built.sampleCount(v), incremental.sampleCount(v));
        for (int k = 0; k < 7; ++k) EXPECT_NEAR(built[v].s[k], incremental[v].s[k], 1e-9);
        for (int k = 0; k < 12; ++k) EXPECT_NEAR(built[v].t[k], incremental[v].t[k], 1e-9);
    }
}

TEST(Coverage, LargestGapWithAnchors) {
    model::Mesh mesh;
    mesh.positions = {{0, 0, 0}};
    mesh.normals = {{0, 0, 1}};
    samples::SampleStore store(1);
    // Camera on the normal: θ of a sample (the angle between R and E) = the light's angle.
    for (double deg : {10.0, 20.0}) {
        const double a = deg * M_PI / 180;
        samples::PhotoSamples p(static_cast<int>(deg), 1, {0, 0, 10}, Eigen::Vector3f(std::sin(a), 0, std::cos(a)));
        p.append(0, {1, 1, 1});
        p.finish();
        store.add(std::move(p));
    }
    const auto cov = fit::computeCoverage(mesh, store, {0, 0, 10});
    // Angles 0 | 10° | 20° | θmax = ∠(E, N) + 45° = 45°: the largest gap is 20..45°.
    EXPECT_NEAR(cov[0].gap, 25 * M_PI / 180, 1e-4);
    EXPECT_NEAR(cov[0].wantedAngle, 32.5 * M_PI / 180, 1e-4);
    const auto away = fit::computeCoverage(mesh, store, {0, 0, -10});
    EXPECT_TRUE(std::isnan(away[0].gap));
}
