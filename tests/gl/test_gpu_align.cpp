// The alignment's renders with the mesh rasterised on the GPU (raster::IdRaster) equal the CPU's:
// the geometric render of the bunny and the sceaux mesh textured by one of its photos.
#include <gtest/gtest.h>

#include "align/geometric_render.h"
#include "align/occlusion.h"
#include "align/photo_texture.h"
#include "gl_test_context.h"
#include "io/mesh_io.h"
#include "pipeline/alignment.h"
#include "support/test_support.h"

using namespace relume;

namespace {

// Share of the pixels where the two renders differ in coverage or by more than 1e-6.
double differingShare(const align::GeometricImage& a, const align::GeometricImage& b) {
    int differ = 0;
    for (int y = 0; y < a.value.rows; ++y)
        for (int x = 0; x < a.value.cols; ++x)
            if (a.covered.at<std::uint8_t>(y, x) != b.covered.at<std::uint8_t>(y, x) ||
                std::abs(a.value.at<float>(y, x) - b.value.at<float>(y, x)) > 1e-6f)
                ++differ;
    return static_cast<double>(differ) / (static_cast<double>(a.value.rows) * a.value.cols);
}

}  // namespace

TEST(GpuAlignRenders, GeometricAndPhotoTexturedRendersEqualTheCpus) {
    RELUME_REQUIRE_GL(ctx);
    auto gpu = raster::IdRaster::onGpu(ctx);
    ASSERT_TRUE(gpu) << gpu.error().message;
    ASSERT_TRUE(gpu->gpu());

    auto loaded = io::loadMesh(test::dataPath("sceaux/scene_mesh.ply"));
    ASSERT_TRUE(loaded);
    const model::Mesh& mesh = loaded->mesh;
    const model::Camera camera = test::sceauxCamera(3).resampled(708, 532);
    const align::VertexOcclusion occlusion = align::computeOcclusion(mesh, {16, 256});
    const auto cpuGeometric = align::renderGeometric(mesh, occlusion, camera, align::GeometricKind::Combined, 2);
    const auto gpuGeometric = align::renderGeometric(mesh, occlusion, camera, align::GeometricKind::Combined, 2, *gpu);
    ASSERT_GT(cpuGeometric.coverage, 0.3);
    EXPECT_LE(differingShare(cpuGeometric, gpuGeometric), 0.001);  // depth-test ties at most

    auto gray = pipeline::loadAlignmentPhoto(test::dataPath("sceaux/images/00002.jpg"));
    ASSERT_TRUE(gray) << gray.error().message;
    align::PhotoTexture texture;
    texture.add(mesh, test::sceauxCamera(2), *gray, 2, 708);
    const auto cpuTextured = texture.render(mesh, camera, 2);
    const auto gpuTextured = texture.render(mesh, camera, 2, *gpu);
    ASSERT_GT(cpuTextured.coverage, 0.2);
    EXPECT_LE(differingShare(cpuTextured, gpuTextured), 0.001);
}
