// The GPU projection against its CPU twin (samples::projectPhoto) on the bunny (a real scan with
// self-occlusion and cast shadows) and a sphere: the same kept samples except at depth-test ties
// (issue: at most 0.1 % of the samples) and the same 16-bit colours; with lens distortion, a
// mask, the shadow-keeping mode, a colour correction, and a second photo on the resident mesh.
#include <gtest/gtest.h>

#include "gl/gl_test_context.h"
#include "io/mesh_io.h"
#include "samples/gpu_projection.h"
#include "support/test_support.h"
#include "synth/materials.h"
#include "synth/photo_renderer.h"
#include "synth/shapes.h"

namespace relume {
namespace {

struct Comparison {
    std::size_t cpuKept = 0, gpuKept = 0, onlyOne = 0, colourDiffers = 0;
    int worstColour = 0;
};

Comparison compare(const samples::PhotoSamples& cpu, const samples::PhotoSamples& gpu) {
    Comparison c;
    c.cpuKept = cpu.keptCount();
    c.gpuKept = gpu.keptCount();
    for (std::uint32_t v = 0; v < cpu.vertexCount(); ++v) {
        if (cpu.has(v) != gpu.has(v)) {
            ++c.onlyOne;
            continue;
        }
        if (!cpu.has(v)) continue;
        const auto& a = cpu.rgb()[cpu.indexOf(v)];
        const auto& b = gpu.rgb()[gpu.indexOf(v)];
        int d = 0;
        for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(int(a[k]) - int(b[k])));
        c.colourDiffers += d > 0;
        c.worstColour = std::max(c.worstColour, d);
    }
    return c;
}

void expectTwins(const Comparison& c, const std::string& what) {
    EXPECT_GT(c.cpuKept, 500u) << what;
    EXPECT_LE(static_cast<double>(c.onlyOne), 0.001 * static_cast<double>(c.cpuKept) + 1.0)
        << what << ": " << c.onlyOne << " of " << c.cpuKept << " samples kept by one side only";
    EXPECT_LE(c.worstColour, 1) << what << " (16-bit units)";
}

struct Scene {
    model::Mesh mesh;
    model::Camera camera;
    Eigen::Vector3d light;
    cv::Mat photo;
};

Scene bunny(int width, int height) {
    auto loaded = io::loadMesh(test::samplePath("meshes/bunny/bun_zipper_res2.ply"));
    EXPECT_TRUE(loaded);
    Scene s{std::move(loaded->mesh), {}, Eigen::Vector3d(0.5, 0.6, 0.62).normalized(), {}};
    s.camera = synth::frameMesh(s.mesh, Eigen::Vector3d(0.2, 0.1, 1).normalized(), {0, 1, 0}, width, height, 30, 0.9);
    const auto material = synth::LambertGgxMaterial::procedural(s.mesh);
    s.photo = synth::renderSyntheticPhoto(s.mesh, material, s.camera, s.light);
    return s;
}

}  // namespace

TEST(GpuProjection, KeepsTheCpusSamplesOnTheBunny) {
    RELUME_REQUIRE_GL(ctx);
    auto projector = samples::GpuProjector::create(ctx);
    ASSERT_TRUE(projector) << projector.error().message;
    const Scene s = bunny(640, 480);
    samples::ProjectionOptions o;
    o.depthMapSize = 512;  // the maps at a lower resolution than the photo, as with 24 MP photos
    samples::ProjectionStats cpuStats, gpuStats;
    auto cpu = samples::projectPhoto(s.mesh, s.camera, s.light, s.photo, 1, o, Job::quiet(), &cpuStats);
    auto gpu = projector->project(s.mesh, s.camera, s.light, s.photo, 1, o, Job::quiet(), &gpuStats);
    ASSERT_TRUE(cpu && gpu) << (gpu ? cpu.error().message : gpu.error().message);
    expectTwins(compare(*cpu, *gpu), "default options");
    EXPECT_EQ(gpuStats.facing, cpuStats.facing);
    EXPECT_NEAR(double(gpuStats.lit), double(cpuStats.lit), 0.001 * cpuStats.lit + 1);
    EXPECT_GT(cpuStats.visible - cpuStats.lit, 100u) << "the scene must exercise the shadow test";
    EXPECT_GT(cpuStats.facing - cpuStats.visible, 50u) << "and the visibility test";
    EXPECT_EQ(gpu->photoId(), 1);
    EXPECT_EQ(gpu->light(), cpu->light());

    // A second photo of another light on the resident mesh.
    const Eigen::Vector3d other = Eigen::Vector3d(-0.6, 0.2, 0.77).normalized();
    const auto material = synth::LambertGgxMaterial::procedural(s.mesh);
    const cv::Mat photo2 = synth::renderSyntheticPhoto(s.mesh, material, s.camera, other);
    auto cpu2 = samples::projectPhoto(s.mesh, s.camera, other, photo2, 2, o);
    auto gpu2 = projector->project(s.mesh, s.camera, other, photo2, 2, o);
    ASSERT_TRUE(cpu2 && gpu2);
    expectTwins(compare(*cpu2, *gpu2), "second light");
}

