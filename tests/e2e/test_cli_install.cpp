// relume as installed: its version, and its data found through its own prefix
// (<bin>/../share/relume/data), never a path of the build. A copy of the binary in a bare prefix
// stands for /usr; scripts/package proves the same with the real packages.
#include <gtest/gtest.h>

#include <regex>

#include "cli_run.h"
#include "support/test_support.h"

using namespace relume;
namespace fs = std::filesystem;

namespace {

// A prefix holding only bin/relume (a copy, so that /proc/self/exe names it).
fs::path barePrefix(const fs::path& at) {
    fs::create_directories(at / "bin");
    fs::copy_file(RELUME_CLI, at / "bin" / "relume");
    return at;
}

}  // namespace

TEST(CliInstall, VersionNamesTheCommitAndTheComputeDevice) {
    const auto r = test::runRelume({"--version"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    // "relume 0.1.0~git415.abc1234 (commit abc1234 of 2026-12-20)" then "compute: CPU (...)" or "compute: GPU: ...".
    const std::regex first(R"(^relume \d+\.\d+\.\d+(~git\d+\.([0-9a-f]{7}))? \(commit ([0-9a-f]{7}|unknown)( of \d{4}-\d\d-\d\d)?(, with local changes)?\)\n)");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r.out, m, first)) << r.out;
    if (m[2].matched) {
        EXPECT_EQ(m[2].str(), m[3].str()) << "the snapshot's hash is the commit's";
    }
    EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(\ncompute: (CPU|GPU: .+))"))) << r.out;
}

TEST(CliInstall, AnInstalledTreeRunsTheDemoInAnEmptyFolderWithNoSourceTreeAround) {
    test::TempDir dir("relume-installed");
    const fs::path prefix = barePrefix(dir / "usr");
    fs::create_directories(prefix / "share" / "relume");
    fs::copy(RELUME_SAMPLE_DATA_DIR, prefix / "share" / "relume" / "data", fs::copy_options::recursive);
    fs::create_directories(dir / "work");
    const test::ScopedEnv noData("RELUME_DATA", nullptr);
    const test::ScopedCwd cwd(dir / "work");
    const auto r = test::runCli((prefix / "bin" / "relume").string(),
                                {"demo", "--photos", "12", "--control", "2", "--width", "200", "--height", "150", "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_GT(j["validation"]["mean_psnr_srgb"].get<double>(), 25.0);
    EXPECT_TRUE(fs::exists(dir / "work" / "relume-demo" / "bun_zipper_res2.relume" / "project.json"));
}

TEST(CliInstall, WithoutItsSampleDataTheDemoSaysWhereItLookedAndWritesNothing) {
    test::TempDir dir("relume-lonely");
    const fs::path prefix = barePrefix(dir / "usr");
    fs::create_directories(dir / "work");
    const test::ScopedCwd cwd(dir / "work");
    {
        const test::ScopedEnv noData("RELUME_DATA", nullptr);
        const auto r = test::runCli((prefix / "bin" / "relume").string(), {"demo"});
        EXPECT_EQ(r.exitCode, 1);
        EXPECT_NE(r.err.find((prefix / "share/relume/data/meshes/bunny/bun_zipper_res2.ply").string()), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("set RELUME_DATA"), std::string::npos) << r.err;
    }
    {
        const test::ScopedEnv wrong("RELUME_DATA", (dir / "nowhere").c_str());
        const auto r = test::runCli((prefix / "bin" / "relume").string(), {"demo"});
        EXPECT_EQ(r.exitCode, 1);
        EXPECT_NE(r.err.find((dir / "nowhere/meshes/bunny/bun_zipper_res2.ply").string() + " ($RELUME_DATA)"), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("(beside the binary)"), std::string::npos) << r.err;
    }
    EXPECT_TRUE(fs::is_empty(dir / "work"));
}
