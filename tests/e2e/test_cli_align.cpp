// `relume align` end to end: a synthetic photo of the bunny (the project's renderer) whose true
// camera is known; starts from point pairs and from a perturbed camera; the bad inputs of the
// issue each leave the project as it was.
#include <gtest/gtest.h>

#include <algorithm>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "align/reprojection.h"
#include "io/camera_json.h"
#include "io/mesh_io.h"
#include "io/point_pairs.h"
#include "pipeline/alignment.h"
#include "cli_run.h"
#include "support/test_support.h"
#include "synth/acquisition.h"
#include "synth/materials.h"

using namespace relume;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using test::runRelume;

// A project of the bunny with one view whose camera is the true one perturbed as in the issue
// (2°, 2 % of the distance, 3 % focal), holding one photo rendered with the true camera.
struct BunnyAlignProject {
    test::TempDir dir{"relume-cli-align"};
    fs::path project = dir / "bunny.relume";
    model::Mesh mesh;
    model::Camera truth, start;
    fs::path photo;

    BunnyAlignProject() {
        const fs::path meshFile = test::dataPath("meshes/bunny/bun_zipper_res4.ply");
        auto loaded = io::loadMesh(meshFile);
        EXPECT_TRUE(loaded);
        mesh = loaded->mesh;
        synth::AcquisitionSpec spec;
        spec.width = 480;
        spec.height = 360;
        spec.fitLights = 1;
        spec.controlLights = 0;
        spec.chromeSphere = false;
        spec.minElevationDeg = 80;
        spec.maxElevationDeg = 85;
        auto files = synth::writeAcquisition(dir / "acq", mesh, synth::LambertGgxMaterial::procedural(mesh), spec);
        EXPECT_TRUE(files);
        truth = files->view;
        photo = files->fitPhotos.front();
        std::mt19937 rng(3);
        start = pipeline::perturbCamera(truth, {}, pipeline::sceneDistance(mesh, truth), rng);
        EXPECT_TRUE(io::writeCameraFile(dir / "start.json", start));
        EXPECT_EQ(runRelume({"new", project.string(), "--mesh", meshFile.string()}).exitCode, 0);
        EXPECT_EQ(runRelume({"add-view", project.string(), "--camera", (dir / "start.json").string(), "--name", "front"}).exitCode, 0);
        auto added = runRelume({"add-photo", project.string(), "--view", "front", "--light", "0,0,1", photo.string()});
        EXPECT_EQ(added.exitCode, 0) << added.err;
    }
    model::Camera viewCamera() const {
        const auto j = json::parse(test::readText(project / "project.json"));
        auto c = io::cameraFromJson(j["views"][0]["camera"]);
        EXPECT_TRUE(c);
        return *c;
    }
    double errorPx() const { return align::reprojectionDistance(mesh, truth, viewCamera()).mean; }
};

