// The mini-dome experiment runs the real pipeline end to end on a small dome: every curve has a
// point per photo count, more photos of the uniform order never lose much, and the CSV and the
// plot are written. (Its figures come from `relume bench --only guide`.)
#include <gtest/gtest.h>

#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "io/mesh_io.h"
#include "lab/experiments.h"
#include "lab/guide_experiment.h"
#include "support/test_support.h"
#include "synth/materials.h"

namespace relume {
namespace {

// The experiment on a bunny mesh under the experiments' material; `shape` sets the dome's size.
template <typename Shape>
Expected<lab::GuideResult> runBunnyDome(const test::TempDir& dir, const char* mesh, Shape shape) {
    auto loaded = io::loadMesh(test::dataPath(std::string("meshes/bunny/") + mesh));
    if (!loaded) return std::unexpected(loaded.error());
    const auto material = synth::LambertGgxMaterial::procedural(loaded->mesh);
    lab::GuideExperimentSpec spec;
    spec.name = "bunny";
    spec.mesh = &loaded->mesh;
    spec.material = &material;
    shape(spec);
    return lab::runGuideExperiment(dir.path(), spec);
}

TEST(GuideExperiment, SmallDomeGivesEveryCurveAndWritesThem) {
    test::TempDir dir;
    auto r = runBunnyDome(dir, "bun_zipper_res4.ply", [](lab::GuideExperimentSpec& spec) {
        spec.domeLights = 16;
        spec.controlLights = 4;
        spec.maxPhotos = 9;
        spec.randomOrders = 2;
        spec.width = 120;
        spec.height = 90;
    });
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_EQ(r->photos.size(), 5u);  // 5 … 9 photos
    for (const char* order : {"suggested", "suggested reflection", "random 1", "random 2", "random median", "uniform"}) {
        ASSERT_EQ(r->curve(order).psnr.size(), 5u) << order;
        for (double v : r->curve(order).psnr) EXPECT_GT(v, 10.0) << order;
    }
    // Every order starts from the same five lights.
    EXPECT_DOUBLE_EQ(r->curve("suggested").psnr[0], r->curve("random 1").psnr[0]);
    EXPECT_DOUBLE_EQ(r->curve("suggested reflection").psnr[0], r->curve("random 1").psnr[0]);
    EXPECT_DOUBLE_EQ(r->curve("uniform").psnr[0], r->curve("random 2").psnr[0]);
    EXPECT_GT(r->allLightsPsnr, 15.0);
    ASSERT_TRUE(lab::writeGuideCsv(dir / "g.csv", *r));
    ASSERT_TRUE(lab::writeGuidePlot(dir / "g.png", *r));
    const std::string csv = test::readText(dir / "g.csv");
    EXPECT_EQ(csv.rfind("photos,suggested,suggested reflection,random 1,random 2,random median,uniform\n5,", 0), 0u) << csv;
    EXPECT_FALSE(cv::imread((dir / "g.png").string()).empty());
}

// The suggestion's figure (issue: guided acquisition), held on a shorter run of the mini-dome
// experiment than `relume bench --only guide` (15 photos, 3 random orders, 240 × 180): from the
// same five start lights, the suggested order's control PSNR at 12 and 15 photos is above the median
// random order's and well above the order of the paper's θ measure (measured: 31.33 / 32.54 dB
// against 30.64 / 31.59 for the random median and 27.15 / 28.64 with θ; the farthest-point uniform
// order, 32.23 / 33.01, is better here, as on the bench's dragon and its first bunny photos).
TEST(GuideExperiment, SuggestedOrderBeatsRandomOrdersOnTheBunnyDome) {
    test::TempDir dir;
    auto r = runBunnyDome(dir, "bun_zipper_res2.ply", [](lab::GuideExperimentSpec& spec) {
        spec.maxPhotos = 15;
        spec.randomOrders = 3;
        spec.width = 240;
        spec.height = 180;
    });
    ASSERT_TRUE(r) << r.error().message;
    for (int photos : {12, 15}) {
        const double suggested = r->psnrAt("suggested", photos);
        EXPECT_GT(suggested, r->psnrAt("random median", photos) + 0.3) << photos << " photos";
        EXPECT_GT(suggested, r->psnrAt("suggested reflection", photos) + 2.0) << photos << " photos";
    }
}

}  // namespace
}  // namespace relume

