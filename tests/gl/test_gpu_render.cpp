// The GPU relighting renderer against its CPU twin (render::renderRelit): every model and both
// fit domains fitted from real projections of the bunny, rendered from another camera with lens
// distortion, shadows on and off, an ambient term: renders within 1/255 in 8-bit sRGB on every
// pixel (the threshold) and the same modelled pixels.
#include <gtest/gtest.h>

#include "fit/basis_fitter.h"
#include "fit/gpu_fitter.h"
#include "gl/gl_test_context.h"
#include "io/mesh_io.h"
#include "model/color.h"
#include "model/light.h"
#include "render/gpu_relight_renderer.h"
#include "samples/moments.h"
#include "samples/normal_equations.h"
#include "samples/projection.h"
#include "suggest/next_light.h"
#include "support/test_support.h"
#include "synth/acquisition.h"
#include "synth/materials.h"
#include "synth/photo_renderer.h"
#include "synth/shapes.h"

namespace relume {
namespace {

struct Difference {
    int worst8 = 0;                 // largest 8-bit sRGB difference over pixels both cover
    std::size_t alphaDiffers = 0, modelledDiffers = 0, covered = 0;
};

Difference compare(const render::RenderResult& a, const render::RenderResult& b) {
    Difference d;
    for (int y = 0; y < a.rgba.rows; ++y)
        for (int x = 0; x < a.rgba.cols; ++x) {
            const auto& p = a.rgba.at<cv::Vec4f>(y, x);
            const auto& q = b.rgba.at<cv::Vec4f>(y, x);
            d.alphaDiffers += p[3] != q[3];
            d.modelledDiffers += a.modelled.at<std::uint8_t>(y, x) != b.modelled.at<std::uint8_t>(y, x);
            if (p[3] == 0 || q[3] == 0) continue;
            ++d.covered;
            for (int c = 0; c < 3; ++c) {
                const int u = static_cast<int>(std::lround(model::linearToSrgb(p[c]) * 255));
                const int v = static_cast<int>(std::lround(model::linearToSrgb(q[c]) * 255));
                d.worst8 = std::max(d.worst8, std::abs(u - v));
            }
        }
    return d;
}

// The bunny's samples from `count` synthetic photos of the camera.
samples::SampleStore projectedStore(const model::Mesh& mesh, const model::Camera& camera, int count, bool keepShadowed) {
    const auto material = synth::LambertGgxMaterial::procedural(mesh);
    samples::SampleStore store(mesh.vertexCount());
    samples::ProjectionOptions o;
    o.keepShadowed = keepShadowed;
    const auto lights = synth::hemisphereLights(count, 20, 80, 0.0, 2);
    for (int i = 0; i < count; ++i) {
        const Eigen::Vector3d l = model::lpToWorld(lights[static_cast<std::size_t>(i)], camera);
        const cv::Mat photo = synth::renderSyntheticPhoto(mesh, material, camera, l);
        auto s = samples::projectPhoto(mesh, camera, l, photo, i + 1, o);
        EXPECT_TRUE(s);
        if (s) store.add(std::move(*s));
    }
    return store;
}

}  // namespace

TEST(GpuRender, ReadsTheGpuFittersCoefficientsWithoutARoundTrip) {
    RELUME_REQUIRE_GL(ctx);
    auto renderer = render::GpuRelightRenderer::create(ctx);
    auto fitter = fit::GpuFitter::create(ctx);
    ASSERT_TRUE(renderer && fitter);
    auto loaded = io::loadMesh(test::samplePath("meshes/bunny/bun_zipper_res2.ply"));
    ASSERT_TRUE(loaded);
    const model::Mesh& mesh = loaded->mesh;
    const auto camera = synth::frameMesh(mesh, {0, 0, 1}, {0, 1, 0}, 240, 180, 30, 0.9);
    const auto store = projectedStore(mesh, camera, 16, false);
    const auto moments = samples::Moments::build(model::ReflectanceModel::CosCubic, mesh, store, 2);
    fit::GpuFitOptions o;
    o.resident = true;
    o.memoryBudget = 3000 * fit::kGpuFitBytesPerVertex;  // several chunks
    fit::FitResult fitted;
    ASSERT_TRUE(fitter->fit(moments, {}, fitted, o));
    EXPECT_GE(fitter->lastChunks(), 2u);
    const auto resident = fitter->residentFit();
    ASSERT_NE(resident.coefficients, nullptr);
    const Eigen::Vector3d light = Eigen::Vector3d(0.3, 0.6, 0.74).normalized();
    render::RenderOptions ro;
    ro.shadowMapSize = 512;
    auto fromGpu = renderer->render(mesh, fitted, camera, light, ro, Job::quiet(), &resident);
    auto uploaded = renderer->render(mesh, fitted, camera, light, ro);
    ASSERT_TRUE(fromGpu && uploaded) << (fromGpu ? uploaded.error().message : fromGpu.error().message);
    EXPECT_EQ(cv::norm(fromGpu->rgba, uploaded->rgba, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(fromGpu->modelled, uploaded->modelled, cv::NORM_INF), 0.0);
    const auto d = compare(render::renderRelit(mesh, fitted, camera, light, ro), *fromGpu);
    EXPECT_GT(d.covered, 5000u);
    EXPECT_LE(d.worst8, 1);
    // Without `resident` there is nothing to read.
    fit::FitResult again;
    ASSERT_TRUE(fitter->fit(moments, {}, again));
    EXPECT_EQ(fitter->residentFit().coefficients, nullptr);
}

TEST(GpuRender, EveryModelRendersAsOnTheCpu) {
    RELUME_REQUIRE_GL(ctx);
    auto renderer = render::GpuRelightRenderer::create(ctx);
    ASSERT_TRUE(renderer) << renderer.error().message;
    auto loaded = io::loadMesh(test::dataPath("meshes/bunny/bun_zipper_res4.ply"));
    ASSERT_TRUE(loaded);
    const model::Mesh& mesh = loaded->mesh;
    const auto camera = synth::frameMesh(mesh, {0, 0, 1}, {0, 1, 0}, 240, 180, 30, 0.9);
    // Shadow-keeping projections (every model can fit from them) of 24 lights.
    const auto store = projectedStore(mesh, camera, 24, true);
    // The render: another camera, with distortion, a light the fit never saw.
    auto view = synth::frameMesh(mesh, Eigen::Vector3d(0.3, 0.2, 1).normalized(), {0, 1, 0}, 200, 150, 30, 0.9);
    view.dist = {-0.1, 0.02, 0.001, 0.0, 0.0};
    const Eigen::Vector3d light = Eigen::Vector3d(-0.4, 0.5, 0.77).normalized();
    for (const auto m : model::allModels())
        for (const auto domain : {model::FitDomain::Linear, model::FitDomain::Srgb}) {
            samples::NormalEquations eq;
            eq.rebuild(m, domain, mesh, store, 2);
            const auto fit = fit::fitVertices(eq);
            ASSERT_GT(fit.count(fit::VertexState::Fitted), mesh.vertexCount() / 4) << model::modelName(m);
            for (const bool shadows : {true, false}) {
                render::RenderOptions ro;
                ro.shadows = shadows;
                ro.ambient = 0.2;
                ro.shadowMapSize = 512;
                const auto cpu = render::renderRelit(mesh, fit, view, light, ro);
                auto gpu = renderer->render(mesh, fit, view, light, ro);
                ASSERT_TRUE(gpu) << gpu.error().message;
                const auto d = compare(cpu, *gpu);
                const std::string what = std::string(model::modelName(m)) + "/" + std::string(model::domainName(domain)) +
                                         (shadows ? " with shadows" : " without shadows");
                EXPECT_GT(d.covered, 4000u) << what;
                EXPECT_EQ(d.alphaDiffers, 0u) << what;
                EXPECT_LE(d.modelledDiffers, d.covered / 1000) << what;
                EXPECT_LE(d.worst8, 1) << what;
            }
        }
}

}  // namespace relume

namespace relume {

// The next-light suggestion scored on the GPU (suggest::GpuScorer) against the CPU's scoring: the
// same candidates in the same order with the same scores, voted bins and a dome of candidates,
// with both measures.
TEST(GpuSuggest, ScoresTheCandidatesAsTheCpu) {
    RELUME_REQUIRE_GL(ctx);
    auto scorer = suggest::GpuScorer::create(ctx);
    ASSERT_TRUE(scorer) << scorer.error().message;
    auto loaded = io::loadMesh(test::samplePath("meshes/bunny/bun_zipper_res2.ply"));
    ASSERT_TRUE(loaded);
    const model::Mesh& mesh = loaded->mesh;
    const auto camera = synth::frameMesh(mesh, {0, 0, 1}, {0, 1, 0}, 240, 180, 30, 0.9);
    const auto store = projectedStore(mesh, camera, 8, false);
    std::vector<suggest::Candidate> dome;
    for (const auto& lp : synth::hemisphereLights(40, 10, 85, 0.5, 3))
        dome.push_back({model::lpToWorld(lp, camera), "", static_cast<int>(dome.size())});
    for (const auto measure : {suggest::SuggestMeasure::LightAngle, suggest::SuggestMeasure::Reflection}) {
        for (const bool voted : {true, false}) {
            SCOPED_TRACE(measure == suggest::SuggestMeasure::LightAngle ? "light measure" : "reflection measure");
            suggest::SuggestOptions options;
            options.measure = measure;
            const auto candidates = voted ? std::nullopt : std::optional(dome);
            auto cpu = suggest::suggestLights(mesh, store, camera, options, candidates);
            auto gpu = suggest::suggestLights(mesh, store, camera, options, candidates, Job::quiet(), &*scorer);
            ASSERT_TRUE(cpu && gpu) << (gpu ? cpu.error().message : gpu.error().message);
            ASSERT_EQ(cpu->ranked.size(), gpu->ranked.size());
            ASSERT_GE(cpu->ranked.size(), voted ? 5u : 40u);
            for (std::size_t i = 0; i < cpu->ranked.size(); ++i) {
                EXPECT_EQ(cpu->ranked[i].light.world, gpu->ranked[i].light.world) << i;
                EXPECT_NEAR(cpu->ranked[i].score, gpu->ranked[i].score, 1e-5 * cpu->ranked[i].score) << i;
                EXPECT_EQ(cpu->ranked[i].lit, gpu->ranked[i].lit) << i;
            }
            EXPECT_GT(cpu->ranked.front().lit, 1000u);
            EXPECT_LT(cpu->ranked.back().lit, cpu->visible) << "some candidates must leave vertices in shadow";
        }
    }
}

}  // namespace relume
