// `relume check`: a project whole and one spoiled as disks, copies and hands spoil them (a photo
// with flipped bytes, a photo gone, a cache damaged or foreign, a manifest edited by hand, a
// project from before digests were kept), what it reports and what --repair puts right.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "support/test_support.h"

using namespace relume;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using test::runRelume;

struct CheckScene {
    test::TempDir dir{"relume-cli-check"};
    test::SphereAcquisition files = test::writeSphereAcquisition(dir.path(), 3, 120, 96, 6, 1, false);
};

CheckScene& scene() {
    static CheckScene s;
    return s;
}

// A fitted project with the scene's six fit photos.
fs::path project(const std::string& name) {
    const auto& s = scene();
    const fs::path p = s.dir / name;
    test::newFrontViewProject(p.string(), s.files);
    test::addFrontPhotos(p.string(), s.files, s.files.fitPhotos);
    EXPECT_EQ(runRelume({"fit", p.string()}).exitCode, 0);
    return p;
}

json check(const fs::path& p, std::vector<std::string> extra = {}, int exitCode = 0) {
    std::vector<std::string> args{"check", p.string(), "--json"};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = runRelume(args);
    EXPECT_EQ(r.exitCode, exitCode) << r.out << r.err;
    auto j = json::parse(r.out, nullptr, false);
    EXPECT_FALSE(j.is_discarded()) << r.out << r.err;
    return j;
}

// The findings about `file`.
std::vector<json> about(const json& report, const std::string& file) {
    std::vector<json> out;
    for (const auto& f : report["findings"])
        if (f["file"] == file) out.push_back(f);
    return out;
}

std::string photoFile(const fs::path& p, std::size_t i) {
    return json::parse(test::readText(p / "project.json"))["photos"][i]["file"].get<std::string>();
}

}  // namespace

