// The basis models' fit on the GPU (fit::GpuBasisFitter) equals the CPU's (fit/basis_fitter.h)
// for every basis model in both domains: the same level and state for every vertex, coefficients
// within 1e-4 relative, from vertices with no sample to vertices seen by every photo; and in
// several chunks when the memory budget is small.
#include <gtest/gtest.h>

#include "fit/basis_fitter.h"
#include "fit/gpu_basis_fitter.h"
#include "gl_test_context.h"
#include "synthetic_samples.h"

using namespace relume;

TEST(GpuBasisFit, EveryBasisModelEqualsTheCpuInBothDomains) {
    RELUME_REQUIRE_GL(ctx);
    auto fitter = fit::GpuBasisFitter::create(ctx);
    ASSERT_TRUE(fitter) << fitter.error().message;
    const auto scene = test::makeSampleScene(40, 7, 3);
    int models = 0;
    for (const auto m : model::allModels()) {
        if (model::isPolynomial(m)) continue;
        for (const auto domain : {model::FitDomain::Linear, model::FitDomain::Srgb}) {
            SCOPED_TRACE(std::string(model::modelName(m)) + " / " + std::string(model::domainName(domain)));
            samples::NormalEquations eq;
            eq.rebuild(m, domain, scene.mesh, scene.store, 2);
            const fit::FitResult cpu = fit::fitVertices(eq);
            fit::FitResult gpu;
            ASSERT_TRUE(fitter->fit(eq, {}, gpu)) << "GPU fit failed";
            EXPECT_GT(cpu.count(fit::VertexState::Fitted), 100u);
            EXPECT_GT(cpu.count(fit::VertexState::Unobserved), 0u);
            test::expectSameFit(cpu, gpu);
            EXPECT_EQ(cpu.domain, gpu.domain);
            EXPECT_EQ(gpu.learned, eq.learnedBasis());  // the learned model's basis travels with the fit
            ++models;
        }
    }
    EXPECT_EQ(models, 12);  // ptm, hsh1, hsh2, hsh1-spec, lum-hsh3, learned in two domains
}

TEST(GpuBasisFit, ASmallBudgetFitsInChunksWithTheSameResult) {
    RELUME_REQUIRE_GL(ctx);
    auto fitter = fit::GpuBasisFitter::create(ctx);
    ASSERT_TRUE(fitter) << fitter.error().message;
    const auto scene = test::makeSampleScene(24, 3, 2);
    samples::NormalEquations eq;
    eq.rebuild(model::ReflectanceModel::Hsh2, model::FitDomain::Srgb, scene.mesh, scene.store, 2);
    ASSERT_GT(eq.vertexCount(), 2048u);
    fit::FitResult gpu;
    fit::GpuFitOptions small;
    small.memoryBudget = 1024 * (eq.stride() * sizeof(double) + 4 + 27 * 4 + 4);  // 1024 vertices a chunk
    ASSERT_TRUE(fitter->fit(eq, {}, gpu, small));
    EXPECT_EQ(fitter->lastChunkVertices(), 1024u);
    EXPECT_GT(fitter->lastChunks(), 1u);
    test::expectSameFit(fit::fitVertices(eq), gpu);
}