void expectRefusedAndUnchanged(const BunnyAlignProject& p, const std::vector<std::string>& args, const std::string& text) {
    const auto before = test::snapshot(p.project);
    const auto r = runRelume(args);
    EXPECT_EQ(r.exitCode, 1) << r.out << r.err;
    EXPECT_NE(r.err.find("relume: error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(text), std::string::npos) << r.err;
    EXPECT_EQ(test::snapshot(p.project), before) << "the project changed";
}

}  // namespace

TEST(CliAlign, RefinesAPerturbedCameraToTheTrueOneAndWritesTheOverlay) {
    BunnyAlignProject p;
    const double before = p.errorPx();
    ASSERT_GT(before, 10);
    const fs::path overlay = p.dir / "overlay.png";
    auto r = runRelume({"align", p.project.string(), "--view", "front", "--levels", "120,240,480", "--overlay",
                     overlay.string(), "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto j = json::parse(r.out);
    EXPECT_EQ(j["start_from"], "view");
    EXPECT_TRUE(j["saved"].get<bool>());
    EXPECT_TRUE(j["refinement"]["converged"].get<bool>());
    EXPECT_GT(j["refinement"]["mi_after"].get<double>(), j["refinement"]["mi_before"].get<double>());
    EXPECT_EQ(j["refinement"]["levels"].size(), 3u);
    EXPECT_LT(p.errorPx(), 1.5) << "from " << before << " px";
    EXPECT_NEAR(j["total_change_px"].get<double>(), align::reprojectionDistance(p.mesh, p.start, p.viewCamera()).mean, 0.01);
    const cv::Mat image = cv::imread(overlay.string());
    ASSERT_FALSE(image.empty());
    EXPECT_EQ(image.cols, 480);
    const auto info = json::parse(runRelume({"info", p.project.string(), "--json"}).out);
    EXPECT_EQ(info["views"][0]["camera_source"], "mi refined");
}

TEST(CliAlign, SolvesPointPairsByPnpWithoutRefinement) {
    BunnyAlignProject p;
    io::PointPairsFile pairs;
    // Eight vertices spread over the bunny, seen in the photo, at their true image positions.
    for (std::size_t i = 0; i < p.mesh.positions.size() && pairs.pairs.size() < 8; i += p.mesh.positions.size() / 8) {
        const auto px = p.truth.project(p.mesh.positions[i].cast<double>());
        ASSERT_TRUE(px);
        pairs.pairs.push_back({*px, std::nullopt, i});
    }
    ASSERT_TRUE(io::writePointPairs(p.dir / "pairs.json", pairs));
    auto r = runRelume({"align", p.project.string(), "--view", "front", "--points", (p.dir / "pairs.json").string(),
                     "--estimate-focal", "--refine", "none", "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto j = json::parse(r.out);
    EXPECT_EQ(j["start_from"], "points");
    EXPECT_TRUE(j["pnp"]["focal_estimated"].get<bool>());
    EXPECT_LT(j["pnp"]["rms_px"].get<double>(), 0.5);
    EXPECT_TRUE(j["refinement"].is_null());
    EXPECT_LT(p.errorPx(), 0.5);
}

TEST(CliAlign, AViewFromAPhotoAloneIsPlacedByPointPairs) {
    BunnyAlignProject p;
    const std::string project = p.project.string();
    // No EXIF in the synthetic photo: the focal must be given.
    auto noExif = runRelume({"add-view", project, "--from-photo", p.photo.string(), "--name", "bare"});
    EXPECT_EQ(noExif.exitCode, 1);
    EXPECT_NE(noExif.err.find("no EXIF focal"), std::string::npos) << noExif.err;
    auto view = runRelume({"add-view", project, "--from-photo", p.photo.string(), "--focal", std::to_string(p.truth.fx * 0.9),
                           "--name", "bare"});
    ASSERT_EQ(view.exitCode, 0) << view.err;
    ASSERT_EQ(runRelume({"add-photo", project, "--view", "bare", "--light", "0,0,1", p.photo.string()}).exitCode, 0);
    io::PointPairsFile pairs;
    for (std::size_t i = 0; i < p.mesh.positions.size() && pairs.pairs.size() < 10; i += p.mesh.positions.size() / 10)
        pairs.pairs.push_back({*p.truth.project(p.mesh.positions[i].cast<double>()), std::nullopt, i});
    ASSERT_TRUE(io::writePointPairs(p.dir / "pairs.json", pairs));
    // The other view's camera is the perturbed start, so its photo must not be the reference.
    auto r = runRelume({"align", project, "--view", "bare", "--points", (p.dir / "pairs.json").string(), "--estimate-focal",
                        "--against", "geometry"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto j = json::parse(test::readText(p.project / "project.json"));
    auto camera = io::cameraFromJson(j["views"][1]["camera"]);
    ASSERT_TRUE(camera);
    EXPECT_LT(align::reprojectionDistance(p.mesh, p.truth, *camera).mean, 0.5);
    EXPECT_NEAR(camera->fx, p.truth.fx, 0.01 * p.truth.fx);
}

TEST(CliAlign, BadInputIsRefusedAndTheProjectKeepsItsCamera) {
    BunnyAlignProject p;
    const std::string project = p.project.string();
    // An unparseable start camera.
    test::writeText(p.dir / "broken.json", "{\"fx\": 1");
    expectRefusedAndUnchanged(p, {"align", project, "--view", "front", "--init", (p.dir / "broken.json").string()}, "--init");
    // A camera for another image size.
    model::Camera other = p.truth;
    other.width = 640;
    ASSERT_TRUE(io::writeCameraFile(p.dir / "other.json", other));
    expectRefusedAndUnchanged(p, {"align", project, "--view", "front", "--init", (p.dir / "other.json").string()}, "640×360");
    // A start from which the mesh is not in the photo at all (looking the other way).
    model::Camera away = p.truth;
    away.R = Eigen::Matrix3d(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY())) * p.truth.R;
    away.t = -away.R * p.truth.center();
    ASSERT_TRUE(io::writeCameraFile(p.dir / "away.json", away));
    expectRefusedAndUnchanged(p, {"align", project, "--view", "front", "--init", (p.dir / "away.json").string()},
                              "does not appear in the photo");
    // Degenerate picks: three pairs.
    io::PointPairsFile three;
    for (std::size_t i = 0; i < 3; ++i) three.pairs.push_back({Eigen::Vector2d(100.0 + 50 * i, 100), std::nullopt, i * 40});
    ASSERT_TRUE(io::writePointPairs(p.dir / "three.json", three));
    expectRefusedAndUnchanged(p, {"align", project, "--view", "front", "--points", (p.dir / "three.json").string()}, "pairs");
}

TEST(CliAlign, APhotoThatMatchesNothingIsNotConvergedAndKeepsTheCamera) {
    BunnyAlignProject p;
    // A second photo of the view that shows nothing: MI cannot improve on any camera.
    cv::Mat grey(360, 480, CV_8UC3, cv::Scalar(128, 128, 128));
    ASSERT_TRUE(cv::imwrite((p.dir / "blank.png").string(), grey));
    ASSERT_EQ(runRelume({"add-photo", p.project.string(), "--view", "front", "--light", "0,0,1", (p.dir / "blank.png").string()}).exitCode, 0);
    const auto info = json::parse(runRelume({"info", p.project.string(), "--json"}).out);
    const int blankId = info["photos"][1]["id"];
    expectRefusedAndUnchanged(p, {"align", p.project.string(), "--view", "front", "--photo", std::to_string(blankId), "--levels", "120,240"},
                              "not converged");
}

// Real photos of a facade: a view whose camera is photo 00003's photogrammetric camera perturbed
// as in the issue, beside two views at their photogrammetric cameras (00002, 00004). By default
// the view is refined against the other views' photos and comes back within the 2 px.
TEST(CliAlign, AgainstTheOtherViewsPhotosARealViewComesBackWithinTwoPixels) {
    test::TempDir dir("relume-cli-align-sceaux");
    const fs::path project = dir / "sceaux.relume";
    const fs::path meshFile = test::dataPath("sceaux/scene_mesh_refine.ply");
    auto loaded = io::loadMesh(meshFile);
    ASSERT_TRUE(loaded);
    ASSERT_EQ(runRelume({"new", project.string(), "--mesh", meshFile.string()}).exitCode, 0);
    const model::Camera truth = test::sceauxCamera(3);
    std::mt19937 rng(8);
    const model::Camera start = pipeline::perturbCamera(truth, {}, pipeline::sceneDistance(loaded->mesh, truth), rng);
    auto addView = [&](const std::string& name, const model::Camera& camera, const std::string& image) {
        ASSERT_TRUE(io::writeCameraFile(dir / (name + ".json"), camera));
        ASSERT_EQ(runRelume({"add-view", project.string(), "--camera", (dir / (name + ".json")).string(), "--name", name}).exitCode, 0);
        auto added = runRelume({"add-photo", project.string(), "--view", name, "--light", "0,0,1",
                                test::dataPath("sceaux/images/" + image).string()});
        ASSERT_EQ(added.exitCode, 0) << added.err;
    };
    addView("two", test::sceauxCamera(2), "00002.jpg");
    addView("three", start, "00003.jpg");
    addView("four", test::sceauxCamera(4), "00004.jpg");
    const double before = align::reprojectionDistance(loaded->mesh, truth, start).mean;
    ASSERT_GT(before, 20);

    auto r = runRelume({"align", project.string(), "--view", "three", "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto j = json::parse(r.out);
    EXPECT_EQ(j["refinement"]["against"], "photos");
    auto references = j["refinement"]["reference_photos"].get<std::vector<int>>();
    std::sort(references.begin(), references.end());
    EXPECT_EQ(references, (std::vector<int>{1, 3}));  // the photos of views two and four
    EXPECT_EQ(j["refinement"]["levels"].size(), 2u);
    EXPECT_TRUE(j["refinement"]["converged"].get<bool>());
    auto camera = io::cameraFromJson(json::parse(test::readText(project / "project.json"))["views"][1]["camera"]);
    ASSERT_TRUE(camera);
    EXPECT_LT(align::reprojectionDistance(loaded->mesh, truth, *camera).mean, 2.0) << "from " << before << " px";
}

TEST(CliAlign, AgainstPhotosWithoutAnotherAlignedViewIsRefused) {
    BunnyAlignProject p;
    expectRefusedAndUnchanged(p, {"align", p.project.string(), "--view", "front", "--against", "photos"},
                              "no other view is aligned");
}

// A second view that sees the other side of the bunny lends a photo that textures little of the
// front: auto compares with the mesh's renders instead and says so; --against photos refuses.
TEST(CliAlign, PhotosThatSeeLittleOfTheViewAreNotUsed) {
    BunnyAlignProject p;
    const Eigen::Vector3d centre = model::bounds(p.mesh).center().cast<double>();
    const Eigen::Matrix3d turn(Eigen::AngleAxisd(M_PI, p.truth.R.row(1).transpose()));
    model::Camera back = p.truth;
    back.R = p.truth.R * turn.transpose();
    back.t = -back.R * (centre + turn * (p.truth.center() - centre));
    ASSERT_TRUE(io::writeCameraFile(p.dir / "back.json", back));
    ASSERT_EQ(runRelume({"add-view", p.project.string(), "--camera", (p.dir / "back.json").string(), "--name", "back"}).exitCode, 0);
    ASSERT_EQ(runRelume({"add-photo", p.project.string(), "--view", "back", "--light", "0,0,1", p.photo.string()}).exitCode, 0);

    expectRefusedAndUnchanged(p, {"align", p.project.string(), "--view", "front", "--against", "photos"},
                              "see only");
    auto r = runRelume({"align", p.project.string(), "--view", "front", "--levels", "120,240,480", "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto j = json::parse(r.out);
    EXPECT_EQ(j["refinement"]["against"], "geometry");
    ASSERT_EQ(j["refinement"]["notes"].size(), 1u);
    EXPECT_NE(j["refinement"]["notes"][0].get<std::string>().find("renders of the mesh instead"), std::string::npos);
    EXPECT_LT(p.errorPx(), 1.5);
}
