// The GPU on a worker thread (session.h "Threads"): the worker owns a Session with its own
// context and fits on it; a viewer on another thread, with a second context of the same share
// group, draws the model snapshot's resident coefficients (ModelSnapshot::gpu) without copying
// them to the CPU, and its image equals the CPU renderer's of the same snapshot.
#include <gtest/gtest.h>

#include <cmath>
#include <future>
#include <thread>

#include "gl/gl_test_context.h"
#include "io/camera_json.h"
#include "io/mesh_io.h"
#include "model/color.h"
#include "model/light.h"
#include "pipeline/session.h"
#include "render/gpu_relight_renderer.h"
#include "render/relight_renderer.h"
#include "support/test_support.h"

namespace relume {
namespace {

// Largest 8-bit sRGB difference over the pixels both images cover, and how many those are.
std::pair<int, std::size_t> worstDifference(const render::RenderResult& a, const render::RenderResult& b) {
    int worst = 0;
    std::size_t covered = 0;
    for (int y = 0; y < a.rgba.rows; ++y)
        for (int x = 0; x < a.rgba.cols; ++x) {
            const auto& p = a.rgba.at<cv::Vec4f>(y, x);
            const auto& q = b.rgba.at<cv::Vec4f>(y, x);
            if (p[3] == 0 || q[3] == 0) continue;
            ++covered;
            for (int c = 0; c < 3; ++c)
                worst = std::max(worst, static_cast<int>(std::abs(std::lround(model::linearToSrgb(p[c]) * 255) -
                                                                  std::lround(model::linearToSrgb(q[c]) * 255))));
        }
    return {worst, covered};
}

struct ViewerResult {
    std::string error;
    int worst8 = 999;
    std::size_t covered = 0;
    std::uint64_t version = 0;
    bool drewResident = false;
};

}  // namespace

TEST(GpuSharedView, AViewerThreadDrawsTheWorkersResidentFitAsTheCpuRenders) {
    RELUME_REQUIRE_GL(ctx);  // fails (or skips) the same way as the other GL tests without GL
    test::TempDir dir{"relume-shared-view"};
    const auto files = test::writeSphereAcquisition(dir.path(), 3, 96, 80, 8, 0, false);
    const model::Camera camera = *io::readCameraFile(files.camera);
    auto loaded = io::loadMesh(files.mesh);
    ASSERT_TRUE(loaded);
    const model::Mesh mesh = loaded->mesh;

    std::promise<std::unique_ptr<gpu::Context>> viewerContext;
    std::promise<std::shared_ptr<const pipeline::Snapshots>> fitted;
    std::promise<void> viewerDone;
    std::string workerError;

    // The worker: its own context, current on it for the session's whole life.
    std::thread worker([&] {
        auto own = gpu::createHeadlessContext();
        if (!own) {
            workerError = own.error().message;
            viewerContext.set_value(nullptr);
            fitted.set_value(nullptr);
            return;
        }
        auto shared = (*own)->createShared();
        viewerContext.set_value(shared ? std::move(*shared) : nullptr);
        if (!shared) workerError = shared.error().message;
        {
            auto s = pipeline::Session::create(dir / "w.relume", files.mesh);
            Status st = s ? Status{} : Status(std::unexpected(s.error()));
            if (st) st = s->useGpu(**own, {.memoryBudget = 0, .resident = true});
            if (st && !s->addView(camera, "front")) st = fail("the view was refused");
            if (st) {
                auto added = s->addPhotos(0, files.fitPhotos, {std::nullopt, files.lights}, model::PhotoRole::Fit);
                if (!added) st = std::unexpected(added.error());
            }
            if (st) {
                auto fit = s->fit();
                if (!fit) st = std::unexpected(fit.error());
            }
            if (!st) workerError = st.error().message;
            fitted.set_value(st ? s->snapshots() : nullptr);
            viewerDone.get_future().wait();  // the session, and its context, outlive the viewer's draw
        }
    });

    // The viewer: another thread, the second context of the share group.
    ViewerResult result;
    std::thread viewer([&] {
        auto context = viewerContext.get_future().get();
        auto board = fitted.get_future().get();
        const auto finish = [&](std::string error) {
            result.error = std::move(error);
            viewerDone.set_value();
        };
        if (!context || !board) return finish("no worker context or fit");
        if (auto st = context->makeCurrent(); !st) return finish(st.error().message);
        {
            const auto model = board->model();
            if (!model || !model->gpu) return finish("the model snapshot holds no GPU coefficients");
            result.version = model->version;
            auto renderer = render::GpuRelightRenderer::create(*context);
            if (!renderer) return finish(renderer.error().message);
            model->gpu->ready.waitOnGpu();
            const Eigen::Vector3d light = model::lpToWorld(Eigen::Vector3d(0.3, 0.4, 0.87).normalized(), camera);
            render::RenderOptions ro;
            ro.shadowMapSize = 512;
            const fit::ResidentFit resident = model->gpu->resident();
            // The CPU's coefficients zeroed: the image can only come from the GPU buffers.
            fit::FitResult modelOnly = model->fit;
            for (auto& c : modelOnly.coefficients) c.fill(0.0f);
            auto drawn = renderer->render(mesh, modelOnly, camera, light, ro, Job::quiet(), &resident);
            if (!drawn) return finish(drawn.error().message);
            result.drewResident = true;
            const auto cpu = render::renderRelit(mesh, model->fit, camera, light, ro);
            std::tie(result.worst8, result.covered) = worstDifference(*drawn, cpu);
        }
        context->doneCurrent();
        context.reset();
        finish("");
    });
    viewer.join();
    worker.join();
    ASSERT_TRUE(workerError.empty()) << workerError;
    ASSERT_TRUE(result.error.empty()) << result.error;
    EXPECT_TRUE(result.drewResident);
    EXPECT_EQ(result.version, 1u);
    EXPECT_GT(result.covered, 1000u);
    EXPECT_LE(result.worst8, 1) << "the viewer's GPU image against the CPU renderer's, 8-bit sRGB";
}

}  // namespace relume
