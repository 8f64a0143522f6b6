// `relume camera import|export` end to end: the hand-written example files of tests/data/cameras
// (the sceaux cameras of photos 00000.jpg and 00001.jpg) into JSON files and a project of the
// sceaux mesh, the --json document, exports re-read, and refusals that leave the project as it was.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "io/camera_formats.h"
#include "io/camera_json.h"
#include "cli_run.h"
#include "support/test_support.h"

using namespace relume;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kFiles = RELUME_CAMERA_FILES;

using test::runRelume;

using test::relumeJson;

model::Camera sceauxCamera(int image) { return test::sceauxCamera(image); }

void expectSameCamera(const model::Camera& a, const model::Camera& b, double tolerance = 1e-9) {
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    EXPECT_NEAR(a.fx, b.fx, tolerance);
    EXPECT_NEAR(a.fy, b.fy, tolerance);
    EXPECT_NEAR(a.cx, b.cx, tolerance);
    EXPECT_NEAR(a.cy, b.cy, tolerance);
    EXPECT_LT((a.R - b.R).cwiseAbs().maxCoeff(), tolerance);
    EXPECT_LT((a.center() - b.center()).cwiseAbs().maxCoeff(), tolerance);
}

// A project of the sceaux mesh with one view (the camera of photo 00000) holding photo 00001.
struct SceauxProject {
    test::TempDir dir{"relume-cli-camera"};
    fs::path project = dir / "sceaux.relume";
    SceauxProject() {
        EXPECT_TRUE(io::writeCameraFile(dir / "cam0.json", sceauxCamera(0)));
        EXPECT_EQ(runRelume({"new", project.string(), "--mesh", test::dataPath("sceaux/scene_mesh.ply").string()}).exitCode, 0);
        auto view = runRelume({"add-view", project.string(), "--camera", (dir / "cam0.json").string(), "--name", "facade"});
        EXPECT_EQ(view.exitCode, 0) << view.err;
        auto photo = runRelume({"add-photo", project.string(), "--view", "facade", "--light", "0,0,1",
                             test::dataPath("sceaux/images/00001.jpg").string()});
        EXPECT_EQ(photo.exitCode, 0) << photo.err;
    }
    model::Camera viewCamera() const {
        const auto j = json::parse(test::readText(project / "project.json"));
        auto c = io::cameraFromJson(j["views"][0]["camera"]);
        EXPECT_TRUE(c) << c.error().message;
        return c ? *c : model::Camera{};
    }
    std::string cameraSource() const {
        return json::parse(test::readText(project / "project.json"))["views"][0].value("camera_source", "");
    }
};