// Propagation (issue: guided acquisition) on the dragon, whose folds few low lights reach: the
// borrowed samples raise the share of fitted vertices, and the control PSNR on the pixels both
// fits model does not fall (measured: 68.9 % → 91.9 % fitted, 23.46 → 23.98 dB).
namespace relume {

TEST(Propagation, RaisesTheFittedShareOnTheDragonWithoutLosingAccuracy) {
    test::TempDir dir;
    auto loaded = io::loadMesh(test::dataPath("meshes/dragon/dragon.ply"));
    ASSERT_TRUE(loaded) << loaded.error().message;
    const auto material = synth::LambertGgxMaterial::procedural(loaded->mesh);
    auto r = lab::runPropagationExperiment(dir.path(), loaded->mesh, material,
                                                lab::propagationAcquisition(true));
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_GT(r->without.seen, 10000u);
    const double before = static_cast<double>(r->without.fitted) / r->without.seen;
    const double after = static_cast<double>(r->with.fitted) / r->with.seen;
    EXPECT_GE(after, before + 0.15) << before << " → " << after;
    EXPECT_LT(r->with.unobserved, r->without.unobserved / 3);
    EXPECT_GE(r->with.psnrCommon, r->without.psnrCommon);
    EXPECT_GT(r->receivers, 1000u);
    EXPECT_GE(r->iterations, 2);
}

}  // namespace relume

// The paper's loop with a hand-held lamp (issue: wrong results on the way a user works): free
// suggestions, the lamp at the nearest of 300 reachable directions 3° off, on the bunny as
// `relume bench --only guide --lamp hand --scene bunny` runs it. Its control PSNR at 10, 15 and 20
// photos must beat the median of 5 random orders and the uniform order of the same directions
// (measured: 29.27 / 33.43 / 34.63 dB against 24.21 / 31.79 / 33.74 random median and
// 26.09 / 33.20 / 33.55 uniform; the suggestions the lamp followed before this issue gave
// 24.79 / 26.22 / 26.50, the lamp landing a median 35.8° from them). On the dragon the same loop
// beats both at 10 and 15 photos but not the uniform order at 20 (`relume bench`, docs/method.md "Next light").
namespace relume {

TEST(GuideExperiment, HandHeldLoopBeatsRandomAndUniformOrdersOnTheBunny) {
    test::TempDir dir;
    auto r = runBunnyDome(dir, "bun_zipper_res2.ply", [](lab::GuideExperimentSpec& spec) {
        spec.lamp = lab::GuideExperimentSpec::Lamp::HandHeld;
        spec.domeLights = 300;
        spec.maxPhotos = 20;
        spec.checkpoints = {10, 15, 20};
        spec.allLights = false;
    });
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->lamp, "hand-held");
    EXPECT_LT(r->medianLampOffsetDeg, 8.0) << "the lamp follows the suggestions";
    for (int photos : {10, 15, 20}) {
        const double hand = r->psnrAt("hand-held", photos);
        std::cout << photos << " photos: hand-held " << hand << " dB, random median " << r->psnrAt("random median", photos)
                  << ", uniform " << r->psnrAt("uniform", photos) << "\n";
        EXPECT_GT(hand, r->psnrAt("random median", photos)) << photos << " photos";
        EXPECT_GT(hand, r->psnrAt("uniform", photos)) << photos << " photos";
    }
    // The plot draws the loop's curve in the guided order's red, with the others.
    ASSERT_TRUE(lab::writeGuidePlot(dir / "hand.png", *r));
    const cv::Mat plot = cv::imread((dir / "hand.png").string());  // BGR
    ASSERT_FALSE(plot.empty());
    int red = 0;
    for (int y = 0; y < plot.rows; ++y)
        for (int x = 0; x < plot.cols; ++x) {
            const auto& p = plot.at<cv::Vec3b>(y, x);
            red += p[2] > 200 && p[1] < 80 && p[0] < 80;
        }
    EXPECT_GT(red, 200) << "the hand-held curve is not drawn";
}

}  // namespace relume
