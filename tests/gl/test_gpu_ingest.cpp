// Adding one photo on the GPU (GpuMoments::add, GpuNormalEquations::add) against the CPU's
// Moments::add / NormalEquations::add and their subtract, whole and in chunks; then the session's
// photo-by-photo ingest on the GPU against the same ingest on the CPU.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <string>
#include <tuple>
#include <utility>

#include "gl/gl_error_probe.h"
#include "gl/gl_test_context.h"
#include "gl/synthetic_samples.h"
#include "io/camera_json.h"
#include "pipeline/session.h"
#include "samples/gpu_moments.h"
#include "samples/gpu_normal_equations.h"
#include "support/test_support.h"

namespace relume {
namespace {

// The store's photos but its last, and that last photo.
std::pair<samples::SampleStore, const samples::PhotoSamples*> allButLast(const samples::SampleStore& store) {
    samples::SampleStore first(store.vertexCount());
    for (std::size_t i = 0; i + 1 < store.photos().size(); ++i) first.add(store.photos()[i]);
    return {std::move(first), &store.photos().back()};
}

using test::momentDifference;

TEST(GpuIngest, AddingAndTakingOutAPhotosMomentsEqualTheCpu) {
    RELUME_REQUIRE_GL(ctx);
    const test::SampleScene scene = test::makeSampleScene(12, 21, 3);
    const auto [first, last] = allButLast(scene.store);
    auto accumulator = samples::GpuMoments::create(ctx);
    ASSERT_TRUE(accumulator) << accumulator.error().message;
    samples::GpuMomentsOptions small;
    small.memoryBudget = 64 * 1024;  // a few hundred vertices a chunk
    for (auto model : {model::ReflectanceModel::CosCubic, model::ReflectanceModel::Cubic})
        for (const auto& options : {samples::GpuMomentsOptions{}, small}) {
            const std::string what = std::string(model::modelName(model)) + (options.memoryBudget ? " in chunks" : "");
            const samples::Moments before = samples::Moments::build(model, scene.mesh, first, 2);
            samples::Moments cpu = before, gpu = before;
            cpu.add(scene.mesh, *last, 2);
            ASSERT_TRUE(accumulator->add(scene.mesh, *last, +1.0, gpu, options)) << what;
            EXPECT_GT(accumulator->lastChunks(), options.memoryBudget ? 4u : 0u) << what;
            auto [worst, counts] = momentDifference(cpu, gpu);
            EXPECT_EQ(counts, 0u) << what;
            EXPECT_LE(worst, 1e-12) << what << ": one photo's sums, added as the CPU adds them";
            // The photo really added something: the sums moved by far more than the tolerance.
            EXPECT_GT(momentDifference(before, gpu).first, 1e-3) << what;

            cpu.subtract(scene.mesh, *last, 2);
            ASSERT_TRUE(accumulator->add(scene.mesh, *last, -1.0, gpu, options)) << what;
            std::tie(worst, counts) = momentDifference(cpu, gpu);
            EXPECT_EQ(counts, 0u) << what;
            EXPECT_LE(worst, 1e-12) << what << ": taken out again";
            std::tie(worst, counts) = momentDifference(before, gpu);
            EXPECT_EQ(counts, 0u) << what << ": back to the counts before the photo";
            EXPECT_LE(worst, 1e-9) << what << ": back to the sums before the photo, to rounding";
        }
}

TEST(GpuIngest, AddingAPhotoToTheBasisEquationsEqualsTheCpu) {
    RELUME_REQUIRE_GL(ctx);
    const test::SampleScene scene = test::makeSampleScene(14, 22, 2);
    const auto [first, last] = allButLast(scene.store);
    auto builder = samples::GpuNormalEquations::create(ctx);
    ASSERT_TRUE(builder) << builder.error().message;
    samples::GpuMomentsOptions small;
    small.memoryBudget = 256 * 1024;
    int models = 0;
    for (const auto domain : {model::FitDomain::Linear, model::FitDomain::Srgb})
    for (const auto m : model::allModels()) {
        if (model::isPolynomial(m) && domain == model::FitDomain::Linear) continue;  // the moments' path
        const std::string what = std::string(model::modelName(m)) + "/" + std::string(model::domainName(domain));
        samples::NormalEquations before;
        before.rebuild(m, domain, scene.mesh, first, 2);
        for (double sign : {+1.0, -1.0}) {
            samples::NormalEquations cpu = before, gpu = before;
            if (sign > 0) cpu.add(scene.mesh, *last, 2);
            else cpu.subtract(scene.mesh, *last, 2);
            ASSERT_TRUE(builder->add(scene.mesh, *last, sign, gpu, small)) << what;
            EXPECT_GT(builder->lastChunks(), 1u) << what;
            EXPECT_EQ(gpu.learnedBasis(), before.learnedBasis()) << what << ": the learned basis is kept";
            std::size_t differing = 0, moved = 0;
            for (std::size_t v = 0; v < cpu.vertexCount(); ++v) {
                ASSERT_EQ(cpu.sampleCount(v), gpu.sampleCount(v)) << what << " vertex " << v;
                double scale = 1e-30;
                for (std::size_t i = 0; i < cpu.stride(); ++i) scale = std::max(scale, std::abs(cpu.row(v)[i]));
                for (std::size_t i = 0; i < cpu.stride(); ++i) {
                    // The basis is evaluated in float on both sides (the rebuild's tolerance).
                    differing += std::abs(cpu.row(v)[i] - gpu.row(v)[i]) / scale > 1e-4;
                    moved += std::abs(before.row(v)[i] - gpu.row(v)[i]) / scale > 1e-3;
                }
            }
            EXPECT_EQ(differing, 0u) << what << (sign > 0 ? " added" : " taken out");
            EXPECT_GT(moved, 1000u) << what << ": the photo changed the rows";
        }
        ++models;
    }
    EXPECT_EQ(models, 2 + 2 * 6);  // cubic, cos-cubic in sRGB; six basis models in two domains
}

// The session's ingest, photo by photo, on the GPU and on the CPU: the same fit after every photo,
// with propagation (on by default) lending samples between them; a basis model too.
TEST(GpuIngest, TheSessionsIngestOnTheGpuFitsAsOnTheCpu) {
    RELUME_REQUIRE_GL(ctx);
    test::TempDir dir("relume-gpu-ingest");
    const auto files = test::writeSphereAcquisition(dir.path(), 3, 96, 80, 10, 0, false);
    const model::Camera view = *io::readCameraFile(files.camera);
    const test::LogCapture log;
    for (const auto m : {model::ReflectanceModel::CosCubic, model::ReflectanceModel::Hsh2}) {
        const std::string what(model::modelName(m));
        std::vector<pipeline::Session> sessions;
        for (const char* name : {"cpu.relume", "gpu.relume"}) {
            auto s = pipeline::Session::create(dir / (what + name), files.mesh);
            ASSERT_TRUE(s) << s.error().message;
            ASSERT_TRUE(s->addView(view, "front"));
            ASSERT_TRUE(s->setModel(m));
            ASSERT_TRUE(s->addPhotos(0, files.fitPhotos, {std::nullopt, files.lights}, model::PhotoRole::Fit));
            sessions.push_back(std::move(*s));
        }
        ASSERT_TRUE(sessions[1].useGpu(ctx));
        fit::FitResult lastFit;
        for (const auto& photo : sessions[0].project().photos) {
            auto cpu = sessions[0].ingest(photo.id);
            auto gpu = sessions[1].ingest(photo.id);
            ASSERT_TRUE(cpu) << cpu.error().message;
            ASSERT_TRUE(gpu) << gpu.error().message;
            lastFit = *gpu;
            if (m == model::ReflectanceModel::CosCubic) {
                test::expectSameFit(*cpu, *gpu);
            } else {
                // As in the rebuild's test: the same level and state (coefficients of
                // ill-conditioned vertices amplify the float basis' rounding).
                EXPECT_EQ(cpu->degree, gpu->degree) << what << " photo " << photo.id;
                EXPECT_EQ(cpu->state, gpu->state) << what << " photo " << photo.id;
            }
        }
        // The first photo again (its light corrected, say): its old samples out, the new ones in.
        const int again = sessions[0].project().photos.front().id;
        auto cpu = sessions[0].ingest(again);
        auto gpu = sessions[1].ingest(again);
        ASSERT_TRUE(cpu && gpu);
        EXPECT_EQ(cpu->state, gpu->state) << what;
        if (m == model::ReflectanceModel::CosCubic) test::expectSameFit(*cpu, *gpu);
        // Ten photos: the full model (hsh2 has 9 terms) at many of the 642 vertices (the camera sees
        // about half of them).
        EXPECT_GT(lastFit.count(fit::VertexState::Fitted), 100u) << what;
        EXPECT_GT(sessions[1].propagationReport().samples, 0u) << what;
    }
    EXPECT_TRUE(log.warnings().empty()) << "no GPU stage fell back to the CPU: " << log.warnings().front();
}

// An ingest cancelled while its photo goes through the GPU in chunks: the sums were half added,
// so they are rebuilt, and ingesting the photo again fits as the CPU's batch fit of all photos.
TEST(GpuIngest, ACancelledIngestLeavesTheSumsToBeRebuilt) {
    RELUME_REQUIRE_GL(ctx);
    test::TempDir dir("relume-gpu-ingest-cancel");
    const auto files = test::writeSphereAcquisition(dir.path(), 3, 96, 80, 6, 0, false);
    const model::Camera view = *io::readCameraFile(files.camera);
    std::vector<pipeline::Session> sessions;
    for (const char* name : {"cpu.relume", "gpu.relume"}) {
        auto s = pipeline::Session::create(dir / name, files.mesh);
        ASSERT_TRUE(s) << s.error().message;
        ASSERT_TRUE(s->addView(view, "front"));
        ASSERT_TRUE(s->addPhotos(0, files.fitPhotos, {std::nullopt, files.lights}, model::PhotoRole::Fit));
        sessions.push_back(std::move(*s));
    }
    fit::GpuFitOptions small;
    small.memoryBudget = 64 * 1024;  // several chunks for the 642 vertices
    ASSERT_TRUE(sessions[1].useGpu(ctx, small));
    const auto& photos = sessions[1].project().photos;
    for (std::size_t i = 0; i + 1 < photos.size(); ++i) ASSERT_TRUE(sessions[1].ingest(photos[i].id));
    std::atomic<bool> cancel{false};
    int chunksAdded = 0;
    const Job cancelling(
        [&](double, const std::string& stage) {
            if (stage == "adding a photo's moments on the GPU" && ++chunksAdded == 2) cancel = true;
        },
        &cancel);
    EXPECT_THROW((void)sessions[1].ingest(photos.back().id, cancelling), Cancelled);
    EXPECT_GE(chunksAdded, 2) << "the photo went through in chunks";
    // The same photo again: it starts from sums rebuilt without it, not from the half-added ones.
    auto gpu = sessions[1].ingest(photos.back().id);
    auto cpu = sessions[0].fit();
    ASSERT_TRUE(cpu && gpu);
    EXPECT_GT(gpu->count(fit::VertexState::Fitted), 100u);
    test::expectSameFit(*cpu, *gpu);
}

}  // namespace
}  // namespace relume
