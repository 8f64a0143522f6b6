// The foundation's accuracy figures, held to the thresholds, through the real pipeline
// (photos on disk, a project, projection, fit, validation against held-out control photos).
#include <gtest/gtest.h>

#include "io/mesh_io.h"
#include "lab/experiments.h"
#include "lab/rti_protocol.h"
#include "support/test_support.h"
#include "synth/shapes.h"

using namespace relume;

TEST(Accuracy, ExactCubicIsRecovered) {
    test::TempDir dir;
    const auto mesh = synth::makeIcosphere(4);
    const auto material = synth::CoefficientMaterial::smooth(mesh, model::ReflectanceModel::Cubic);
    lab::SyntheticExperiment e{"exact", &mesh, &material, {}};
    e.spec.width = e.spec.height = 768;
    e.spec.sixteenBit = true;
    e.spec.chromeSphere = false;
    e.spec.photo.analyticObject = synth::Sphere{Eigen::Vector3d::Zero(), 1.0};
    e.spec.minElevationDeg = 5;
    e.spec.fitLights = 30;
    e.spec.controlLights = 4;
    // The fit's exactness: every vertex from its own samples (a borrowed sample carries its
    // neighbour's slightly different coefficients).
    e.propagate = false;
    auto r = lab::runSyntheticExperiment(dir.path(), e, model::ReflectanceModel::Cubic);
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_GT(r->fitted, r->vertices / 3);
    EXPECT_LE(r->maxCoefficientError, 1e-3);
    EXPECT_GE(r->meanPsnrLinear, 45.0);
    EXPECT_GE(r->meanPsnrSrgb, 45.0);
}

TEST(Accuracy, CosCubicBeatsTheMeanColourOnLambertGgx) {
    test::TempDir dir;
    auto loaded = io::loadMesh(test::samplePath("meshes/bunny/bun_zipper_res2.ply"));
    ASSERT_TRUE(loaded);
    const auto material = synth::LambertGgxMaterial::procedural(loaded->mesh);
    lab::SyntheticExperiment e{"ggx", &loaded->mesh, &material, {}};
    e.spec.width = 400;
    e.spec.height = 300;
    e.spec.fitLights = 40;
    e.spec.controlLights = 4;
    auto cos = lab::runSyntheticExperiment(dir / "cos", e, model::ReflectanceModel::CosCubic);
    ASSERT_TRUE(cos) << cos.error().message;
    auto cubic = lab::runSyntheticExperiment(dir / "cubic", e, model::ReflectanceModel::Cubic);
    ASSERT_TRUE(cubic) << cubic.error().message;
    fit::FitOptions constant;
    constant.maxDegree = 0;
    auto mean = lab::runSyntheticExperiment(dir / "mean", e, model::ReflectanceModel::Cubic, constant);
    ASSERT_TRUE(mean) << mean.error().message;
    std::cout << "control PSNR (sRGB): cos-cubic " << cos->meanPsnrSrgb << ", cubic " << cubic->meanPsnrSrgb
              << ", mean colour " << mean->meanPsnrSrgb << " dB\n";
    EXPECT_GE(cos->meanPsnrSrgb, mean->meanPsnrSrgb + 3.0);
    EXPECT_GE(cubic->meanPsnrSrgb, mean->meanPsnrSrgb + 3.0);
    EXPECT_GT(cos->meanPsnrSrgb, cubic->meanPsnrSrgb);  // the default is the better model
    // `auto`, chosen without the control photos, is at least 3 dB above the paper's cubic.
    e.autoModel = true;
    auto chosen = lab::runSyntheticExperiment(dir / "auto", e, model::ReflectanceModel::Cubic);
    ASSERT_TRUE(chosen) << chosen.error().message;
    std::cout << "auto chose " << model::modelName(chosen->model) << "/" << model::domainName(chosen->domain) << ": "
              << chosen->meanPsnrSrgb << " dB\n";
    EXPECT_TRUE(chosen->automatic);
    EXPECT_GE(chosen->meanPsnrSrgb, cubic->meanPsnrSrgb + 3.0);
}

TEST(Accuracy, RealRtiSetWithAPhotometricRelief) {
    test::TempDir dir;
    auto cos = lab::runRtiExperiment(dir / "cos", test::dataPath("realrti/item3"), model::ReflectanceModel::CosCubic);
    ASSERT_TRUE(cos) << cos.error().message;
    auto cubic = lab::runRtiExperiment(dir / "cubic", test::dataPath("realrti/item3"), model::ReflectanceModel::Cubic);
    ASSERT_TRUE(cubic) << cubic.error().message;
    std::cout << "item3 control PSNR (sRGB): cos-cubic " << cos->meanPsnrSrgb << ", cubic " << cubic->meanPsnrSrgb << " dB\n";
    EXPECT_EQ(cos->controlPhotos, 9u);
    EXPECT_GT(cos->fitted, cos->vertices * 8 / 10);
    // Gold leaf and clipped highlights make item3 hard for a cubic in R·E (the basis models do
    // better: RtiProtocolAutoReachesRelightLab); the floor guards against regressions.
    EXPECT_GT(cos->meanPsnrSrgb, 21.0);
    EXPECT_GT(cos->meanPsnrSrgb, cubic->meanPsnrSrgb + 1.0);
}

