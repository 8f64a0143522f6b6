// The flows a team follows on site, in their order, against known truth: a synthetic acquisition of
// the bunny with a chrome sphere in the frame, whose camera and lights are known.
//   - a view made from a photo, lights from the sphere, then point pairs (+ mutual information);
//   - the same with the photos added after the alignment;
//   - .lp lights on a view whose camera the alignment refines, or a camera import corrects.
// Where the flow finds the true camera (exact picks solved by PnP, the true camera imported), its
// control PSNR must come within 0.2 dB of the same photos with the true camera given up front.
// Where the mutual-information refinement places it (a few tenths of a pixel to pixels off, which
// on this textured bunny costs decibels of its own), within 0.2 dB of the same photos with that
// final camera given up front: the order of the steps must not matter, only the camera.
#include <gtest/gtest.h>

#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

#include "align/reprojection.h"
#include "cli_run.h"
#include "io/camera_json.h"
#include "io/mesh_io.h"
#include "io/point_pairs.h"
#include "model/light.h"
#include "pipeline/alignment.h"
#include "raster/views.h"
#include "support/test_support.h"
#include "synth/acquisition.h"
#include "synth/materials.h"

using namespace relume;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using test::relumeJson;
using test::runRelume;

// Within this of the true-camera run (the figure).
constexpr double kFlowToleranceDb = 0.2;

struct FlowScene {
    test::TempDir dir{"relume-flows"};
    fs::path meshFile = test::samplePath("meshes/bunny/bun_zipper_res2.ply");
    model::Mesh mesh;
    synth::AcquisitionFiles files;
    fs::path pairs, perturbed;
    double focal = 0;  // what the operator types: 3 % off the true focal, as from EXIF

    FlowScene() {
        auto loaded = io::loadMesh(meshFile);
        EXPECT_TRUE(loaded);
        mesh = loaded->mesh;
        synth::AcquisitionSpec spec;
        spec.width = 480;
        spec.height = 360;
        spec.fitLights = 24;
        spec.controlLights = 6;
        spec.minElevationDeg = 20;
        auto written = synth::writeAcquisition(dir / "acq", mesh, synth::LambertGgxMaterial::procedural(mesh), spec);
        EXPECT_TRUE(written) << written.error().message;
        files = *written;
        focal = 0.97 * files.view.fx;
        // Twelve picked pairs: vertices spread over the bunny, at their true image positions.
        io::PointPairsFile picked;
        const std::vector<bool> seen = raster::seenVertices(mesh, files.view, 1024, 2);
        for (std::size_t i = 0; i < mesh.vertexCount() && picked.pairs.size() < 12; i += mesh.vertexCount() / 40)
            if (seen[i]) picked.pairs.push_back({*files.view.project(mesh.positions[i].cast<double>()), std::nullopt, i});
        pairs = dir / "pairs.json";
        EXPECT_TRUE(io::writePointPairs(pairs, picked));
        // A camera from another tool, off as in the alignment issue (2°, 2 % of the distance, 3 % focal).
        std::mt19937 rng(5);
        perturbed = dir / "perturbed.json";
        EXPECT_TRUE(io::writeCameraFile(
            perturbed, pipeline::perturbCamera(files.view, {}, pipeline::sceneDistance(mesh, files.view), rng)));
    }
    std::vector<std::string> photos(bool control) const {
        std::vector<std::string> out;
        for (const auto& p : control ? files.controlPhotos : files.fitPhotos) out.push_back(p.string());
        return out;
    }
};

FlowScene& scene() {
    static FlowScene s;
    return s;
}

void run(const std::vector<std::string>& args) {
    const auto r = runRelume(args);
    ASSERT_EQ(r.exitCode, 0) << args[0] << " " << args[1] << ": " << r.err << r.out;
}

void addPhotos(const std::string& project, bool control, const std::vector<std::string>& lights) {
    std::vector<std::string> args = {"add-photo", project, "--view", "front"};
    const auto& s = scene();
    for (const auto& p : s.photos(control)) args.push_back(p);
    if (control) args.push_back("--control");
    args.insert(args.end(), lights.begin(), lights.end());
    run(args);
}

double controlPsnr(const std::string& project) {
    run({"fit", project});
    const auto j = relumeJson({"validate", project, "--json"});
    return j.value("mean_psnr_srgb", 0.0);
}

// The view's camera as the project has it, against the truth: mean vertex distance in pixels.
double cameraErrorPx(const std::string& project) {
    const auto j = json::parse(test::readText(fs::path(project) / "project.json"));
    auto camera = io::cameraFromJson(j["views"][0]["camera"]);
    EXPECT_TRUE(camera);
    return align::reprojectionDistance(scene().mesh, scene().files.view, *camera).mean;
}