TEST(CliCheck, AWholeProjectIsConsistentAndEveryPhotoVerified) {
    const fs::path p = project("whole.relume");
    const auto before = test::snapshot(p);
    const json r = check(p);
    EXPECT_TRUE(r["consistent"].get<bool>());
    EXPECT_EQ(r["remaining"], 0);
    EXPECT_EQ(r["checked"]["photos"], 6);
    EXPECT_EQ(r["checked"]["photos_verified"], 6);
    EXPECT_EQ(r["checked"]["caches"], 6);
    EXPECT_GT(r["checked"]["journal_entries"].get<int>(), 0);
    EXPECT_TRUE(r["findings"].empty()) << r.dump(2);
    EXPECT_EQ(test::snapshot(p), before) << "checking writes nothing";
    // Recorded at import: the size and SHA-256 of the file given.
    const auto photo = json::parse(test::readText(p / "project.json"))["photos"][0];
    EXPECT_EQ(photo["bytes"].get<std::uint64_t>(), fs::file_size(scene().files.fitPhotos[0]));
    EXPECT_EQ(photo["sha256"].get<std::string>().size(), 64u);
    const auto info = test::relumeJson({"info", p.string(), "--json"});
    EXPECT_EQ(info["photos"][0]["sha256"], photo["sha256"]);
    EXPECT_EQ(info["photos"][0]["bytes"], photo["bytes"]);
    const auto text = runRelume({"check", p.string()});
    EXPECT_EQ(text.exitCode, 0);
    EXPECT_NE(text.out.find("6 photos (6 verified against their SHA-256)"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("the project is consistent"), std::string::npos) << text.out;
}

TEST(CliCheck, DamageIsFoundAndRepairBringsBackOnlyTheBytesImported) {
    const fs::path p = project("spoiled.relume");
    const std::string flipped = photoFile(p, 0), gone = photoFile(p, 1);
    // 400 bytes flipped in one photo (same size), another deleted, a cache damaged, one foreign.
    std::string bytes = test::readText(p / flipped);
    for (std::size_t i = 0; i < 400; ++i) bytes[bytes.size() / 2 + i] ^= 0x20;
    test::writeText(p / flipped, bytes);
    fs::remove(p / gone);
    const fs::path cache = p / "cache" / "samples";
    std::string cached = test::readText(cache / "photo_3.bin");
    cached[cached.size() / 2] ^= 1;
    test::writeText(cache / "photo_3.bin", cached);
    fs::copy_file(cache / "photo_4.bin", cache / "photo_99.bin");

    const auto before = test::snapshot(p);
    json r = check(p, {}, 1);
    EXPECT_FALSE(r["consistent"].get<bool>());
    EXPECT_EQ(r["remaining"], 2);
    ASSERT_EQ(about(r, flipped).size(), 1u) << r.dump(2);
    EXPECT_EQ(about(r, flipped)[0]["severity"], "damage");
    EXPECT_NE(about(r, flipped)[0]["problem"].get<std::string>().find("SHA-256 is not the one recorded"), std::string::npos);
    ASSERT_EQ(about(r, gone).size(), 1u);
    EXPECT_EQ(about(r, gone)[0]["problem"], "missing");
    ASSERT_EQ(about(r, "cache/samples/photo_3.bin").size(), 1u);
    EXPECT_NE(about(r, "cache/samples/photo_3.bin")[0]["problem"].get<std::string>().find("checksum"), std::string::npos);
    ASSERT_EQ(about(r, "cache/samples/photo_99.bin").size(), 1u);
    EXPECT_NE(about(r, "cache/samples/photo_99.bin")[0]["problem"].get<std::string>().find("no photo 99"), std::string::npos);
    EXPECT_EQ(test::snapshot(p), before) << "checking writes nothing";
    const auto text = runRelume({"check", p.string()});
    EXPECT_EQ(text.err, "relume: error: 2 problem(s) remain in " + p.string() + " (see above; --repair puts right what it can)\n");

    // A copy with the same names but other bytes is not taken for the lost photos.
    const fs::path decoys = scene().dir / "decoys";
    fs::create_directories(decoys);
    test::writeText(decoys / fs::path(gone).filename(), bytes);
    test::writeText(decoys / scene().files.fitPhotos[1].filename(), bytes);
    r = check(p, {"--repair", "--from", decoys.string()}, 1);
    EXPECT_EQ(r["remaining"], 2);
    EXPECT_TRUE(about(r, "cache/samples/photo_3.bin")[0]["repaired"].get<bool>());
    EXPECT_FALSE(fs::exists(cache / "photo_3.bin"));
    EXPECT_FALSE(fs::exists(cache / "photo_99.bin"));
    EXPECT_EQ(test::readText(p / flipped), bytes) << "a damaged photo without a good copy stays as it was";
    EXPECT_FALSE(fs::exists(p / gone));
    bool refusedDecoy = false;
    for (const auto& f : r["findings"])
        refusedDecoy |= f["area"] == "restore" && f["problem"].get<std::string>().find("recorded at import") != std::string::npos;
    EXPECT_TRUE(refusedDecoy) << r.dump(2);

    // From the folder of the originals: both back, byte for byte; the damaged bytes kept aside.
    r = check(p, {"--repair", "--from", scene().files.fitPhotos[0].parent_path().string()});
    EXPECT_TRUE(r["consistent"].get<bool>()) << r.dump(2);
    EXPECT_EQ(test::readText(p / flipped), test::readText(scene().files.fitPhotos[0]));
    EXPECT_EQ(test::readText(p / gone), test::readText(scene().files.fitPhotos[1]));
    EXPECT_EQ(test::readText(p / "trash" / "damaged" / flipped), bytes);
    r = check(p);
    EXPECT_EQ(r["checked"]["photos_verified"], 6);
    EXPECT_EQ(r["checked"]["caches"], 5) << "six, one foreign, two removed";
    // The next fit rebuilds the two caches removed.
    ASSERT_EQ(runRelume({"fit", p.string()}).exitCode, 0);
    EXPECT_TRUE(fs::exists(cache / "photo_3.bin"));
    EXPECT_TRUE(check(p)["findings"].empty());
}

TEST(CliCheck, AnOlderProjectGetsItsDigestsRecordedAndAHandEditIsSaid) {
    const fs::path p = project("older.relume");
    // As an older Relume wrote it: no digests. The edit is outside the journal.
    auto manifest = json::parse(test::readText(p / "project.json"));
    for (auto& ph : manifest["photos"]) {
        ph.erase("bytes");
        ph.erase("sha256");
    }
    test::writeText(p / "project.json", manifest.dump(2));
    json r = check(p);
    EXPECT_TRUE(r["consistent"].get<bool>()) << "notes lose nothing";
    EXPECT_EQ(r["checked"]["photos_unrecorded"], 6);
    ASSERT_EQ(about(r, "project.json").size(), 1u) << r.dump(2);
    EXPECT_NE(about(r, "project.json")[0]["problem"].get<std::string>().find("changed outside Relume"), std::string::npos);

    r = check(p, {"--repair"});
    EXPECT_EQ(r["checked"]["photos_unrecorded"], 6);
    for (const auto& f : r["findings"]) {
        if (f["area"] == "photo") {
            EXPECT_TRUE(f["repaired"].get<bool>()) << f.dump();
        }
    }
    r = check(p);
    EXPECT_EQ(r["checked"]["photos_verified"], 6);
    EXPECT_TRUE(r["findings"].empty()) << "recorded in a journal entry, so the manifest matches it again: " << r.dump(2);
    const auto history = runRelume({"history", p.string()});
    EXPECT_NE(history.out.find("recorded the size and SHA-256 of 6 photo(s)"), std::string::npos) << history.out;
}

TEST(CliCheck, BadRequestsAreRefusedAndTheProjectUnchanged) {
    const fs::path p = project("refused.relume");
    const auto before = test::snapshot(p);
    auto r = runRelume({"check", (scene().dir / "nothere.relume").string()});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("no such project folder"), std::string::npos) << r.err;
    r = runRelume({"check", p.string(), "--from", scene().dir.path().string()});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("--from restores files: give it with --repair"), std::string::npos) << r.err;
    r = runRelume({"check", p.string(), "--repair", "--from", (scene().dir / "nofolder").string()});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("is not a folder"), std::string::npos) << r.err;
    EXPECT_EQ(test::snapshot(p), before);
}
