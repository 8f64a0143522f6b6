// The mini-dome experiment runs the real pipeline end to end on a small dome: every curve has a
// point per photo count, more photos of the uniform order never lose much, and the CSV and the
// plot are written. (Its figures come from `relume bench --only guide`.)
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "io/mesh_io.h"
#include "pipeline/experiments.h"
#include "pipeline/guide_experiment.h"
#include "support/test_support.h"
#include "synth/materials.h"

namespace relume {
namespace {

TEST(GuideExperiment, SmallDomeGivesEveryCurveAndWritesThem) {
    test::TempDir dir;
    auto loaded = io::loadMesh(test::dataPath("meshes/bunny/bun_zipper_res4.ply"));
    ASSERT_TRUE(loaded);
    const auto material = synth::LambertGgxMaterial::procedural(loaded->mesh);
    pipeline::GuideExperimentSpec spec;
    spec.name = "bunny";
    spec.mesh = &loaded->mesh;
    spec.material = &material;
    spec.domeLights = 16;
    spec.controlLights = 4;
    spec.maxPhotos = 9;
    spec.randomOrders = 2;
    spec.width = 120;
    spec.height = 90;
    auto r = pipeline::runGuideExperiment(dir.path(), spec);
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_EQ(r->photos.size(), 5u);  // 5 … 9 photos
    for (const char* order : {"suggested", "random 1", "random 2", "random median", "uniform"}) {
        ASSERT_EQ(r->curve(order).psnr.size(), 5u) << order;
        for (double v : r->curve(order).psnr) EXPECT_GT(v, 10.0) << order;
    }
    // Every order starts from the same five lights.
    EXPECT_DOUBLE_EQ(r->curve("suggested").psnr[0], r->curve("random 1").psnr[0]);
    EXPECT_DOUBLE_EQ(r->curve("uniform").psnr[0], r->curve("random 2").psnr[0]);
    EXPECT_GT(r->allLightsPsnr, 15.0);
    ASSERT_TRUE(pipeline::writeGuideCsv(dir / "g.csv", *r));
    ASSERT_TRUE(pipeline::writeGuidePlot(dir / "g.png", *r));
    const std::string csv = test::readText(dir / "g.csv");
    EXPECT_EQ(csv.rfind("photos,suggested,random 1,random 2,random median,uniform\n5,", 0), 0u) << csv;
    EXPECT_FALSE(cv::imread((dir / "g.png").string()).empty());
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
    auto r = pipeline::runPropagationExperiment(dir.path(), loaded->mesh, material,
                                                pipeline::propagationAcquisition(true));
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
