// The GPU fit against its CPU twin (fit::fitVertices) on moments from synthetic samples that
// exercise every degree rule: vertices with 0–3 samples, a spread of x too small for the cubic,
// well-observed ones; whole and in chunks.
#include <gtest/gtest.h>

#include "fit/gpu_fitter.h"
#include "gl/gl_test_context.h"
#include "gl/synthetic_samples.h"

namespace relume {
namespace {

TEST(GpuFit, EqualsTheCpuFitForEveryDegreeRule) {
    RELUME_REQUIRE_GL(ctx);
    const test::SampleScene scene = test::makeSampleScene(24, 5);
    for (auto model : {model::ReflectanceModel::CosCubic, model::ReflectanceModel::Cubic}) {
        const auto moments = samples::Moments::build(model, scene.mesh, scene.store, 2);
        const fit::FitResult cpu = fit::fitVertices(moments);
        auto fitter = fit::GpuFitter::create(ctx);
        ASSERT_TRUE(fitter) << fitter.error().message;
        fit::FitResult gpu;
        ASSERT_TRUE(fitter->fit(moments, {}, gpu));
        test::expectSameFit(cpu, gpu);
        // Every state occurs, so every path of the shader ran.
        EXPECT_GT(cpu.count(fit::VertexState::Fitted), 100u);
        EXPECT_GT(cpu.count(fit::VertexState::UnderDetermined), 10u);
        EXPECT_GT(cpu.count(fit::VertexState::Unobserved), 10u);
    }
}

TEST(GpuFit, ChunksUnderASmallMemoryBudgetGiveTheSameResult) {
    RELUME_REQUIRE_GL(ctx);
    const test::SampleScene scene = test::makeSampleScene(12, 9);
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
