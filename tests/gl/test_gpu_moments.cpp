// The GPU moments against their CPU twin (samples::Moments::rebuild), then the whole refit (moments
// and fit) on the GPU against the CPU: photos from one and from three camera centres, whole and
// in chunks.
#include <gtest/gtest.h>

#include "fit/gpu_fitter.h"
#include "gl/gl_test_context.h"
#include "gl/synthetic_samples.h"
#include "samples/gpu_moments.h"

namespace relume {
namespace {

void expectSameMoments(const samples::Moments& cpu, const samples::Moments& gpu) {
    ASSERT_EQ(cpu.vertexCount(), gpu.vertexCount());
    const auto [worst, countMismatch] = test::momentDifference(cpu, gpu);
    EXPECT_EQ(countMismatch, 0u);
    EXPECT_LE(worst, 1e-9) << "largest moment difference, relative to the vertex's Σ w²";
}

TEST(GpuMoments, EqualTheCpuMomentsAndTheWholeRefitAgrees) {
    RELUME_REQUIRE_GL(ctx);
    for (int centres : {1, 3}) {
        const test::SampleScene scene = test::makeSampleScene(20, 11, centres);
        for (auto model : {model::ReflectanceModel::CosCubic, model::ReflectanceModel::Cubic}) {
            const auto cpu = samples::Moments::build(model, scene.mesh, scene.store, 2);
            auto accumulator = samples::GpuMoments::create(ctx);
            ASSERT_TRUE(accumulator) << accumulator.error().message;
            samples::Moments gpu;
            ASSERT_TRUE(accumulator->build(model, scene.mesh, scene.store, gpu));
            EXPECT_EQ(gpu.model(), model);
            expectSameMoments(cpu, gpu);
            auto fitter = fit::GpuFitter::create(ctx);
            ASSERT_TRUE(fitter) << fitter.error().message;
            fit::FitResult gpuFit;
            ASSERT_TRUE(fitter->fit(gpu, {}, gpuFit));
            test::expectSameFit(fit::fitVertices(cpu), gpuFit);
        }
    }
}

// Photos whose samples span more than 0..1 (a colour correction with gains above 1): the GPU
// reads each photo's range as the CPU does.
TEST(GpuMoments, PhotosWithARangeAboveOneAccumulateAsOnTheCpu) {
    RELUME_REQUIRE_GL(ctx);
    test::SampleScene scene = test::makeSampleScene(20, 11, 2);
    scene.store = test::withRangeExponents(scene.store);
    const auto cpu = samples::Moments::build(model::ReflectanceModel::CosCubic, scene.mesh, scene.store, 2);
    auto accumulator = samples::GpuMoments::create(ctx);
    ASSERT_TRUE(accumulator) << accumulator.error().message;
    samples::Moments gpu;
    ASSERT_TRUE(accumulator->build(model::ReflectanceModel::CosCubic, scene.mesh, scene.store, gpu));
    expectSameMoments(cpu, gpu);
    // And they are not the moments of the same codes read over 0..1.
    const auto plain = samples::Moments::build(model::ReflectanceModel::CosCubic, scene.mesh,
                                               test::makeSampleScene(20, 11, 2).store, 2);
    EXPECT_GT(test::momentDifference(plain, cpu).first, 1e-3);
}

TEST(GpuMoments, ChunksGiveTheSameSums) {
    RELUME_REQUIRE_GL(ctx);
    const test::SampleScene scene = test::makeSampleScene(16, 4, 2);
    auto accumulator = samples::GpuMoments::create(ctx);
    ASSERT_TRUE(accumulator) << accumulator.error().message;
    samples::Moments whole, chunked;
    ASSERT_TRUE(accumulator->build(model::ReflectanceModel::CosCubic, scene.mesh, scene.store, whole));
    EXPECT_EQ(accumulator->lastChunks(), 1u);
    samples::GpuMomentsOptions small;
    small.memoryBudget = 200 * 1024;  // a few hundred vertices at a time
    ASSERT_TRUE(accumulator->build(model::ReflectanceModel::CosCubic, scene.mesh, scene.store, chunked, small));
    EXPECT_GT(accumulator->lastChunks(), 4u);
    EXPECT_EQ(accumulator->lastChunkVertices() % 64, 0u);
    for (std::size_t v = 0; v < whole.vertexCount(); ++v) {
        ASSERT_EQ(whole[v].s, chunked[v].s) << v;
        ASSERT_EQ(whole[v].t, chunked[v].t) << v;
        ASSERT_EQ(whole.sampleCount(v), chunked.sampleCount(v)) << v;
    }
}

}  // namespace
}  // namespace relume
