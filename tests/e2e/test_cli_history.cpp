// Removing photos and views, changing roles, and taking changes back, end to end: `relume photo
// remove|role`, `view remove`, `history`, `undo`, `redo`, `purge`. Each undo restores project.json
// byte for byte and the photo files; each refusal says why and changes nothing.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "support/test_support.h"

using namespace relume;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using test::relumeJson;
using test::runRelume;

struct HistoryScene {
    test::TempDir dir{"relume-cli-history"};
    test::SphereAcquisition files = test::writeSphereAcquisition(dir.path(), 3, 96, 80, 6, 2, false);
};

HistoryScene& scene() {
    static HistoryScene s;
    return s;
}

std::string project(const std::string& name) {
    const auto& s = scene();
    const std::string p = (s.dir / name).string();
    test::newFrontViewProject(p, s.files);
    test::addFrontPhotos(p, s.files, s.files.fitPhotos);
    return p;
}

std::string manifest(const std::string& p) { return test::readText(fs::path(p) / "project.json"); }

void expectRefused(const std::string& p, const std::vector<std::string>& args, const std::string& text) {
    const auto before = test::snapshot(p);
    const auto r = runRelume(args);
    EXPECT_EQ(r.exitCode, 1) << r.out << r.err;
    EXPECT_EQ(r.err.rfind("relume: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(text), std::string::npos) << r.err;
    EXPECT_EQ(test::snapshot(p), before) << r.err;
}

}  // namespace

TEST(CliHistory, RemoveARoleAndAViewThenUndoEachExactly) {
    const std::string p = project("edits.relume");
    const std::string start = manifest(p);
    const std::string firstPhoto = test::readText(fs::path(p) / "photos" / "0001_photo_000.png");
    ASSERT_FALSE(firstPhoto.empty());

    const json removed = relumeJson({"photo", "remove", p, "1", "2", "--json"});
    EXPECT_TRUE(removed["changed"].get<bool>());
    EXPECT_EQ(removed["entry"]["command"], "photo remove");
    EXPECT_EQ(removed["entry"]["moves"].size(), 2u);
    EXPECT_FALSE(fs::exists(fs::path(p) / "photos" / "0001_photo_000.png"));
    EXPECT_EQ(relumeJson({"info", p, "--json"})["photos"].size(), 4u);
    const std::string afterRemove = manifest(p);

    const json role = relumeJson({"photo", "role", p, "3", "--role", "control", "--json"});
    EXPECT_EQ(role["entry"]["args"]["role"], "control");
    const json same = relumeJson({"photo", "role", p, "3", "--role", "control", "--json"});
    EXPECT_FALSE(same["changed"].get<bool>());  // nothing to change, nothing journaled

    EXPECT_EQ(runRelume({"view", "remove", p, "front"}).exitCode, 0);
    EXPECT_TRUE(relumeJson({"info", p, "--json"})["views"].empty());

    const json history = relumeJson({"history", p, "--json"});
    std::vector<std::string> commands;
    for (const auto& e : history["entries"]) commands.push_back(e["command"]);
    EXPECT_EQ(commands, (std::vector<std::string>{"view add", "photo add", "photo remove", "photo role", "view remove"}));
    EXPECT_EQ(history["next_undo"], history["entries"].back()["seq"]);

    ASSERT_EQ(runRelume({"undo", p}).exitCode, 0);  // the view comes back, with its photos
    EXPECT_EQ(relumeJson({"info", p, "--json"})["views"].size(), 1u);
    ASSERT_EQ(runRelume({"undo", p}).exitCode, 0);  // the role
    EXPECT_EQ(manifest(p), afterRemove);
    const json undone = relumeJson({"undo", p, "--json"});  // the removal
    EXPECT_EQ(undone["kind"], "undo");
    EXPECT_EQ(manifest(p), start);
    EXPECT_EQ(test::readText(fs::path(p) / "photos" / "0001_photo_000.png"), firstPhoto);
    ASSERT_EQ(runRelume({"redo", p}).exitCode, 0);
    EXPECT_EQ(manifest(p), afterRemove);
    // The text history marks what is undone and says what undo and redo would do.
    const auto text = runRelume({"history", p});
    EXPECT_NE(text.out.find("↶ #4"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("relume undo takes back #3"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("relume redo reapplies #4"), std::string::npos) << text.out;
}

TEST(CliHistory, RefusalsSayWhyAndChangeNothing) {
    const std::string p = project("refusals.relume");
    expectRefused(p, {"photo", "remove", p, "99"}, "no photo 99");
    expectRefused(p, {"photo", "role", p, "1", "--role", "hero"}, "--role: use fit, control or skipped");
    expectRefused(p, {"view", "remove", p, "side"}, "no view \"side\"");
    // Undo twice (the photos, the view), then nothing is left to take back.
    ASSERT_EQ(runRelume({"undo", p}).exitCode, 0);
    ASSERT_EQ(runRelume({"undo", p}).exitCode, 0);
    expectRefused(p, {"undo", p}, "nothing to undo");
    ASSERT_EQ(runRelume({"redo", p}).exitCode, 0);
    ASSERT_EQ(runRelume({"redo", p}).exitCode, 0);
    expectRefused(p, {"redo", p}, "nothing to redo");
    // Removed, purged: the removal can no longer be undone.
    ASSERT_EQ(runRelume({"photo", "remove", p, "1"}).exitCode, 0);
    const json purged = relumeJson({"purge", p, "--json"});
    EXPECT_EQ(purged["files_deleted"], 1);
    expectRefused(p, {"undo", p}, "purged");
    // A journal from a newer Relume.
    std::ofstream(fs::path(p) / "journal.jsonl", std::ios::app)
        << R"({"schema":7,"seq":99,"kind":"command","command":"x","after_hash":"0"})" << "\n";
    expectRefused(p, {"photo", "role", p, "2", "--role", "skipped"}, "newer Relume");
    expectRefused(p, {"history", p}, "newer Relume");
}
