// `relume suggest` end to end: its JSON list, candidates from an .lp file (names, indices,
// --exclude-used), a view without photos (a first set, said so), and that the project is unchanged.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "cli_run.h"
#include "support/test_support.h"

using namespace relume;
namespace fs = std::filesystem;
using test::relumeJson;
using test::runRelume;

namespace {

struct SuggestProject {
    test::TempDir dir{"relume-cli-suggest"};
    test::SphereAcquisition files = test::writeSphereAcquisition(dir.path(), 3, 320, 240, 6, 0, false);
    fs::path project = dir / "sphere.relume";

    SuggestProject() {
        EXPECT_EQ(runRelume({"new", project.string(), "--mesh", files.mesh.string()}).exitCode, 0);
        EXPECT_EQ(runRelume({"add-view", project.string(), "--camera", files.camera.string(), "--name", "front"}).exitCode, 0);
        std::vector<std::string> args = {"add-photo", project.string(), "--view", "front", "--lp", files.lights.string()};
        for (const auto& f : files.fitPhotoArgs()) args.push_back(f);
        EXPECT_EQ(runRelume(args).exitCode, 0);
        EXPECT_EQ(runRelume({"fit", project.string()}).exitCode, 0);  // samples cached: suggest writes nothing
    }
};

}  // namespace

TEST(CliSuggest, ListsTheBestLightsAndChangesNothing) {
    SuggestProject p;
    const auto before = test::snapshot(p.project);
    auto list = relumeJson({"suggest", p.project.string(), "--view", "front", "--count", "4", "--json"});
    ASSERT_TRUE(list.is_array());
    ASSERT_GE(list.size(), 2u);
    ASSERT_LE(list.size(), 4u);
    for (const auto& item : list) {
        for (const char* key : {"light_lp", "light_world", "azimuth_deg", "elevation_deg", "score"})
            EXPECT_TRUE(item.contains(key)) << key;
        EXPECT_NEAR(std::hypot(item["light_lp"][0].get<double>(), item["light_lp"][1].get<double>(),
                               item["light_lp"][2].get<double>()), 1.0, 1e-6);
        EXPECT_FALSE(item.contains("name"));
    }
    EXPECT_GE(list[0]["score"].get<double>(), list[1]["score"].get<double>());
    EXPECT_EQ(test::snapshot(p.project), before) << "suggest changed the project";
    const auto text = runRelume({"suggest", p.project.string(), "--view", "front"});
    EXPECT_EQ(text.exitCode, 0) << text.err;
    EXPECT_NE(text.out.find("1. azimuth"), std::string::npos) << text.out;
}

TEST(CliSuggest, RanksCandidatesFromAnLpFile) {
    SuggestProject p;
    // The acquisition's own lights plus two new ones.
    std::string lp = test::readText(p.files.lights);
    const auto firstLine = lp.find('\n');
    const int count = std::stoi(lp.substr(0, firstLine));
    lp = std::to_string(count + 2) + lp.substr(firstLine) + "new_left.jpg -0.7 0.0 0.714\nnew_up.jpg 0.0 0.7 0.714\n";
    test::writeText(p.dir / "dome.lp", lp);
    auto ranked = relumeJson({"suggest", p.project.string(), "--view", "0", "--candidates", (p.dir / "dome.lp").string(),
                              "--count", "20", "--json"});
    ASSERT_EQ(ranked.size(), static_cast<std::size_t>(count + 2));
    for (const auto& item : ranked) {
        EXPECT_TRUE(item.contains("name"));
        EXPECT_TRUE(item.contains("index"));
    }
    auto unused = relumeJson({"suggest", p.project.string(), "--view", "0", "--candidates", (p.dir / "dome.lp").string(),
                              "--exclude-used", "--count", "20", "--json"});
    ASSERT_EQ(unused.size(), 2u);
    for (const auto& item : unused) EXPECT_GE(item["index"].get<int>(), count);
    // Both measures put the two new lights first: the used ones gain (nearly) nothing.
    for (const char* measure : {"light", "reflection"}) {
        auto both = relumeJson({"suggest", p.project.string(), "--view", "0", "--candidates", (p.dir / "dome.lp").string(),
                                "--measure", measure, "--count", "2", "--json"});
        ASSERT_EQ(both.size(), 2u) << measure;
        for (const auto& item : both) EXPECT_GE(item["index"].get<int>(), count) << measure;
    }
    const auto before = test::snapshot(p.project);
    const auto badMeasure = runRelume({"suggest", p.project.string(), "--view", "0", "--measure", "theta"});
    EXPECT_EQ(badMeasure.exitCode, 2);
    EXPECT_NE(badMeasure.err.find("--measure"), std::string::npos) << badMeasure.err;
    EXPECT_EQ(test::snapshot(p.project), before);
    // Every candidate already used: a clear error.
    const auto all = runRelume({"suggest", p.project.string(), "--view", "0", "--candidates", p.files.lights.string(),
                                "--exclude-used"});
    EXPECT_EQ(all.exitCode, 1);
    EXPECT_NE(all.err.find("was already used"), std::string::npos) << all.err;
}

