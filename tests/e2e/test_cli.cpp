// The `relume` command line end to end: real files in, exit codes, one-line errors, --json
// documents (docs/json.md "JSON output") and output files checked.
#include <gtest/gtest.h>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <cstring>
#include <sstream>
#include <tiny_gltf.h>

#include "io/mesh_io.h"
#include "io/ply_export.h"
#include "cli_run.h"
#include "support/test_support.h"
#include "synth/acquisition.h"
#include "synth/shapes.h"

using namespace relume;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using test::runRelume;

using test::relumeJson;

// One acquisition shared by the tests of this file: a sphere, 12 fit + 3 control photos.
struct Acquisition {
    test::TempDir dir{"relume-cli"};
    test::SphereAcquisition files = test::writeSphereAcquisition(dir.path(), 4, 320, 240, 12, 3, true);
    fs::path mesh = files.mesh;
    std::vector<std::string> fitPhotos() const { return files.fitPhotoArgs(); }
};

Acquisition& acquisition() {
    static Acquisition a;
    return a;
}

// A project with the view added and the fit and control photos in.
fs::path makeProject(const std::string& name) {
    auto& a = acquisition();
    const fs::path p = a.dir / name;
    EXPECT_EQ(runRelume({"new", p.string(), "--mesh", a.mesh.string()}).exitCode, 0);
    EXPECT_EQ(runRelume({"add-view", p.string(), "--camera", a.files.camera.string(), "--name", "front"}).exitCode, 0);
    std::vector<std::string> args = {"add-photo", p.string(), "--view", "front", "--lp", a.files.lights.string()};
    for (const auto& f : a.fitPhotos()) args.push_back(f);
    EXPECT_EQ(runRelume(args).exitCode, 0);
    std::vector<std::string> control = {"add-photo", p.string(), "--view", "0", "--control", "--lp",
                                        a.files.lights.string()};
    for (const auto& f : a.files.controlPhotos) control.push_back(f.string());
    EXPECT_EQ(runRelume(control).exitCode, 0);
    return p;
}