TEST(Accuracy, RtiProtocolAutoReachesRelightLabsBestOnItem9) {
    // The protocol (lab/rti_protocol.h); RelightLab's best on item9 is its bilinear
    // basis at 24.34 dB, the paper's cubic is about 4 dB lower.
    test::TempDir dir;
    auto r = lab::runRtiProtocol(dir / "item9", test::dataPath("realrti/item9"),
                                      {{model::ReflectanceModel::Cubic, model::FitDomain::Linear}}, true);
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_EQ(r->candidates.size(), 2u);
    EXPECT_EQ(r->controlPhotos, 8u);
    const auto& cubic = r->candidates[0];
    const auto& chosen = r->candidates[1];
    std::cout << "item9, RTI protocol: cubic " << cubic.psnrSrgb << " dB, auto (" << model::modelName(chosen.model) << "/"
              << model::domainName(chosen.domain) << ") " << chosen.psnrSrgb << " dB\n";
    EXPECT_TRUE(chosen.automatic);
    EXPECT_LE(model::modelInfo(chosen.model).floats(), 27);
    EXPECT_GE(chosen.psnrSrgb, 24.34);
    EXPECT_GE(chosen.psnrSrgb, cubic.psnrSrgb + 3.0);
    EXPECT_EQ(chosen.unobserved, 0u);  // every pixel, borders included, has a model
}

TEST(Accuracy, TheLearnedBasisReachesRelightLabsDataDrivenBasesOnItems3And5) {
    // Where RelightLab's data-driven bases win (its RBF on item3's gold leaf, 27.11 dB; its
    // bilinear basis on item5, 31.73 dB) and no fixed basis here reaches them (hsh2 / srgb:
    // 23.58 and 29.52 dB), auto must choose the learned basis and reach them.
    const std::pair<const char*, double> sets[] = {{"item3", 27.11}, {"item5", 31.73}};
    for (const auto& [item, target] : sets) {
        test::TempDir dir;
        auto r = lab::runRtiProtocol(dir / item, test::dataPath(std::string("realrti/") + item),
                                          {{model::ReflectanceModel::Hsh2, model::FitDomain::Srgb}}, true);
        ASSERT_TRUE(r) << r.error().message;
        ASSERT_EQ(r->candidates.size(), 2u);
        const auto& hsh2 = r->candidates[0];
        const auto& chosen = r->candidates[1];
        std::cout << item << ", RTI protocol: hsh2/srgb " << hsh2.psnrSrgb << " dB, auto ("
                  << model::modelName(chosen.model) << "/" << model::domainName(chosen.domain) << ") "
                  << chosen.psnrSrgb << " dB, target " << target << " dB\n";
        EXPECT_EQ(chosen.model, model::ReflectanceModel::Learned) << item;
        EXPECT_GE(chosen.psnrSrgb, target) << item;
        EXPECT_GE(chosen.psnrSrgb, hsh2.psnrSrgb + 1.5) << item;
        EXPECT_EQ(chosen.unobserved, 0u) << item;
    }
}

TEST(Accuracy, TwoViewsPredictEachViewWithinOneDbOfThatViewAlone) {
    // View dependence: one model fitted on two viewpoints 30° apart predicts each view's control
    // photos within 1 dB of a model fitted on that view alone (both chosen by `auto`).
    test::TempDir dir;
    auto loaded = io::loadMesh(test::samplePath("meshes/bunny/bun_zipper_res2.ply"));
    ASSERT_TRUE(loaded);
    const auto material = synth::LambertGgxMaterial::procedural(loaded->mesh);
    synth::AcquisitionSpec a;
    a.width = 400;
    a.height = 300;
    a.fitLights = 30;
    a.controlLights = 4;
    a.chromeSphere = false;
    synth::AcquisitionSpec b = a;
    b.viewFrom = Eigen::Vector3d(std::sin(30 * M_PI / 180), 0, std::cos(30 * M_PI / 180));
    b.seed = 2;
    auto r = lab::runTwoViewExperiment(dir / "two", loaded->mesh, material, a, b);
    ASSERT_TRUE(r) << r.error().message;
    for (int v = 0; v < 2; ++v) {
        std::cout << "view " << v << ": both views (" << model::modelName(r->jointModel) << "/"
                  << model::domainName(r->jointDomain) << ") " << r->joint[v] << " dB, alone ("
                  << model::modelName(r->aloneModel[v]) << "/" << model::domainName(r->aloneDomain[v]) << ") "
                  << r->alone[v] << " dB\n";
        EXPECT_GT(r->alone[v], 25.0) << "view " << v;
        EXPECT_GE(r->joint[v], r->alone[v] - 1.0) << "view " << v;
    }
}
