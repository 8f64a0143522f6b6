// The GPU fit against its CPU twin (fit::fitVertices) on moments from synthetic samples that
// exercise every degree rule: vertices with 0–3 samples, a spread of x too small for the cubic,
// well-observed ones; whole and in chunks.
#include <gtest/gtest.h>

#include <random>

#include "fit/gpu_fitter.h"
#include "gl/gl_test_context.h"
#include "synth/shapes.h"

namespace relume {
namespace {

struct Scene {
    model::Mesh mesh;
    samples::SampleStore store;
};

// Photos of an icosphere from cameras and lights around it; vertex v is kept by a photo with a
// probability that depends on v, so sample counts range from none to all photos. A block of
// vertices only ever sees one light from nearly one direction (tiny spread of x).
Scene makeScene(int photos, unsigned seed) {
    Scene s;
    s.mesh = synth::makeIcosphere(4);
    const std::size_t n = s.mesh.vertexCount();
    s.store = samples::SampleStore(n);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f), unit(0.0f, 1.0f);
    for (int p = 0; p < photos; ++p) {
        const Eigen::Vector3f light = Eigen::Vector3f(u(rng), u(rng), 1.0f).normalized();
        const Eigen::Vector3f center = Eigen::Vector3f(u(rng), u(rng), 4.0f);
        samples::PhotoSamples ps(p + 1, n, center, light);
        for (std::uint32_t v = 0; v < n; ++v) {
            const double keep = (v % 7) / 6.0;  // 0 … 1
            if (unit(rng) >= keep) continue;
            if (v % 11 == 0 && p > 0) continue;  // these see the first photo only (≤ 1 sample)
            const float base = 0.2f + 0.6f * unit(rng);
            ps.append(v, {static_cast<std::uint16_t>(base * 65535), static_cast<std::uint16_t>(base * 0.8f * 65535),
                          static_cast<std::uint16_t>(base * 0.5f * 65535)});
        }
        ps.finish();
        s.store.add(std::move(ps));
    }
    return s;
}

void expectSameFit(const fit::FitResult& cpu, const fit::FitResult& gpu) {
    ASSERT_EQ(cpu.vertexCount(), gpu.vertexCount());
    std::size_t degreeMismatch = 0, stateMismatch = 0;
    double worst = 0;
    for (std::size_t v = 0; v < cpu.vertexCount(); ++v) {
        degreeMismatch += cpu.degree[v] != gpu.degree[v];
        stateMismatch += cpu.state[v] != gpu.state[v];
        for (int k = 0; k < 12; ++k) {
            const double a = cpu.coefficients[v][k], b = gpu.coefficients[v][k];
            worst = std::max(worst, std::abs(a - b) / std::max(1.0, std::abs(a)));
        }
    }
    EXPECT_EQ(degreeMismatch, 0u);
    EXPECT_EQ(stateMismatch, 0u);
    // Ill-conditioned vertices (few samples, a pivot near the limit) amplify rounding by up to
    // 1e8: equal to 1e-4 needs the same operations in the same order (`precise` in the shader).
    EXPECT_LE(worst, 1e-4) << "largest relative coefficient difference";
}

TEST(GpuFit, EqualsTheCpuFitForEveryDegreeRule) {
    RELUME_REQUIRE_GL(ctx);
    const Scene scene = makeScene(24, 5);
    for (auto model : {model::ReflectanceModel::CosCubic, model::ReflectanceModel::Cubic}) {
        const auto moments = samples::Moments::build(model, scene.mesh, scene.store, 2);
        const fit::FitResult cpu = fit::fitVertices(moments);
        auto fitter = fit::GpuFitter::create(ctx);
        ASSERT_TRUE(fitter) << fitter.error().message;
        fit::FitResult gpu;
        ASSERT_TRUE(fitter->fit(moments, {}, gpu));
        expectSameFit(cpu, gpu);
        // Every state occurs, so every path of the shader ran.
        EXPECT_GT(cpu.count(fit::VertexState::Fitted), 100u);
        EXPECT_GT(cpu.count(fit::VertexState::UnderDetermined), 10u);
        EXPECT_GT(cpu.count(fit::VertexState::Unobserved), 10u);
    }
}

TEST(GpuFit, ChunksUnderASmallMemoryBudgetGiveTheSameResult) {
    RELUME_REQUIRE_GL(ctx);
    const Scene scene = makeScene(12, 9);
    const auto moments = samples::Moments::build(model::ReflectanceModel::CosCubic, scene.mesh, scene.store, 2);
    auto fitter = fit::GpuFitter::create(ctx);
    ASSERT_TRUE(fitter) << fitter.error().message;
    fit::FitResult whole, chunked;
    ASSERT_TRUE(fitter->fit(moments, {}, whole));
    EXPECT_EQ(fitter->lastChunks(), 1u);
    fit::GpuFitOptions small;
    small.memoryBudget = 1024 * fit::kGpuFitBytesPerVertex;  // 1024 vertices at a time
    ASSERT_TRUE(fitter->fit(moments, {}, chunked, small));
    EXPECT_EQ(fitter->lastChunkVertices(), 1024u);
    EXPECT_EQ(fitter->lastChunks(), (moments.vertexCount() + 1023) / 1024);
    ASSERT_EQ(whole.coefficients.size(), chunked.coefficients.size());
    EXPECT_EQ(whole.coefficients, chunked.coefficients);
    EXPECT_EQ(whole.degree, chunked.degree);
}

}  // namespace
}  // namespace relume