TEST(CliSuggest, AViewWithoutPhotosGetsAFirstSet) {
    SuggestProject p;
    ASSERT_EQ(runRelume({"add-view", p.project.string(), "--camera", p.files.camera.string(), "--name", "second"}).exitCode, 0);
    // Photos of the first view count for the second (same camera here), so an empty project is
    // needed for "nothing measured yet".
    const fs::path empty = p.dir / "empty.relume";
    ASSERT_EQ(runRelume({"new", empty.string(), "--mesh", p.files.mesh.string()}).exitCode, 0);
    ASSERT_EQ(runRelume({"add-view", empty.string(), "--camera", p.files.camera.string()}).exitCode, 0);
    const auto r = runRelume({"suggest", empty.string(), "--view", "0", "--count", "5", "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find("relume: note: no photo with samples yet"), std::string::npos) << r.err;
    const auto list = nlohmann::json::parse(r.out);
    ASSERT_EQ(list.size(), 5u);
    for (const auto& item : list) EXPECT_NEAR(item["elevation_deg"].get<double>(), 45.0, 1e-6);
}

TEST(CliCoverage, SaysEnoughOrNotYetAndWritesTheImage) {
    SuggestProject p;
    auto j = relumeJson({"coverage", p.project.string(), "--json"});
    ASSERT_EQ(j["views"].size(), 1u);
    const auto& v = j["views"][0];
    for (const char* key : {"view", "visible", "fitted", "under_determined", "unobserved", "median_gap_deg", "p90_gap_deg",
                            "max_gap_deg", "enough", "verdict", "image"})
        EXPECT_TRUE(v.contains(key)) << key;
    EXPECT_GT(v["visible"].get<int>(), 100);
    // Six photos: gaps far above 20° at the 90th percentile.
    EXPECT_FALSE(v["enough"].get<bool>());
    EXPECT_EQ(v["verdict"].get<std::string>().rfind("not yet: ", 0), 0u) << v["verdict"];
    const fs::path image = v["image"].get<std::string>();
    ASSERT_TRUE(fs::exists(image));
    const auto image2 = p.dir / "front.png";
    auto one = relumeJson({"coverage", p.project.string(), "--view", "front", "--image", image2.string(), "--json"});
    EXPECT_TRUE(fs::exists(image2));
    const auto refused = runRelume({"coverage", p.project.string(), "--image", image2.string()});
    EXPECT_EQ(refused.exitCode, 1);
    EXPECT_NE(refused.err.find("give --view too"), std::string::npos) << refused.err;
}

// Propagation through `relume fit` (issue: guided acquisition): on by default, reported in the
// JSON, switched off and on again with --propagate (saved in the project), reversible (the
// measured samples never change), and bad values refused with the project unchanged.
TEST(CliPropagation, FitBorrowsSamplesByDefaultAndTheSwitchIsSavedAndReversible) {
    SuggestProject p;
    const std::string ps = p.project.string();
    auto manifest = [&] { return nlohmann::json::parse(test::readText(p.project / "project.json")); };
    EXPECT_EQ(manifest()["settings"]["propagation"]["enabled"], true);
    EXPECT_EQ(manifest()["settings"]["propagation"]["min_coverage"], 0.5);
    EXPECT_EQ(manifest()["settings"]["propagation"]["max_normal_angle_deg"], 30.0);

    const auto on = relumeJson({"fit", ps, "--json"});
    const auto& pr = on["propagation"];
    EXPECT_EQ(pr["enabled"], true);
    // Six lights on a sphere leave a band near the terminator short of samples.
    EXPECT_GT(pr["receivers"].get<int>(), 10) << on.dump();
    EXPECT_GE(pr["samples"].get<int>(), pr["receivers"].get<int>());
    EXPECT_GT(pr["fitted_with"].get<int>(), pr["fitted_without"].get<int>());
    EXPECT_EQ(on["fitted"], pr["fitted_with"]);

    const auto off = relumeJson({"fit", ps, "--propagate", "off", "--json"});
    EXPECT_EQ(off["propagation"]["enabled"], false);
    EXPECT_EQ(off["propagation"]["receivers"], 0);
    EXPECT_EQ(off["fitted"], pr["fitted_without"]);
    EXPECT_EQ(off["samples"], on["samples"]);  // borrowed samples are never stored
    EXPECT_EQ(manifest()["settings"]["propagation"]["enabled"], false);
    const auto text = runRelume({"fit", ps});
    EXPECT_NE(text.out.find("propagation: off (on: --propagate on)"), std::string::npos) << text.out;

    const auto again = relumeJson({"fit", ps, "--propagate", "on", "--json"});
    EXPECT_EQ(again["fitted"], on["fitted"]);
    EXPECT_EQ(again["propagation"]["samples"], pr["samples"]);
    EXPECT_EQ(manifest()["settings"]["propagation"]["enabled"], true);

    // The PLY marks them: relume_borrowed, the last vertex property (cos-cubic: 6 + 12 floats,
    // uchar state, ushort samples, ushort borrowed), sums to the samples borrowed.
    const fs::path ply = p.dir / "model.ply";
    ASSERT_EQ(runRelume({"export", ps, "--ply", ply.string()}).exitCode, 0);
    const std::string bytes = test::readText(ply);
    const std::size_t body = bytes.find("end_header\n") + 11;
    const std::string header = bytes.substr(0, body);
    ASSERT_NE(header.find("property ushort relume_samples\nproperty ushort relume_borrowed\nelement face"), std::string::npos);
    const int vertices = std::stoi(header.substr(header.find("element vertex ") + 15));
    long borrowed = 0;
    for (int v = 0; v < vertices; ++v) {
        std::uint16_t b = 0;
        std::memcpy(&b, bytes.data() + body + static_cast<std::size_t>(v) * 77 + 75, 2);
        borrowed += b;
    }
    EXPECT_EQ(borrowed, pr["samples"].get<long>());

    const auto narrow = relumeJson({"fit", ps, "--propagate-angle", "5", "--propagate-coverage", "0.3", "--json"});
    EXPECT_LT(narrow["propagation"]["samples"].get<int>(), pr["samples"].get<int>());
    EXPECT_EQ(manifest()["settings"]["propagation"]["max_normal_angle_deg"], 5.0);

    const std::string before = test::readText(p.project / "project.json");
    for (const std::vector<std::string>& bad : {std::vector<std::string>{"fit", ps, "--propagate", "maybe"},
                                                std::vector<std::string>{"fit", ps, "--propagate-coverage", "1.5"},
                                                std::vector<std::string>{"fit", ps, "--propagate-angle", "95"}}) {
        const auto r = runRelume(bad);
        EXPECT_NE(r.exitCode, 0) << bad[2];
        EXPECT_NE(r.err.find("relume: error: " + bad[2]), std::string::npos) << r.err;
        EXPECT_EQ(test::readText(p.project / "project.json"), before) << bad[2];
    }
}