void expectRefused(const std::vector<std::string>& args, const fs::path& project, const std::string& needle) {
    const auto before = test::snapshot(project);
    const auto r = runRelume(args);
    EXPECT_NE(r.exitCode, 0) << needle;
    EXPECT_EQ(r.err.rfind("relume: error: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_EQ(test::snapshot(project), before) << "the project changed after: " << r.err;
}

}  // namespace

TEST(Cli, FullSessionWithJson) {
    auto& a = acquisition();
    const std::string p = (a.dir / "full.relume").string();
    auto created = relumeJson({"new", p, "--mesh", a.mesh.string(), "--json"});
    EXPECT_EQ(created["mesh"]["vertices"], 2562);
    EXPECT_EQ(created["model"], "cos-cubic");
    auto view = relumeJson({"add-view", p, "--camera", a.files.camera.string(), "--name", "front", "--json"});
    EXPECT_EQ(view["view"], 0);
    std::vector<std::string> args = {"add-photo", p, "--view", "front", "--lp", a.files.lights.string(), "--json"};
    for (const auto& f : a.fitPhotos()) args.push_back(f);
    auto added = relumeJson(args);
    ASSERT_EQ(added["photos"].size(), 12u);
    EXPECT_EQ(added["photos"][0], 1);
    std::vector<std::string> control = {"add-photo", p, "--view", "front", "--control", "--lp", a.files.lights.string(), "--json"};
    for (const auto& f : a.files.controlPhotos) control.push_back(f.string());
    EXPECT_EQ(relumeJson(control)["photos"][0], 13);

    auto fit = relumeJson({"fit", p, "--json"});
    EXPECT_EQ(fit["model"], "cos-cubic");
    EXPECT_EQ(fit["photos_used"], 12);
    EXPECT_EQ(fit["photos_projected"], 12);
    EXPECT_GT(fit["fitted"].get<int>(), 800);
    EXPECT_EQ(fit["vertices"], 2562);
    ASSERT_EQ(fit["coverage"].size(), 1u);
    const auto& cov = fit["coverage"][0];
    EXPECT_EQ(cov["view"], "front");
    EXPECT_GT(cov["visible"].get<int>(), 800);
    EXPECT_EQ(cov["visible"].get<int>(),
              cov["fitted"].get<int>() + cov["under_determined"].get<int>() + cov["unobserved"].get<int>());
    EXPECT_GT(cov["median_gap_deg"].get<double>(), 0.0);
    EXPECT_LE(cov["median_gap_deg"].get<double>(), cov["p90_gap_deg"].get<double>());
    auto again = relumeJson({"fit", p, "--json"});
    EXPECT_EQ(again["photos_from_cache"], 12);  // derived data reused
    EXPECT_EQ(again["fitted"], fit["fitted"]);

    auto val = relumeJson({"validate", p, "--json"});
    ASSERT_EQ(val["photos"].size(), 3u);
    for (const auto& c : val["photos"]) {
        for (const char* key : {"photo", "file", "psnr_srgb", "psnr_linear", "rmse", "error_map"})
            EXPECT_TRUE(c.contains(key)) << key;
        EXPECT_TRUE(fs::exists(c["error_map"].get<std::string>()));
        EXPECT_GT(c["psnr_srgb"].get<double>(), 35.0);  // the material is exactly the model
    }
    EXPECT_TRUE(val.contains("mean_psnr_srgb") && val.contains("mean_psnr_linear") && val.contains("mean_rmse"));

    const fs::path ply = a.dir / "full.ply";
    auto exported = relumeJson({"export", p, "--ply", ply.string(), "--json"});
    EXPECT_EQ(exported["vertices"], 2562);
    const std::string bytes = test::readText(ply);
    const auto headerEnd = bytes.find("end_header\n") + 11;
    const std::string header = bytes.substr(0, headerEnd);
    for (const char* line : {"format binary_little_endian 1.0", "comment relume model cos-cubic", "property float relume_r0",
                             "property float relume_b3", "property uchar relume_state", "property ushort relume_samples",
                             "property ushort relume_borrowed", "property list uchar int vertex_indices"})
        EXPECT_NE(header.find(line), std::string::npos) << line;
    EXPECT_EQ(bytes.size(), headerEnd + 2562 * (18 * 4 + 5) + 5120 * 13);
    OpenMesh::TriMesh_ArrayKernelT<> om;  // a generic PLY reader takes it
    ASSERT_TRUE(OpenMesh::IO::read_mesh(om, ply.string()));
    EXPECT_EQ(om.n_vertices(), 2562u);

    // The same model as binary glTF, read back by tinygltf: the PLY's coefficients in the custom
    // attributes, four floats each, the model named in the asset's extras.
    const fs::path glb = a.dir / "full.glb";
    auto gltfExported = relumeJson({"export", p, "--gltf", glb.string(), "--json"});
    EXPECT_TRUE(gltfExported["ply"].is_null());
    EXPECT_EQ(gltfExported["gltf"], glb.string());
    tinygltf::Model gltf;
    std::string gltfError, gltfWarning;
    ASSERT_TRUE(tinygltf::TinyGLTF().LoadBinaryFromFile(&gltf, &gltfError, &gltfWarning, glb.string())) << gltfError;
    ASSERT_EQ(gltf.meshes.size(), 1u);
    const auto& primitive = gltf.meshes[0].primitives.at(0);
    for (const char* name : {"POSITION", "NORMAL", "COLOR_0", "_RELUME_COEFFS_0", "_RELUME_COEFFS_2", "_RELUME_STATE",
                             "_RELUME_SAMPLES", "_RELUME_BORROWED"})
        EXPECT_TRUE(primitive.attributes.count(name)) << name;
    EXPECT_FALSE(primitive.attributes.count("_RELUME_COEFFS_3"));  // 12 floats: three VEC4s
    EXPECT_FALSE(primitive.attributes.count("_RELUME_TANGENT"));   // the polynomial models need no frame
    EXPECT_EQ(gltf.accessors[static_cast<std::size_t>(primitive.indices)].count, 5120u * 3);
    const auto& extras = gltf.asset.extras.Get("relume");
    EXPECT_EQ(extras.Get("model").Get<std::string>(), "cos-cubic");
    EXPECT_EQ(extras.Get("coefficients").ArrayLen(), 12u);
    EXPECT_EQ(extras.Get("coefficients").Get(11).Get<std::string>(), "relume_b3");
    auto attribute = [&](const char* name, std::size_t vertex, int component, int components) {
        const auto& acc = gltf.accessors[static_cast<std::size_t>(primitive.attributes.at(name))];
        EXPECT_EQ(acc.count, 2562u);
        const auto& bytesView = gltf.bufferViews[static_cast<std::size_t>(acc.bufferView)];
        float value;
        std::memcpy(&value, gltf.buffers[0].data.data() + bytesView.byteOffset + acc.byteOffset +
                                (vertex * components + component) * sizeof(float), sizeof(float));
        return value;
    };
    for (std::size_t v : {0u, 700u, 2561u}) {
        const std::size_t record = headerEnd + v * (18 * 4 + 5);
        for (int k = 0; k < 12; ++k) {
            float fromPly;
            std::memcpy(&fromPly, bytes.data() + record + (6 + k) * 4, sizeof(float));
            const std::string pack = "_RELUME_COEFFS_" + std::to_string(k / 4);
            EXPECT_EQ(attribute(pack.c_str(), v, k % 4, 4), fromPly) << "vertex " << v << " coefficient " << k;
        }
        EXPECT_EQ(attribute("_RELUME_STATE", v, 0, 1), static_cast<float>(static_cast<std::uint8_t>(bytes[record + 18 * 4])));
    }

    const fs::path png = a.dir / "relit.png";
    auto rendered = relumeJson({"render", p, "--view", "front", "--light", "0.2,0.3,0.9", "--out", png.string(), "--json"});
    EXPECT_GT(rendered["object_pixels"].get<int>(), 5000);
    EXPECT_GT(rendered["modelled_pixels"].get<int>(), 4000);
    cv::Mat img = cv::imread(png.string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(img.type(), CV_8UC4);
    EXPECT_EQ(img.at<cv::Vec4b>(0, 0)[3], 0);
    EXPECT_EQ(img.at<cv::Vec4b>(120, 160)[3], 255);  // the middle of the object
    auto byCamera = runRelume({"render", p, "--camera", a.files.camera.string(), "--light", "0,0,1", "--out",
                            (a.dir / "cam.png").string()});
    EXPECT_EQ(byCamera.exitCode, 0) << byCamera.err;

    auto info = relumeJson({"info", p, "--json"});
    EXPECT_EQ(info["photos"].size(), 15u);
    EXPECT_EQ(info["photos"][14]["role"], "control");
    EXPECT_EQ(info["photos"][0]["status"], "projected");
    EXPECT_NEAR(info["photos"][0]["light_lp"][2].get<double>() * info["photos"][0]["light_lp"][2].get<double>() +
                    info["photos"][0]["light_lp"][0].get<double>() * info["photos"][0]["light_lp"][0].get<double>() +
                    info["photos"][0]["light_lp"][1].get<double>() * info["photos"][0]["light_lp"][1].get<double>(),
                1.0, 1e-9);

    // Switching the model is recorded and used.
    auto cubic = relumeJson({"fit", p, "--model", "cubic", "--json"});
    EXPECT_EQ(cubic["model"], "cubic");
    EXPECT_NE(test::readText(fs::path(p) / "project.json").find("\"model\": \"cubic\""), std::string::npos);
}

TEST(Cli, BadInputGivesOneClearLineAndChangesNothing) {
    auto& a = acquisition();
    const fs::path p = makeProject("bad.relume");
    const std::string ps = p.string();
    const std::string photo = a.files.fitPhotos[0].string();
    expectRefused({"add-photo", ps, "--view", "front", (a.dir / "nope.jpg").string(), "--light", "0,0,1"}, p, "nope.jpg");
    expectRefused({"add-photo", ps, "--view", "front", photo, "--light", "0,0,0"}, p, "zero length");
    expectRefused({"add-photo", ps, "--view", "front", photo, "--light", "0,nan,1"}, p, "--light");
    expectRefused({"add-photo", ps, "--view", "front", photo, "--light", "1,2"}, p, "--light");
    expectRefused({"add-photo", ps, "--view", "side", photo, "--light", "0,0,1"}, p, "no view \"side\"");
    cv::Mat wrong(50, 60, CV_8UC3, cv::Scalar(90, 90, 90));
    cv::imwrite((a.dir / "wrong.png").string(), wrong);
    expectRefused({"add-photo", ps, "--view", "front", (a.dir / "wrong.png").string(), "--light", "0,0,1"}, p, "60×50");
    const std::string jpegBytes = [] {
        std::vector<uchar> buf;
        cv::Mat m(240, 320, CV_8UC3, cv::Scalar(50, 60, 70));
        cv::imencode(".jpg", m, buf);
        return std::string(buf.begin(), buf.end());
    }();
    test::writeText(a.dir / "cut.jpg", jpegBytes.substr(0, jpegBytes.size() / 2));
    expectRefused({"add-photo", ps, "--view", "front", (a.dir / "cut.jpg").string(), "--light", "0,0,1"}, p, "truncated");
    test::writeText(a.dir / "other.lp", "1\nsomething_else.png 0 0 1\n");
    expectRefused({"add-photo", ps, "--view", "front", photo, "--lp", (a.dir / "other.lp").string()}, p, "not listed");
    test::writeText(a.dir / "broken.json", "{\"width\": 200,");
    expectRefused({"add-view", ps, "--camera", (a.dir / "broken.json").string()}, p, "not valid JSON");
    expectRefused({"add-view", ps, "--camera", (a.dir / "absent.json").string()}, p, "file not found");

    // Meshes: missing, truncated, NaN, no faces — nothing is created.
    const fs::path fresh = a.dir / "fresh.relume";
    expectRefused({"new", fresh.string(), "--mesh", (a.dir / "absent.ply").string()}, fresh, "file not found");
    const std::string ply = test::readText(a.mesh);
    test::writeText(a.dir / "cut.ply", ply.substr(0, ply.size() / 2));
    expectRefused({"new", fresh.string(), "--mesh", (a.dir / "cut.ply").string()}, fresh, "cut.ply");
    auto withNan = synth::makeIcosphere(1);
    withNan.positions[3].y() = std::nanf("");
    ASSERT_TRUE(io::writeMeshPly(a.dir / "nan.ply", withNan));
    expectRefused({"new", fresh.string(), "--mesh", (a.dir / "nan.ply").string()}, fresh, "non-finite");
    test::writeText(a.dir / "nofaces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    expectRefused({"new", fresh.string(), "--mesh", (a.dir / "nofaces.obj").string()}, fresh, "no faces");
    EXPECT_FALSE(fs::exists(fresh));

    // A project from a newer Relume, and a corrupt manifest.
    std::string manifest = test::readText(p / "project.json");
    const auto at = manifest.find("\"schema\": 2");
    ASSERT_NE(at, std::string::npos);
    manifest.replace(at, 11, "\"schema\": 99");
    test::writeText(p / "project.json", manifest);
    expectRefused({"fit", ps}, p, "newer Relume");
    test::writeText(p / "project.json", manifest.substr(0, 40));
    expectRefused({"info", ps}, p, "corrupt or truncated");
}

TEST(Cli, ReadOnlyProjectIsReportedAndUntouched) {
    auto& a = acquisition();
    const fs::path mount = a.dir / "ro-mount";
    test::TmpfsMount ro(mount, "8m");
    if (!ro.ok()) GTEST_SKIP() << "mounting a tmpfs needs root; this case runs in CI as root";
    const fs::path p = mount / "p.relume";
    ASSERT_EQ(runRelume({"new", p.string(), "--mesh", a.mesh.string()}).exitCode, 0);
    ASSERT_TRUE(ro.remountReadOnly());
    expectRefused({"add-view", p.string(), "--camera", a.files.camera.string()}, p, "Read-only file system");
}

TEST(Cli, LightsFromTheChromeSphere) {
    auto& a = acquisition();
    const fs::path p = a.dir / "sphere.relume";
    const std::string ps = p.string();
    ASSERT_EQ(runRelume({"new", ps, "--mesh", a.mesh.string()}).exitCode, 0);
    ASSERT_EQ(runRelume({"add-view", ps, "--camera", a.files.camera.string(), "--name", "front"}).exitCode, 0);
    // No --light, no --lp: the sphere of the view's first photo is found and gives every light.
    std::vector<std::string> args = {"add-photo", ps, "--view", "front", "--json"};
    for (const auto& f : a.fitPhotos()) args.push_back(f);
    auto added = relumeJson(args);
    ASSERT_EQ(added["photos"].size(), 12u);
    auto lights = relumeJson({"lights", ps, "--json"});
    ASSERT_EQ(lights["photos"].size(), 12u);
    // Against the lights the photos were rendered with (lights.lp).
    const std::string lpText = test::readText(a.files.lights);
    int ok = 0;
    for (const auto& ph : lights["photos"]) {
        for (const char* key : {"photo", "file", "light_lp", "light_world", "azimuth_deg", "elevation_deg", "confidence",
                                "status", "message"})
            EXPECT_TRUE(ph.contains(key)) << key;
        if (ph["status"] != "ok") continue;
        ++ok;
        const auto at = lpText.find(ph["file"].get<std::string>());
        ASSERT_NE(at, std::string::npos);
        std::istringstream line(lpText.substr(at + ph["file"].get<std::string>().size()));
        Eigen::Vector3d truth, got(ph["light_lp"][0], ph["light_lp"][1], ph["light_lp"][2]);
        line >> truth.x() >> truth.y() >> truth.z();
        // The sphere is only ~17 px in radius here: this checks the plumbing; the accuracy is
        // measured on proper spheres in test_light_accuracy.cpp.
        EXPECT_LT(std::acos(std::min(1.0, truth.normalized().dot(got))) * 180 / M_PI, 5.0) << ph["file"];
    }
    EXPECT_GE(ok, 10);
    auto sphere = relumeJson({"sphere", ps, "--view", "front", "--json"});
    ASSERT_EQ(sphere["spheres"].size(), 1u);
    EXPECT_GT(sphere["spheres"][0]["radius"].get<double>(), 5.0);
    // .lp export and import, and a light set by hand.
    const fs::path lp = a.dir / "exported.lp";
    EXPECT_EQ(runRelume({"lights", ps, "--view", "front", "--export-lp", lp.string()}).exitCode, 0);
    EXPECT_NE(test::readText(lp).find("photo_000.png"), std::string::npos);
    auto imported = relumeJson({"lights", ps, "--view", "front", "--import-lp", a.files.lights.string(), "--json"});
    for (const auto& ph : imported["photos"]) EXPECT_EQ(ph["source"], "lp");
    auto set = relumeJson({"lights", ps, "--set", "3=0,0,1", "--json"});
    EXPECT_EQ(set["photos"][2]["source"], "manual");
    EXPECT_NEAR(set["photos"][2]["elevation_deg"].get<double>(), 90.0, 1e-6);
    // A black photo gets a per-photo failure, the others keep their lights.
    cv::Mat black(240, 320, CV_8UC3, cv::Scalar(0, 0, 0));
    cv::imwrite((a.dir / "black.png").string(), black);
    auto dark = relumeJson({"add-photo", ps, "--view", "front", (a.dir / "black.png").string(), "--json"});
    auto after = relumeJson({"lights", ps, "--view", "front", "--json"});
    EXPECT_EQ(after["photos"].back()["status"], "failed");
    EXPECT_NE(after["photos"].back()["message"].get<std::string>().find("too dark"), std::string::npos);
    expectRefused({"lights", ps, "--set", "99=0,0,1"}, p, "no photo 99");
    expectRefused({"lights", ps, "--set", "1=0,0,0"}, p, "zero length");
    expectRefused({"sphere", ps, "--view", "front", "--circle", "10,10,-3"}, p, "radius");
    auto fit = relumeJson({"fit", ps, "--json"});
    EXPECT_EQ(fit["photos_used"], 12);  // the failed photo stays out
}

TEST(Cli, HelpTeachesEveryCommand) {
    for (const char* cmd : {"new", "add-view", "add-photo", "import-rti", "sphere", "lights", "fit", "render", "validate",
                            "export", "info", "bench", "demo"}) {
        auto r = runRelume({cmd, "--help"});
        EXPECT_EQ(r.exitCode, 0) << cmd;
        EXPECT_NE(r.out.find("Usage"), std::string::npos) << cmd;
    }
    auto unknown = runRelume({"frobnicate"});
    EXPECT_NE(unknown.exitCode, 0);
    EXPECT_NE(unknown.err.find("relume: error:"), std::string::npos);
}

TEST(Cli, BenchRefusesAGuideRunShorterThanItsStartOrLongerThanItsDome) {
    for (const char* photos : {"3", "105"}) {
        const auto r = runRelume({"bench", "--only", "guide", "--max-photos", photos});
        EXPECT_EQ(r.exitCode, 2) << photos;
        EXPECT_NE(r.err.find("--max-photos"), std::string::npos) << r.err;
    }
}

TEST(Cli, ImportRtiBuildsAReliefAndValidates) {
    auto& a = acquisition();
    const fs::path p = a.dir / "item3.relume";
    auto imported = relumeJson({"import-rti", p.string(), test::dataPath("realrti/item3").string(), "--control-every", "8",
                                "--step", "2", "--json"});
    EXPECT_EQ(imported["fit_photos"], 63);
    EXPECT_EQ(imported["control_photos"], 9);
    EXPECT_TRUE(imported["relief"].get<bool>());
    EXPECT_EQ(imported["mesh"]["vertices"], 202 * 198);  // every 2nd pixel of 402×395, plus the last column
    bool noted = false;
    for (const auto& n : imported["notes"]) noted |= n.get<std::string>().find("extra spaces") != std::string::npos;
    EXPECT_TRUE(noted) << "item3's count line has trailing spaces";
    auto fit = relumeJson({"fit", p.string(), "--json"});
    EXPECT_GT(fit["fitted"].get<int>(), 202 * 198 * 8 / 10);
    auto val = relumeJson({"validate", p.string(), "--json"});
    EXPECT_GT(val["mean_psnr_srgb"].get<double>(), 21.0);

    // item12 lists an absent image beyond its declared count: imported with a note. A copy whose
    // .lp names an absent image inside its count is refused.
    auto item12 = relumeJson({"import-rti", (a.dir / "item12.relume").string(), test::dataPath("realrti/item12").string(),
                              "--step", "4", "--json"});
    EXPECT_EQ(item12["fit_photos"], 47);
    const fs::path copy = a.dir / "rti-copy";
    fs::create_directories(copy);
    for (const auto& e : fs::directory_iterator(test::dataPath("realrti/item3")))
        if (e.path().filename() != "image05.jpg") fs::copy_file(e.path(), copy / e.path().filename());
    expectRefused({"import-rti", (a.dir / "missing.relume").string(), copy.string()}, a.dir / "missing.relume", "image05.jpg");
    EXPECT_FALSE(fs::exists(a.dir / "missing.relume"));
}

TEST(Cli, DemoRunsOnTheBundledSampleAndOnRti) {
    auto& a = acquisition();
    auto demo = relumeJson({"demo", "--out", (a.dir / "demo").string(), "--photos", "16", "--control", "3", "--width",
                            "240", "--height", "180", "--json"});
    EXPECT_GT(demo["validation"]["mean_psnr_srgb"].get<double>(), 25.0);
    EXPECT_TRUE(fs::exists(demo["ply"].get<std::string>()));
    EXPECT_EQ(demo["renders"].size(), 3u);
    // Running it again replaces its own output; a foreign folder is refused.
    EXPECT_EQ(runRelume({"demo", "--out", (a.dir / "demo").string(), "--photos", "8", "--control", "2", "--width", "120",
                      "--height", "90"}).exitCode, 0);
    auto rti = relumeJson({"demo", "--rti", test::dataPath("realrti/item3").string(), "--out", (a.dir / "demo-rti").string(),
                           "--json"});
    EXPECT_EQ(rti["validation"]["photos"].size(), 9u);  // every 8th of 72 photos held out
    EXPECT_GT(rti["validation"]["mean_psnr_srgb"].get<double>(), 21.0);
    EXPECT_TRUE(fs::exists(rti["ply"].get<std::string>()));
    fs::create_directories(a.dir / "precious");
    test::writeText(a.dir / "precious" / "thesis.txt", "do not delete");
    expectRefused({"demo", "--out", (a.dir / "precious").string()}, a.dir / "precious", "not an earlier demo output");
}

// A photo file deleted behind Relume's back is reported by `info`, text and JSON, with what to do.
TEST(Cli, InfoReportsAPhotoWhoseFileIsMissing) {
    const fs::path p = makeProject("missing-photo.relume");
    auto before = relumeJson({"info", p.string(), "--json"});
    const std::string path = before["photos"][1]["path"].get<std::string>();
    EXPECT_TRUE(before["photos"][1]["file_present"].get<bool>());
    fs::remove(p / path);
    const auto text = runRelume({"info", p.string()});
    EXPECT_EQ(text.exitCode, 0) << text.err;
    EXPECT_NE(text.out.find("its file " + path + " is missing"), std::string::npos) << text.out;
    EXPECT_NE(text.err.find("1 photo file(s) missing"), std::string::npos) << text.err;
    EXPECT_NE(text.err.find("relume photo remove"), std::string::npos) << text.err;
    auto after = relumeJson({"info", p.string(), "--json"});
    EXPECT_FALSE(after["photos"][1]["file_present"].get<bool>());
    EXPECT_TRUE(after["photos"][0]["file_present"].get<bool>());
}