TEST(GpuProjection, DistortionMaskShadowKeepingAndColourCorrectionAgree) {
    RELUME_REQUIRE_GL(ctx);
    auto projector = samples::GpuProjector::create(ctx);
    ASSERT_TRUE(projector) << projector.error().message;
    Scene s = bunny(400, 300);
    s.camera.dist = {-0.12, 0.05, 0.001, -0.002, 0.01};
    samples::ProjectionOptions o;
    o.mask = cv::Mat(s.photo.rows, s.photo.cols, CV_8U, cv::Scalar(0));
    o.mask(cv::Rect(150, 100, 60, 80)).setTo(255);
    auto cpu = samples::projectPhoto(s.mesh, s.camera, s.light, s.photo, 3, o);
    auto gpu = projector->project(s.mesh, s.camera, s.light, s.photo, 3, o);
    ASSERT_TRUE(cpu && gpu);
    expectTwins(compare(*cpu, *gpu), "distortion and mask");

    o.keepShadowed = true;
    model::ColorCorrection color;
    color.matrix << 1.1f, 0.05f, 0.0f, 0.02f, 0.9f, 0.03f, 0.0f, 0.04f, 1.2f;
    color.offset = Eigen::Vector3f(0.01f, 0.0f, -0.005f);
    o.color = color;
    samples::ProjectionStats cpuStats, gpuStats;
    auto cpuKeep = samples::projectPhoto(s.mesh, s.camera, s.light, s.photo, 4, o, Job::quiet(), &cpuStats);
    auto gpuKeep = projector->project(s.mesh, s.camera, s.light, s.photo, 4, o, Job::quiet(), &gpuStats);
    ASSERT_TRUE(cpuKeep && gpuKeep);
    expectTwins(compare(*cpuKeep, *gpuKeep), "shadows kept, colour corrected");
    EXPECT_GT(cpuKeep->keptCount(), cpu->keptCount());
    EXPECT_GT(cpuStats.saturated, 0u) << "the correction must push some samples out of range";
    EXPECT_NEAR(double(gpuStats.saturated), double(cpuStats.saturated), 0.001 * cpuStats.kept + 1);
}

TEST(GpuProjection, APhotoBeyondOneStorageBlockGoesInBands) {
    RELUME_REQUIRE_GL(ctx);
    auto projector = samples::GpuProjector::create(ctx);
    ASSERT_TRUE(projector);
    const Scene s = bunny(320, 240);
    samples::ProjectionOptions o;
    auto cpu = samples::projectPhoto(s.mesh, s.camera, s.light, s.photo, 1, o);
    // Bands of 50 rows (plus the overlap row): 5 dispatches for 240 rows.
    projector->limitPhotoBand(51 * 320 * 3 * sizeof(float));
    auto gpu = projector->project(s.mesh, s.camera, s.light, s.photo, 1, o);
    ASSERT_TRUE(cpu && gpu) << (gpu ? "" : gpu.error().message);
    EXPECT_EQ(projector->lastBands(), 5);
    expectTwins(compare(*cpu, *gpu), "in bands");
}

TEST(GpuProjection, BadInputIsRefused) {
    RELUME_REQUIRE_GL(ctx);
    auto projector = samples::GpuProjector::create(ctx);
    ASSERT_TRUE(projector);
    const auto mesh = synth::makeIcosphere(2);
    const auto camera = synth::frameMesh(mesh, {0, 0, 1}, {0, 1, 0}, 64, 48, 30);
    const cv::Mat wrongSize(40, 64, CV_32FC3, cv::Scalar::all(0.5));
    auto r = projector->project(mesh, camera, {0, 0, 1}, wrongSize, 1, {});
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message.find("but its view's camera is 64×48"), std::string::npos) << r.error().message;
}

}  // namespace relume
