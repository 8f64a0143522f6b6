// The reflectance models end to end on a real RTI set (RealRTI item9, relief every 2nd pixel, the
// RTI protocol's control photos): `fit --model NAME|auto --domain`, the record in the project and
// the JSON, the PLY's properties per model, and bad input (unknown names, too few photos for
// auto) refused with the project unchanged.
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <cstring>

#include "cli_run.h"
#include "support/test_support.h"

using namespace relume;
namespace fs = std::filesystem;
using nlohmann::json;
using test::relumeJson;
using test::runRelume;

namespace {

struct RtiModelsProject {
    test::TempDir dir{"relume-cli-models"};
    fs::path project = dir / "item9.relume";
    RtiModelsProject() {
        auto r = runRelume({"import-rti", project.string(), test::dataPath("realrti/item9").string(), "--step", "2",
                            "--control-at", "2,8,14,20,26,32,38,44"});
        EXPECT_EQ(r.exitCode, 0) << r.err;
    }
    json manifest() const { return json::parse(test::readText(project / "project.json")); }
};

void expectRefusedUnchanged(const std::vector<std::string>& args, const fs::path& project, const std::string& needle) {
    const std::string before = test::readText(project / "project.json");
    const auto r = runRelume(args);
    EXPECT_EQ(r.exitCode, 1) << needle;
    EXPECT_EQ(r.err.rfind("relume: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_EQ(test::readText(project / "project.json"), before) << "the project changed after: " << r.err;
}

}  // namespace

TEST(CliModels, AutoChoosesByCrossValidationAndBeatsThePapersCubic) {
    RtiModelsProject p;
    const std::string ps = p.project.string();
    auto cubic = relumeJson({"fit", ps, "--model", "cubic", "--json"});
    EXPECT_EQ(cubic["model"], "cubic");
    EXPECT_EQ(cubic["floats_per_vertex"], 12);
    const double cubicPsnr = relumeJson({"validate", ps, "--json"})["mean_psnr_srgb"].get<double>();

    auto fit = relumeJson({"fit", ps, "--model", "auto", "--json"});
    const auto& sel = fit["model_selection"];
    ASSERT_TRUE(sel.is_object()) << fit.dump();
    EXPECT_EQ(sel["folds"], 10);
    ASSERT_EQ(sel["scores"].size(), 16u);  // 8 models × 2 domains
    for (std::size_t i = 1; i < sel["scores"].size(); ++i)
        EXPECT_GE(sel["scores"][i - 1]["held_out_psnr_srgb"].get<double>(), sel["scores"][i]["held_out_psnr_srgb"].get<double>());
    EXPECT_EQ(fit["model"], sel["scores"][0]["model"]);
    EXPECT_EQ(fit["domain"], sel["scores"][0]["domain"]);
    EXPECT_LE(fit["floats_per_vertex"].get<int>(), 27);
    // Recorded in the project, and the next plain fit keeps it.
    const auto settings = p.manifest()["settings"];
    EXPECT_EQ(settings["model"], fit["model"]);
    EXPECT_EQ(settings["basis_frame"], "view");  // a relief: the camera's frame
    EXPECT_EQ(settings["model_selection"]["scores"], sel["scores"]);
    // On control photos never used to choose, auto is far above the paper's cubic.
    const double autoPsnr = relumeJson({"validate", ps, "--json"})["mean_psnr_srgb"].get<double>();
    EXPECT_GT(autoPsnr, cubicPsnr + 2.0) << "auto " << fit["model"] << "/" << fit["domain"];

    // A model chosen by hand replaces the record; the PLY names the model's coefficients.
    auto hsh = relumeJson({"fit", ps, "--model", "hsh2", "--domain", "srgb", "--json"});
    EXPECT_EQ(hsh["model"], "hsh2");
    EXPECT_EQ(hsh["domain"], "srgb");
    EXPECT_EQ(hsh["floats_per_vertex"], 27);
    EXPECT_TRUE(hsh["model_selection"].is_null());
    EXPECT_TRUE(p.manifest()["settings"]["model_selection"].is_null());
    const fs::path ply = p.dir / "item9.ply";
    ASSERT_EQ(runRelume({"export", ps, "--ply", ply.string()}).exitCode, 0);
    const std::string bytes = test::readText(ply);
    const std::string header = bytes.substr(0, bytes.find("end_header"));
    for (const char* line : {"comment relume model hsh2\n", "comment relume domain srgb\n", "property float tx\n",
                             "property float relume_frame_nz\n", "property float relume_hsh2_r0\n",
                             "property float relume_hsh2_b8\n", "property uchar relume_state\n"})
        EXPECT_NE(header.find(line), std::string::npos) << line;
    EXPECT_EQ(header.find("relume_hsh2_b9"), std::string::npos);
    // Text glTF with its buffer embedded: 27 floats in seven VEC4s, the local frame beside them.
    const fs::path gltf = p.dir / "item9.gltf";
    ASSERT_EQ(runRelume({"export", ps, "--gltf", gltf.string()}).exitCode, 0);
    const auto doc = json::parse(test::readText(gltf));
    const auto& attributes = doc["meshes"][0]["primitives"][0]["attributes"];
    for (const char* name : {"_RELUME_COEFFS_6", "_RELUME_TANGENT", "_RELUME_FRAME_NORMAL", "COLOR_0"})
        EXPECT_TRUE(attributes.contains(name)) << name;
    EXPECT_FALSE(attributes.contains("_RELUME_COEFFS_7"));
    EXPECT_EQ(doc["asset"]["extras"]["relume"]["model"], "hsh2");
    EXPECT_EQ(doc["asset"]["extras"]["relume"]["domain"], "srgb");
    EXPECT_EQ(doc["asset"]["extras"]["relume"]["coefficients"].size(), 27u);
    EXPECT_EQ(doc["buffers"][0]["uri"].get<std::string>().rfind("data:application/octet-stream;base64,", 0), 0u);
    expectRefusedUnchanged({"export", ps}, p.project, "give --ply F.ply, --gltf F.glb");

    // The learned model: its basis, learned from the project's samples, travels in both exports,
    // after the faces as the PLY element relume_basis and in the glTF's extras, value for value.
    auto learned = relumeJson({"fit", ps, "--model", "learned", "--domain", "srgb", "--json"});
    EXPECT_EQ(learned["model"], "learned");
    EXPECT_EQ(learned["floats_per_vertex"], 27);
    EXPECT_GT(relumeJson({"validate", ps, "--json"})["mean_psnr_srgb"].get<double>(), cubicPsnr + 2.0);
    const fs::path learnedPly = p.dir / "learned.ply", learnedGlb = p.dir / "learned.glb";
    ASSERT_EQ(runRelume({"export", ps, "--ply", learnedPly.string(), "--gltf", learnedGlb.string()}).exitCode, 0);
    const std::string plyBytes = test::readText(learnedPly);
    const std::size_t end = plyBytes.find("end_header\n");
    const std::string plyHeader = plyBytes.substr(0, end);
    for (const char* line : {"comment relume model learned\n", "comment relume basis_grid 16\n",
                             "element relume_basis 256\n", "property float relume_basis_p0\n",
                             "property float relume_basis_p8\n", "property float relume_learned_b8\n"})
        EXPECT_NE(plyHeader.find(line), std::string::npos) << line;
    EXPECT_LT(plyHeader.find("element face"), plyHeader.find("element relume_basis"));
    // The basis is the file's last 256 × 9 floats; node-major there, function-major in the glTF.
    ASSERT_GT(plyBytes.size(), 256u * 9u * 4u);
    std::vector<float> plyBasis(256 * 9);
    std::memcpy(plyBasis.data(), plyBytes.data() + plyBytes.size() - plyBasis.size() * 4, plyBasis.size() * 4);
    tinygltf::Model glb;
    tinygltf::TinyGLTF loader;
    std::string err, warn;
    ASSERT_TRUE(loader.LoadBinaryFromFile(&glb, &err, &warn, learnedGlb.string())) << err;
    const auto& relume = glb.asset.extras.Get("relume");
    EXPECT_EQ(relume.Get("model").Get<std::string>(), "learned");
    const auto& basis = relume.Get("basis");
    EXPECT_EQ(basis.Get("grid").GetNumberAsInt(), 16);
    EXPECT_EQ(basis.Get("terms").GetNumberAsInt(), 9);
    ASSERT_EQ(basis.Get("values").ArrayLen(), 256u * 9u);
    double energy = 0;
    for (int k = 0; k < 9; ++k)
        for (int node = 0; node < 256; ++node) {
            const float v = static_cast<float>(basis.Get("values").Get(k * 256 + node).GetNumberAsDouble());
            ASSERT_FLOAT_EQ(v, plyBasis[node * 9 + k]) << k << " " << node;
            if (k == 0) energy += v * v;
        }
    EXPECT_NEAR(energy / 256, 1.0, 1e-3);  // RMS 1 over the grid
}

TEST(CliModels, BadModelRequestsAreRefusedAndChangeNothing) {
    RtiModelsProject p;
    const std::string ps = p.project.string();
    expectRefusedUnchanged({"fit", ps, "--model", "hsh5"}, p.project, "the models are cubic, cos-cubic, ptm, hsh1, hsh2");
    expectRefusedUnchanged({"fit", ps, "--domain", "log"}, p.project, "use linear or srgb");
    // 24 fit photos cannot fill 13 folds of two photos.
    const fs::path sparse = p.dir / "sparse.relume";
    ASSERT_EQ(runRelume({"import-rti", sparse.string(), test::dataPath("realrti/item9").string(), "--step", "8",
                         "--control-every", "2"}).exitCode, 0);
    expectRefusedUnchanged({"fit", sparse.string(), "--model", "auto", "--folds", "13"}, sparse, "needs at least 26 fit photos");
    expectRefusedUnchanged({"new", (p.dir / "other.relume").string(), "--mesh", test::dataPath("meshes/bunny/bun_zipper_res4.ply").string(),
                            "--model", "phong"}, p.project, "unknown model \"phong\"");
    EXPECT_FALSE(fs::exists(p.dir / "other.relume"));
}