std::string newProject(const std::string& name) {
    const std::string p = (scene().dir / name).string();
    run({"new", p, "--mesh", scene().meshFile.string()});
    return p;
}

// The same photos and light source in a new project whose view has `camera` up front.
double upFrontPsnr(const std::string& name, const fs::path& camera, const std::vector<std::string>& lights) {
    const std::string p = newProject(name);
    run({"add-view", p, "--camera", camera.string(), "--name", "front"});
    addPhotos(p, false, lights);
    addPhotos(p, true, lights);
    return controlPsnr(p);
}

double trueCameraPsnr(bool lp) {
    static std::map<bool, double> done;
    if (!done.contains(lp)) {
        const auto& s = scene();
        done[lp] = upFrontPsnr(lp ? "truth-lp.relume" : "truth.relume", s.files.camera,
                               lp ? std::vector<std::string>{"--lp", s.files.lights.string()} : std::vector<std::string>{});
    }
    return done[lp];
}

// The flow's final camera given up front to the same photos.
double finalCameraPsnr(const std::string& project, const std::string& name, const std::vector<std::string>& lights) {
    const fs::path camera = scene().dir / (name + ".json");
    run({"camera", "export", project, "--view", "front", "--format", "json", "--out", camera.string()});
    return upFrontPsnr(name + ".relume", camera, lights);
}

void alignByPoints(const std::string& project, bool refine) {
    run({"align", project, "--view", "front", "--points", scene().pairs.string(), "--estimate-focal", "--refine",
         refine ? "mi" : "none"});
}

// The photos' world lights, by file name.
std::map<std::string, Eigen::Vector3d> worldLights(const std::string& project) {
    std::map<std::string, Eigen::Vector3d> out;
    for (const auto& ph : relumeJson({"info", project, "--json"})["photos"])
        if (!ph["light_world"].is_null())
            out[ph["file"]] = Eigen::Vector3d(ph["light_world"][0], ph["light_world"][1], ph["light_world"][2]);
    return out;
}

// The largest angle between the photos' world lights and those of `reference` (degrees), or, with
// no reference, the lights the photos were rendered with (lights.lp at the true camera).
double worstLightErrorDeg(const std::string& project, const std::string& reference = "") {
    const auto& s = scene();
    std::map<std::string, Eigen::Vector3d> truth = reference.empty() ? std::map<std::string, Eigen::Vector3d>{}
                                                                     : worldLights(reference);
    if (reference.empty()) {
        const std::string lpText = test::readText(s.files.lights);
        for (const auto& [file, world] : worldLights(project)) {
            std::istringstream line(lpText.substr(lpText.find(file) + file.size()));
            Eigen::Vector3d lp;
            line >> lp.x() >> lp.y() >> lp.z();
            truth[file] = model::lpToWorld(lp.normalized(), s.files.view);
        }
    }
    double worst = 0;
    for (const auto& [file, world] : worldLights(project)) {
        EXPECT_TRUE(truth.contains(file)) << file;
        worst = std::max(worst, std::acos(std::min(1.0, truth[file].dot(world))) * 180 / M_PI);
    }
    return worst;
}

}  // namespace

TEST(CliFlows, ViewFromAPhotoThenSphereLightsThenPointPairs) {
    const auto& s = scene();
    const std::string p = newProject("from-photo.relume");
    run({"add-view", p, "--from-photo", s.files.fitPhotos[0].string(), "--focal", std::to_string(s.focal), "--name",
         "front"});
    addPhotos(p, false, {});
    addPhotos(p, true, {});
    // Before the alignment the view cannot feed the fit or a suggestion, and says how to place it.
    const auto early = runRelume({"fit", p});
    EXPECT_EQ(early.exitCode, 1);
    EXPECT_NE(early.err.find("relume align " + p + " --view front"), std::string::npos) << early.err;
    const auto suggest = runRelume({"suggest", p, "--view", "front"});
    EXPECT_EQ(suggest.exitCode, 1);
    EXPECT_NE(suggest.err.find("not aligned"), std::string::npos) << suggest.err;
    const auto validate = runRelume({"validate", p});
    EXPECT_EQ(validate.exitCode, 1);
    EXPECT_NE(validate.err.find("not aligned"), std::string::npos) << validate.err;
    // Another view, placed but without photos: its suggestions are not held up by the first's.
    run({"add-view", p, "--camera", s.files.camera.string(), "--name", "side"});
    const auto side = runRelume({"suggest", p, "--view", "side"});
    EXPECT_EQ(side.exitCode, 0) << side.err;
    EXPECT_NE(side.err.find("first set"), std::string::npos) << side.err;

    // The picks found the camera (and its focal): the lights turned with it, and were read again
    // through the new focal.
    alignByPoints(p, false);
    EXPECT_LT(cameraErrorPx(p), 0.01);
    const double truth = trueCameraPsnr(false);
    EXPECT_LT(worstLightErrorDeg(p, (scene().dir / "truth.relume").string()), 0.01)
        << "a light did not follow the camera (or its focal) to where the true camera up front puts it";
    EXPECT_LT(worstLightErrorDeg(p), 2.0) << "the sphere's own error, 25 px in radius";
    const double exact = controlPsnr(p);
    // The mutual-information refinement moves the camera again; the lights follow again.
    alignByPoints(p, true);
    const double refinedPx = cameraErrorPx(p), refined = controlPsnr(p);
    const double upFront = finalCameraPsnr(p, "from-photo-final", {});
    std::cout << "view from a photo, sphere lights, then point pairs: " << exact << " dB (true camera up front " << truth
              << " dB); refined by MI to " << refinedPx << " px off: " << refined << " dB (that camera up front "
              << upFront << " dB)\n";
    EXPECT_NEAR(exact, truth, kFlowToleranceDb);
    EXPECT_NEAR(refined, upFront, kFlowToleranceDb);
    EXPECT_LT(refinedPx, 3.0);
}