void expectRefused(const std::vector<std::string>& args, const fs::path& project, const std::string& needle) {
    const auto before = test::snapshot(project);
    const auto r = runRelume(args);
    EXPECT_EQ(r.exitCode, 1) << needle;
    EXPECT_EQ(r.err.rfind("relume: error: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_EQ(test::snapshot(project), before) << "the project changed after: " << r.err;
}

}  // namespace

TEST(CameraCli, ImportToJsonFileAndStdout) {
    test::TempDir dir;
    const fs::path out = dir / "cam1.json";
    auto r = runRelume({"camera", "import", (kFiles / "colmap").string(), "--format", "colmap", "--image", "00001.jpg",
                     "--out", out.string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    auto cam = io::readCameraFile(out);
    ASSERT_TRUE(cam) << cam.error().message;
    expectSameCamera(*cam, sceauxCamera(1));

    // Without --out the camera JSON goes to stdout; Metashape labels match without the extension.
    auto piped = runRelume({"camera", "import", (kFiles / "sceaux_metashape.xml").string(), "--format", "metashape",
                         "--image", "images/00000.jpg"});
    ASSERT_EQ(piped.exitCode, 0) << piped.err;
    auto fromStdout = io::cameraFromJson(json::parse(piped.out));
    ASSERT_TRUE(fromStdout) << piped.out;
    expectSameCamera(*fromStdout, sceauxCamera(0));
}

TEST(CameraCli, JsonDocumentListsTheCameras) {
    auto j = relumeJson({"camera", "import", (kFiles / "metashape_distorted_chunk.xml").string(), "--format",
                         "metashape", "--json"});
    EXPECT_EQ(j["format"], "metashape");
    ASSERT_EQ(j["cameras"].size(), 2u);
    EXPECT_TRUE(j["picked"].is_null());  // --json alone only lists
    const auto& c = j["cameras"][1];
    EXPECT_EQ(c["image"], "00001.jpg");
    for (const char* key : {"width", "height", "fx", "fy", "cx", "cy", "dist", "R", "t", "centre"})
        EXPECT_TRUE(c.contains(key)) << key;
    EXPECT_EQ(c["width"], 2832);
    EXPECT_NEAR(c["dist"][2].get<double>(), -0.0003, 1e-15);  // OpenCV p1 = Metashape's P2
    const auto centre = sceauxCamera(1).center();
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(c["centre"][k].get<double>(), centre[k], 1e-9);
    ASSERT_EQ(j["notes"].size(), 1u);
    EXPECT_NE(j["notes"][0].get<std::string>().find("not aligned"), std::string::npos);

    auto picked = relumeJson({"camera", "import", (kFiles / "sceaux.mlp").string(), "--format", "mlp", "--image",
                              "00000.jpg", "--json"});
    EXPECT_EQ(picked["picked"]["image"], "00000.jpg");
}

TEST(CameraCli, ImportSetsTheViewCamera) {
    SceauxProject p;
    // The file holds two cameras; the view's first photo (00001.jpg) picks the second.
    auto j = relumeJson({"camera", "import", (kFiles / "sceaux.mlp").string(), "--format", "mlp", "--project",
                         p.project.string(), "--view", "facade", "--json"});
    EXPECT_EQ(j["picked"]["image"], "00001.jpg");
    EXPECT_EQ(j["view"], "facade");
    expectSameCamera(p.viewCamera(), sceauxCamera(1));
    EXPECT_EQ(p.cameraSource(), "imported (mlp)");

    auto back = runRelume({"camera", "import", (kFiles / "colmap" / "images.txt").string(), "--format", "colmap",
                        "--project", p.project.string(), "--view", "0", "--image", "00000.jpg"});
    ASSERT_EQ(back.exitCode, 0) << back.err;
    EXPECT_NE(back.out.find("view \"facade\""), std::string::npos) << back.out;
    expectSameCamera(p.viewCamera(), sceauxCamera(0));
}

TEST(CameraCli, ExportEveryFormatReadsBack) {
    SceauxProject p;
    for (const std::string format : {"json", "mlp", "colmap", "metashape"}) {
        SCOPED_TRACE(format);
        const fs::path out = format == "colmap" ? p.dir.path() : p.dir / ("view." + format);
        auto r = runRelume({"camera", "export", p.project.string(), "--view", "facade", "--format", format, "--out",
                         out.string()});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        auto cams = io::importCameras(out, *io::parseCameraFormat(format));
        ASSERT_TRUE(cams) << cams.error().message;
        ASSERT_EQ(cams->size(), 1u);
        if (format != "json") {
            EXPECT_EQ(cams->front().image, "00001.jpg");  // named after the view's photo
        }
        expectSameCamera(cams->front().camera, sceauxCamera(0));
    }
}

TEST(CameraCli, RefusalsLeaveTheProjectAsItWas) {
    SceauxProject p;
    // A camera for another image size (COLMAP model of 1416×1064 photos).
    fs::create_directories(p.dir / "small");
    test::writeText(p.dir / "small" / "cameras.txt", "1 PINHOLE 1416 1064 1492.6 1492.6 726.3 562.8\n");
    test::writeText(p.dir / "small" / "images.txt",
                    "1 1 0 0 0 0 0 5 1 00001.jpg\n\n");
    expectRefused({"camera", "import", (p.dir / "small").string(), "--format", "colmap", "--project", p.project.string(),
                   "--view", "facade"},
                  p.project, "1416×1064");
    expectRefused({"camera", "import", (kFiles / "sceaux.mlp").string(), "--format", "bundler", "--project",
                   p.project.string(), "--view", "facade"},
                  p.project, "unknown camera format");
    expectRefused({"camera", "import", (kFiles / "sceaux.mlp").string(), "--format", "mlp", "--project",
                   p.project.string(), "--view", "facade", "--image", "IMG_1.jpg"},
                  p.project, "00000.jpg, 00001.jpg");
    expectRefused({"camera", "import", (kFiles / "sceaux.mlp").string(), "--format", "colmap", "--project",
                   p.project.string(), "--view", "facade"},
                  p.project, "cameras.txt, images.txt or the folder");
    expectRefused({"camera", "import", (kFiles / "sceaux.mlp").string(), "--format", "mlp", "--project",
                   p.project.string(), "--view", "nope"},
                  p.project, "nope");
    test::writeText(p.dir / "cut.mlp", test::readText(kFiles / "sceaux.mlp").substr(0, 900));
    expectRefused({"camera", "import", (p.dir / "cut.mlp").string(), "--format", "mlp", "--project", p.project.string(),
                   "--view", "facade"},
                  p.project, "not a well-formed XML");
    expectRefused({"camera", "import", (kFiles / "sceaux.mlp").string(), "--format", "mlp", "--project",
                   p.project.string()},
                  p.project, "--project and --view go together");
    // Without a project: several cameras and no --image.
    auto r = runRelume({"camera", "import", (kFiles / "sceaux.mlp").string(), "--format", "mlp"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("--image"), std::string::npos) << r.err;
    // A view with lens distortion cannot become a MeshLab camera.
    auto distorted = sceauxCamera(0);
    distorted.dist[0] = -0.05;
    ASSERT_TRUE(io::writeCameraFile(p.dir / "distorted.json", distorted));
    ASSERT_EQ(runRelume({"camera", "import", (p.dir / "distorted.json").string(), "--format", "json", "--project",
                      p.project.string(), "--view", "facade"})
                  .exitCode,
              0);
    auto mlp = runRelume({"camera", "export", p.project.string(), "--view", "facade", "--format", "mlp", "--out",
                       (p.dir / "d.mlp").string()});
    EXPECT_EQ(mlp.exitCode, 1);
    EXPECT_NE(mlp.err.find("distortion"), std::string::npos) << mlp.err;
    EXPECT_FALSE(fs::exists(p.dir / "d.mlp"));
}
