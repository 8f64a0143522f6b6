// The studio's GL context (app/studio/qt_gl_context.h) behind the same gpu::Context interface as
// the headless one: a 4.3 core context inside a QGuiApplication (under Xvfb), sharing objects with
// a viewer's context, compile errors with the driver's log, and the GPU stages on it equal to
// their CPU twins (a whole refit, one photo added, a session's projection and fit).
#include <gtest/gtest.h>

#include <stdexcept>

#include <QGuiApplication>
#include <QOpenGLContext>

#include "fit/gpu_fitter.h"
#include "gl/gl_error_probe.h"
#include "gl/synthetic_samples.h"
#include "gpu/shaders.h"
#include "io/camera_json.h"
#include "pipeline/session.h"
#include "qt_gl_context.h"
#include "samples/gpu_moments.h"
#include "support/test_support.h"

namespace relume {
namespace {

// One context for the tests that only use it; released before the QGuiApplication goes.
std::unique_ptr<gpu::Context> shared;

gpu::Context& qtContext() {
    if (!shared) {
        auto context = studio::createQtContext();
        if (!context) throw std::runtime_error(context.error().message);
        shared = std::move(*context);
    }
    return *shared;
}

TEST(QtContext, GivesACoreContextWithComputeShaders) {
    auto created = studio::createQtContext();
    ASSERT_TRUE(created) << created.error().message;
    gpu::Context& ctx = **created;
    ASSERT_TRUE(ctx.makeCurrent());
    const auto& info = ctx.info();
    EXPECT_EQ(info.platform, "qt");
    EXPECT_FALSE(info.renderer.empty());
    EXPECT_GE(info.maxWorkGroupCount[0], 65535);
    EXPECT_GE(info.maxWorkGroupInvocations, 1024);
    EXPECT_GE(info.maxStorageBlockBytes, std::int64_t{128} << 20);
    EXPECT_NE(info.describe().find(info.renderer), std::string::npos);
}

TEST(QtContext, SharesObjectsWithTheViewersContext) {
    QOpenGLContext viewer;  // the QOpenGLWidget's context in the studio
    viewer.setFormat(QSurfaceFormat::defaultFormat());
    ASSERT_TRUE(viewer.create());
    auto created = studio::createQtContext(&viewer);
    ASSERT_TRUE(created) << created.error().message;
    EXPECT_TRUE(QOpenGLContext::areSharing(&viewer, QOpenGLContext::currentContext()));
}

TEST(QtContext, GlErrorsReachTheLog) {
    ASSERT_TRUE(qtContext().makeCurrent());
    const auto lines = test::warningsOfAGlError();
    ASSERT_EQ(lines.size(), 1u);
    EXPECT_EQ(lines[0].rfind("GL: ", 0), 0u) << lines[0];
}

TEST(QtContext, CompileErrorsCarryTheDriverLog) {
    ASSERT_TRUE(qtContext().makeCurrent());
    auto broken = gpu::ComputeProgram::create("broken.comp", "layout(local_size_x = 1) in;\nvoid main() { undefinedName = 1; }\n");
    ASSERT_FALSE(broken);
    EXPECT_NE(broken.error().message.find("undefinedName"), std::string::npos) << broken.error().message;
}

TEST(QtContext, TheRefitAndAnAddedPhotoOnItEqualTheCpu) {
    gpu::Context& ctx = qtContext();
    const test::SampleScene scene = test::makeSampleScene(12, 31, 2);
    samples::SampleStore first(scene.store.vertexCount());
    for (std::size_t i = 0; i + 1 < scene.store.photos().size(); ++i) first.add(scene.store.photos()[i]);
    const auto model = model::ReflectanceModel::CosCubic;
    auto accumulator = samples::GpuMoments::create(ctx);
    ASSERT_TRUE(accumulator) << accumulator.error().message;
    auto fitter = fit::GpuFitter::create(ctx);
    ASSERT_TRUE(fitter) << fitter.error().message;
    samples::Moments gpu;
    ASSERT_TRUE(accumulator->build(model, scene.mesh, first, gpu));
    ASSERT_TRUE(accumulator->add(scene.mesh, scene.store.photos().back(), +1.0, gpu));
    fit::FitResult gpuFit;
    ASSERT_TRUE(fitter->fit(gpu, {}, gpuFit));
    const auto cpu = samples::Moments::build(model, scene.mesh, scene.store, 2);
    EXPECT_GT(fit::fitVertices(cpu).count(fit::VertexState::Fitted), 500u);
    test::expectSameFit(fit::fitVertices(cpu), gpuFit);
}

// What the studio does with it: a session on the Qt context projects every photo and fits there.
TEST(QtContext, ASessionProjectsAndFitsOnItAsOnTheCpu) {
    test::TempDir dir("relume-studio-context");
    const auto files = test::writeSphereAcquisition(dir.path(), 3, 96, 80, 8, 0, false);
    const model::Camera view = *io::readCameraFile(files.camera);
    fit::FitResult fits[2];
    for (const bool onGpu : {false, true}) {
        auto s = pipeline::Session::create(dir / (onGpu ? "gpu.relume" : "cpu.relume"), files.mesh);
        ASSERT_TRUE(s) << s.error().message;
        ASSERT_TRUE(s->addView(view, "front"));
        ASSERT_TRUE(s->addPhotos(0, files.fitPhotos, {std::nullopt, files.lights}, model::PhotoRole::Fit));
        if (onGpu) {
            ASSERT_TRUE(s->useGpu(qtContext()));
        }
        pipeline::FitSummary summary;
        auto r = s->fit(Job::quiet(), &summary);
        ASSERT_TRUE(r) << r.error().message;
        EXPECT_EQ(summary.device, onGpu ? "gpu" : "cpu");
        EXPECT_EQ(summary.photosProjectedGpu, onGpu ? 8u : 0u);
        fits[onGpu] = std::move(*r);
    }
    EXPECT_GT(fits[1].count(fit::VertexState::Fitted), 100u);
    test::expectSameFit(fits[0], fits[1]);
}

}  // namespace
}  // namespace relume

int main(int argc, char** argv) {
    QGuiApplication app(argc, argv);
    ::testing::InitGoogleTest(&argc, argv);
    const int result = RUN_ALL_TESTS();
    relume::shared.reset();
    return result;
}
