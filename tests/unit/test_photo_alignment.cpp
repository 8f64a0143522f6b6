// Alignment against photos already aligned (align/photo_texture.h): the texture reproduces a
// photo from its own camera, and a real sceaux photo started from the issue's perturbation is
// brought back to its photogrammetric camera by MI against the other photos of the scene.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "align/mi_refine.h"
#include "align/photo_texture.h"
#include "io/mesh_io.h"
#include "lab/align_experiments.h"
#include "pipeline/alignment.h"
#include "raster/rasterizer.h"
#include "raster/views.h"
#include "support/test_support.h"

using namespace relume;

TEST(PhotoTexture, RenderedFromAPhotosOwnCameraItGivesThatPhotoBack) {
    auto loaded = io::loadMesh(test::dataPath("sceaux/scene_mesh.ply"));
    ASSERT_TRUE(loaded);
    const model::Camera camera = test::sceauxCamera(1);
    auto gray = pipeline::loadAlignmentPhoto(test::dataPath("sceaux/images/00001.jpg"));
    ASSERT_TRUE(gray) << gray.error().message;
    align::PhotoTexture texture;
    texture.add(loaded->mesh, camera, *gray, 2, 708);  // levels 708, 354, 177 px wide
    ASSERT_EQ(texture.size(), 1u);

    // At the resolution of a level the render reads that level pixel for pixel.
    const model::Camera level = camera.resampled(708, 532);
    const align::GeometricImage render = texture.render(loaded->mesh, level, 2);
    cv::Mat expected;
    cv::resize(*gray, expected, cv::Size(level.width, level.height), 0, 0, cv::INTER_AREA);
    const auto meshPixels = raster::rasterize(raster::projectPinhole(loaded->mesh, level), loaded->mesh.triangles,
                                              level.width, level.height, {false, 2});
    int onMesh = 0, covered = 0;
    double error = 0;
    for (int y = 0; y < level.height; ++y)
        for (int x = 0; x < level.width; ++x) {
            if (!std::isfinite(meshPixels.at(x, y))) continue;
            ++onMesh;
            if (!render.covered.at<std::uint8_t>(y, x)) continue;
            ++covered;
            error += std::abs(render.value.at<float>(y, x) - expected.at<std::uint8_t>(y, x) / 255.0f);
        }
    ASSERT_GT(onMesh, 10000);
    // The photo sees everything its camera sees (the depth test does not hide the surface from itself).
    EXPECT_GT(covered, 0.98 * onMesh) << covered << " of " << onMesh;
    EXPECT_LT(error / covered, 0.5 / 255) << "mean difference " << error / covered * 255 << " levels";
}

TEST(PhotoTexture, ASceauxPhotoPerturbedAsInTheIssueIsBroughtBackWithinTwoPixels) {
    lab::AlignExperimentSpec spec;
    spec.photos = {3};
    spec.starts = 1;
    spec.seed = 5;
    spec.againstAlignedPhotos = true;
    spec.refine = align::miOptionsAgainstPhotos();
    auto r = lab::runSceauxAlignment(test::dataPath("sceaux"), spec);
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_EQ(r->trials.size(), 1u);
    const auto& t = r->trials.front();
    EXPECT_GT(t.startPx, 20) << "the perturbation is real";
    EXPECT_TRUE(t.converged);
    EXPECT_LT(t.finalPx, 2.0) << "from " << t.startPx << " px";  // the issue's figure, at 2832 × 2128
    EXPECT_GT(t.miAfter, t.miBefore + 0.5);
}
