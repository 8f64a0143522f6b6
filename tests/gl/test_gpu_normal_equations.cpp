// The basis models' normal equations built on the GPU (samples::GpuNormalEquations) equal the
// CPU's (NormalEquations::rebuild): every number of every vertex's row within 1e-4 of the row's
// scale (the basis is evaluated in float on both sides, in a different order; a lobe max(x, 0)^128
// multiplies the rounding of x by 128: 2e-5 is the worst seen, 1e-6 without lobes), the same
// sample counts, and the same level and state in the fit, for every model the equations serve
// in both domains, with the frame normal the vertex's own or the RTI view's, and in chunks.
#include <gtest/gtest.h>

#include <cmath>

#include "fit/basis_fitter.h"
#include "gl_test_context.h"
#include "samples/gpu_normal_equations.h"
#include "synthetic_samples.h"

using namespace relume;

namespace {

void expectSameEquations(const samples::NormalEquations& cpu, const samples::NormalEquations& gpu,
                         const std::string& what) {
    ASSERT_EQ(cpu.vertexCount(), gpu.vertexCount()) << what;
    ASSERT_EQ(cpu.stride(), gpu.stride()) << what;
    std::size_t differing = 0, compared = 0;
    double worst = 0;
    for (std::size_t v = 0; v < cpu.vertexCount(); ++v) {
        EXPECT_EQ(cpu.sampleCount(v), gpu.sampleCount(v)) << what << " vertex " << v;
        if (!cpu.sampleCount(v)) continue;
        double scale = 0;
        for (std::size_t i = 0; i < cpu.stride(); ++i) scale = std::max(scale, std::abs(cpu.row(v)[i]));
        for (std::size_t i = 0; i < cpu.stride(); ++i) {
            const double d = std::abs(cpu.row(v)[i] - gpu.row(v)[i]) / std::max(scale, 1e-30);
            worst = std::max(worst, d);
            differing += d > 1e-4;
            ++compared;
        }
    }
    EXPECT_GT(compared, 1000u) << what;
    EXPECT_EQ(differing, 0u) << what << ": worst relative difference " << worst;
}

}  // namespace

// Photos whose samples span more than 0..1: each photo's range read as the CPU reads it, with the
// sRGB curve continued above 1 in the srgb domain.
TEST(GpuNormalEquations, PhotosWithARangeAboveOneAccumulateAsOnTheCpu) {
    RELUME_REQUIRE_GL(ctx);
    auto builder = samples::GpuNormalEquations::create(ctx);
    ASSERT_TRUE(builder) << builder.error().message;
    auto scene = test::makeSampleScene(20, 7, 2);
    scene.store = test::withRangeExponents(scene.store);
    for (const auto domain : {model::FitDomain::Linear, model::FitDomain::Srgb}) {
        samples::NormalEquations cpu, gpu;
        cpu.rebuild(model::ReflectanceModel::Hsh2, domain, scene.mesh, scene.store, 2);
        ASSERT_TRUE(builder->build(model::ReflectanceModel::Hsh2, domain, scene.mesh, scene.store, gpu, {}, Job::quiet(),
                                   cpu.learnedBasis()));
        expectSameEquations(cpu, gpu, "hsh2/" + std::string(model::domainName(domain)));
    }
}

TEST(GpuNormalEquations, EveryModelAccumulatesAsTheCpuInBothDomains) {
    RELUME_REQUIRE_GL(ctx);
    auto builder = samples::GpuNormalEquations::create(ctx);
    ASSERT_TRUE(builder) << builder.error().message;
    auto scene = test::makeSampleScene(30, 5, 3);
    int built = 0;
    for (const bool viewFrame : {false, true}) {
        // The RTI relief's frame: one z axis for every vertex (model::BasisFrame::View).
        if (viewFrame) scene.mesh.frameNormals.assign(scene.mesh.vertexCount(), model::Vec3f(0.2f, -0.3f, 0.9327f).normalized());
        for (const auto m : model::allModels())
            for (const auto domain : {model::FitDomain::Linear, model::FitDomain::Srgb}) {
                if (model::isPolynomial(m) && domain == model::FitDomain::Linear) continue;  // the moments' path
                const std::string what = std::string(model::modelName(m)) + "/" + std::string(model::domainName(domain)) +
                                         (viewFrame ? " in the view's frame" : "");
                samples::NormalEquations cpu, gpu;
                cpu.rebuild(m, domain, scene.mesh, scene.store, 2);
                ASSERT_TRUE(builder->build(m, domain, scene.mesh, scene.store, gpu, {}, Job::quiet(), cpu.learnedBasis()))
                    << what;
                EXPECT_EQ(gpu.model(), m);
                EXPECT_EQ(gpu.domain(), domain);
                EXPECT_EQ(gpu.learnedBasis(), cpu.learnedBasis()) << what;
                expectSameEquations(cpu, gpu, what);
                // The same level and state for every vertex. (Coefficients are not held to 1e-4:
                // an ill-conditioned vertex multiplies the rows' float rounding by up to 1e8.)
                const auto a = fit::fitVertices(cpu), b = fit::fitVertices(gpu);
                EXPECT_EQ(a.degree, b.degree) << what;
                EXPECT_EQ(a.state, b.state) << what;
                ++built;
            }
    }
    EXPECT_EQ(built, 2 * (2 + 2 * 6));  // cubic, cos-cubic in sRGB; six basis models in two domains
}

TEST(GpuNormalEquations, ASmallBudgetBuildsInChunksWithTheSameResult) {
    RELUME_REQUIRE_GL(ctx);
    auto builder = samples::GpuNormalEquations::create(ctx);
    ASSERT_TRUE(builder) << builder.error().message;
    const auto scene = test::makeSampleScene(24, 3, 2);
    samples::NormalEquations cpu, gpu;
    cpu.rebuild(model::ReflectanceModel::Hsh2, model::FitDomain::Srgb, scene.mesh, scene.store, 2);
    ASSERT_GT(cpu.vertexCount(), 2048u);
    samples::GpuMomentsOptions small;
    small.memoryBudget = 1024 * (12 * 4 + cpu.stride() * 8 + 4 + 24 * 7);  // 1024 vertices a chunk
    ASSERT_TRUE(builder->build(model::ReflectanceModel::Hsh2, model::FitDomain::Srgb, scene.mesh, scene.store, gpu, small));
    EXPECT_GT(builder->lastChunks(), 1u);
    expectSameEquations(cpu, gpu, "hsh2/srgb in chunks");
}