TEST(CliFlows, PhotosAddedAfterTheAlignment) {
    const auto& s = scene();
    for (const bool refine : {false, true}) {
        const std::string name = refine ? "aligned-first-mi" : "aligned-first";
        const std::string p = newProject(name + ".relume");
        run({"add-view", p, "--from-photo", s.files.fitPhotos[0].string(), "--focal", std::to_string(s.focal), "--name",
             "front"});
        run({"add-photo", p, "--view", "front", s.files.fitPhotos[0].string()});  // the one the alignment reads
        alignByPoints(p, refine);
        std::vector<std::string> rest = {"add-photo", p, "--view", "front"};
        for (std::size_t i = 1; i < s.files.fitPhotos.size(); ++i) rest.push_back(s.files.fitPhotos[i].string());
        run(rest);
        addPhotos(p, true, {});
        const double psnr = controlPsnr(p);
        const double reference = refine ? finalCameraPsnr(p, name + "-final", {}) : trueCameraPsnr(false);
        std::cout << "photos added after the alignment" << (refine ? " (MI refined, " : " (point pairs, ") << cameraErrorPx(p)
                  << " px off): " << psnr << " dB; " << (refine ? "that camera" : "the true camera") << " up front "
                  << reference << " dB\n";
        EXPECT_NEAR(psnr, reference, kFlowToleranceDb) << name;
    }
}

TEST(CliFlows, LpLightsOnACameraTheAlignmentRefines) {
    const auto& s = scene();
    const std::string p = newProject("lp-refined.relume");
    run({"add-view", p, "--camera", s.perturbed.string(), "--name", "front"});
    const std::vector<std::string> lp = {"--lp", s.files.lights.string()};
    addPhotos(p, false, lp);
    addPhotos(p, true, lp);
    const auto before = relumeJson({"info", p, "--json"});
    ASSERT_GT(cameraErrorPx(p), 5.0);
    run({"align", p, "--view", "front"});
    const double refinedPx = cameraErrorPx(p);
    EXPECT_LT(refinedPx, 3.0);
    // The .lp values stay what the file says, in the view's frame.
    const auto after = relumeJson({"info", p, "--json"});
    for (std::size_t i = 0; i < after["photos"].size(); ++i)
        for (int k = 0; k < 3; ++k)
            EXPECT_NEAR(after["photos"][i]["light_lp"][k].get<double>(), before["photos"][i]["light_lp"][k].get<double>(),
                        1e-12);
    const double refined = controlPsnr(p), upFront = finalCameraPsnr(p, "lp-refined-final", lp);
    // The true camera imported over it: the lights follow to the truth.
    run({"camera", "import", s.files.camera.string(), "--format", "json", "--project", p, "--view", "front"});
    EXPECT_LT(worstLightErrorDeg(p), 1e-6);
    const double imported = controlPsnr(p), truth = trueCameraPsnr(true);
    std::cout << ".lp lights, camera refined by MI to " << refinedPx << " px off: " << refined
              << " dB (that camera up front " << upFront << " dB); the true camera imported: " << imported
              << " dB (up front " << truth << " dB)\n";
    EXPECT_NEAR(refined, upFront, kFlowToleranceDb);
    EXPECT_NEAR(imported, truth, kFlowToleranceDb);
}
