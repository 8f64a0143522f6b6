// kill -9 at random instants of every command that changes a project (add-photo, fit, align,
// capture from a watch folder, lights, photo remove and role, undo), as SQLite's crash tests do:
// after each, `relume check` finds the project consistent (every photo whole against its
// SHA-256, the journal matching the manifest), the change is all there or not at all, and the
// next commands open the project for writing, change it and fit.
//
// RELUME_CRASH_RUNS sets the number of kills (default 16: two per command, for CI; the campaign
// in docs/testing.md runs 200) and RELUME_CRASH_SEED the random instants (printed, to replay one).
// Random instants rarely land in a commit's narrow windows, so a second test ends the process at
// each of them in turn (RELUME_CRASH_AT).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "cli_run.h"
#include "support/test_support.h"

extern char** environ;

using namespace relume;
namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

int envInt(const char* name, int fallback) {
    const char* v = std::getenv(name);
    return v && *v ? std::atoi(v) : fallback;
}

// Starts relume with `args`, its output to /dev/null.
pid_t spawnRelume(const std::vector<std::string>& args) {
    const char* other = std::getenv("RELUME_TEST_CLI");
    std::vector<std::string> all{other && *other ? other : RELUME_CLI, "--quiet"};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    return rc == 0 ? pid : -1;
}

struct Operation {
    std::string name;
    std::vector<std::string> args;  // "@" stands for the project
    bool clearCache = false;        // a fit that projects every photo again (the long one)
    bool partialAllowed = false;    // several changes, each whole (a capture: one per file)
    double seconds = 0;             // its uninterrupted run, measured
    std::size_t photosAfter = 0;
};

std::vector<std::string> withProject(const std::vector<std::string>& args, const fs::path& project) {
    std::vector<std::string> out;
    for (const auto& a : args) out.push_back(a == "@" ? project.string() : a);
    return out;
}

std::size_t photoCount(const fs::path& project) {
    return json::parse(test::readText(project / "project.json"))["photos"].size();
}

}  // namespace

TEST(CrashAnywhere, KillNineAtRandomInstantsLeavesAConsistentProject) {
    test::TempDir dir("relume-crash");
    const auto files = test::writeSphereAcquisition(dir.path(), 3, 160, 120, 10, 1, false);
    // The project each kill starts from: one view, six photos with their lights, fitted.
    const fs::path base = dir / "base.relume";
    test::newFrontViewProject(base.string(), files);
    test::addFrontPhotos(base.string(), files, {files.fitPhotos.begin(), files.fitPhotos.begin() + 6});
    ASSERT_EQ(test::runRelume({"fit", base.string()}).exitCode, 0);
    const fs::path watch = dir / "card";
    fs::create_directories(watch);
    for (std::size_t i = 6; i < 9; ++i) fs::copy_file(files.fitPhotos[i], watch / files.fitPhotos[i].filename());

    std::vector<std::string> more{"add-photo", "@", "--view", "front", "--lp", files.lights.string()};
    for (std::size_t i = 6; i < 10; ++i) more.push_back(files.fitPhotos[i].string());
    std::vector<Operation> ops{
        {"add-photo", more},
        {"fit", {"fit", "@"}, true},
        {"align", {"align", "@", "--view", "front", "--levels", "60,120"}},
        {"capture", {"capture", "@", "--view", "front", "--watch", watch.string(), "--count", "3", "--no-suggest"}, false, true},
        {"lights", {"lights", "@", "--set", "1=0.3,0.2,0.9", "--set", "2=-0.3,0.2,0.9"}},
        {"photo remove", {"photo", "remove", "@", "1", "2", "3"}},
        {"photo role", {"photo", "role", "@", "4", "5", "--role", "control"}},
        {"undo", {"undo", "@"}},
    };
    const std::size_t photosBefore = photoCount(base);
    const std::size_t baseEntries = json::parse(test::runRelume({"check", base.string(), "--json"}).out)["checked"]["journal_entries"];
    // Each command run to its end once: how long it takes (the kills fall within) and what it leaves.
    for (auto& op : ops) {
        const fs::path p = dir / "reference.relume";
        fs::remove_all(p);
        fs::copy(base, p, fs::copy_options::recursive);
        if (op.clearCache) fs::remove_all(p / "cache");
        const auto started = Clock::now();
        const auto r = test::runRelume(withProject(op.args, p));
        op.seconds = std::chrono::duration<double>(Clock::now() - started).count();
        ASSERT_EQ(r.exitCode, 0) << op.name << ": " << r.err;
        op.photosAfter = photoCount(p);
        std::printf("  %-13s runs %.2f s uninterrupted\n", op.name.c_str(), op.seconds);
    }

    const int runs = envInt("RELUME_CRASH_RUNS", 16);
    const unsigned seed = static_cast<unsigned>(envInt("RELUME_CRASH_SEED", 20261223));
    std::printf("crash runs: %d, seed %u\n", runs, seed);
    std::mt19937 random(seed);
    struct Outcome {
        int killed = 0, finished = 0;   // killed midway, or done before the kill came
        int takenBack = 0;              // killed with a change uncommitted, which the next writer took back
        int committed = 0;              // killed after its change was committed (exiting, or fitting on)
    };
    std::map<std::string, Outcome> outcomes;
    for (int run = 0; run < runs; ++run) {
        const Operation& op = ops[static_cast<std::size_t>(run) % ops.size()];
        const fs::path p = dir / ("run" + std::to_string(run) + ".relume");
        fs::copy(base, p, fs::copy_options::recursive);
        if (op.clearCache) fs::remove_all(p / "cache");
        const double at = std::uniform_real_distribution<double>(0, op.seconds)(random);
        const std::string what = op.name + " killed at " + std::to_string(at) + " s (run " + std::to_string(run) + ")";

        const pid_t pid = spawnRelume(withProject(op.args, p));
        ASSERT_GT(pid, 0);
        std::this_thread::sleep_for(std::chrono::duration<double>(at));
        int status = 0;
        const bool finished = ::waitpid(pid, &status, WNOHANG) == pid;
        if (!finished) {
            ::kill(pid, SIGKILL);
            ::waitpid(pid, &status, 0);
        }
        (finished ? outcomes[op.name].finished : outcomes[op.name].killed) += 1;

        // Consistent as the kill left it: nothing lost (every photo whole, or moved by the cut
        // change and noted so), at most a change left uncommitted for the next writer to take back.
        const auto checked = test::runRelume({"check", p.string(), "--json"});
        ASSERT_EQ(checked.exitCode, 0) << what << ": " << checked.out << checked.err;
        const json report = json::parse(checked.out);
        const bool pending = fs::exists(p / "journal.pending");
        for (const auto& f : report["findings"])
            EXPECT_TRUE(f["area"] == "lock" || f["area"] == "cache" || (f["area"] == "photo" && f["photo"].is_null()) ||
                        (pending && (f["area"] == "journal" || f["area"] == "photo")))
                << what << ": " << f.dump();
        outcomes[op.name].takenBack += pending && !finished;
        outcomes[op.name].committed += !finished && !pending && report["checked"]["journal_entries"].get<std::size_t>() > baseEntries;
        // The change all there or not at all (a capture: whole files, each its own change).
        const std::size_t photos = photoCount(p);
        if (op.partialAllowed)
            EXPECT_TRUE(photos >= std::min(photosBefore, op.photosAfter) && photos <= std::max(photosBefore, op.photosAfter))
                << what << ": " << photos << " photos";
        else
            EXPECT_TRUE(photos == photosBefore || photos == op.photosAfter) << what << ": " << photos << " photos";
        // And the next commands take the project over and work: one that changes it, and a fit
        // where enough fit photos are left to fit.
        const auto view = test::runRelume({"add-view", p.string(), "--camera", files.camera.string(), "--name", "after"});
        EXPECT_EQ(view.exitCode, 0) << what << ": " << view.err;
        // Once a writer has opened it, the journal matches the manifest and every photo is verified.
        const json after = json::parse(test::runRelume({"check", p.string(), "--json"}).out);
        EXPECT_TRUE(after["consistent"].get<bool>()) << what;
        for (const auto& f : after["findings"]) EXPECT_EQ(f["area"], "cache") << what << ": " << f.dump();
        EXPECT_EQ(after["checked"]["photos_verified"], after["checked"]["photos"]) << what;
        std::size_t fitPhotos = 0;
        for (const auto& ph : json::parse(test::readText(p / "project.json"))["photos"]) fitPhotos += ph["role"] == "fit";
        if (fitPhotos >= 3) {
            const auto fit = test::runRelume({"fit", p.string()});
            EXPECT_EQ(fit.exitCode, 0) << what << ": " << fit.err;
        }
        fs::remove_all(p);
        if (HasFailure()) break;
    }
    for (const auto& [name, o] : outcomes)
        std::printf("  %-13s killed midway %3d (after its commit %3d, an uncommitted change taken back %3d), "
                    "finished before the kill %3d\n", name.c_str(), o.killed, o.committed, o.takenBack, o.finished);
}

// Each narrow window of a commit reached every time (RELUME_CRASH_AT, lib/pipeline/session_commit.cpp):
// before the journal entry the change is taken back by the next writer, byte for byte; after it,
// the change stands.
TEST(CrashAnywhere, EveryPointOfACommitIsTakenBackOrKept) {
    test::TempDir dir("relume-crash-points");
    const auto files = test::writeSphereAcquisition(dir.path(), 3, 96, 80, 8, 1, false);
    const fs::path base = dir / "base.relume";
    test::newFrontViewProject(base.string(), files);
    test::addFrontPhotos(base.string(), files, {files.fitPhotos.begin(), files.fitPhotos.begin() + 6});
    const std::string baseManifest = test::readText(base / "project.json");
    const auto baseState = test::snapshot(base / "photos");

    struct Case {
        std::string name;
        std::vector<std::string> args;
        std::vector<std::string> points;  // where it passes
    };
    const std::vector<std::string> single{"pending-written", "file-moved", "manifest-saved", "journal-appended"};
    const std::vector<Case> cases{
        {"photo remove", {"photo", "remove", "@", "1", "2", "3"}, single},
        {"undo", {"undo", "@"}, single},  // of the addition: six photos to the trash
        {"add-photo", {"add-photo", "@", "--view", "front", "--lp", files.lights.string(), files.fitPhotos[6].string(),
                       files.fitPhotos[7].string()}, {"pending-written", "manifest-saved", "journal-appended"}},
        {"lights", {"lights", "@", "--set", "1=0.3,0.2,0.9", "--set", "2=-0.3,0.2,0.9"},
         {"batch-change-saved", "journal-appended"}},
    };
    for (const auto& c : cases) {
        // The change as it is when it finishes.
        const fs::path done = dir / "done.relume";
        fs::remove_all(done);
        fs::copy(base, done, fs::copy_options::recursive);
        ASSERT_EQ(test::runRelume(withProject(c.args, done)).exitCode, 0) << c.name;
        const std::string doneManifest = test::readText(done / "project.json");
        for (const auto& point : c.points) {
            SCOPED_TRACE(c.name + " ended at " + point);
            const fs::path p = dir / "cut.relume";
            fs::remove_all(p);
            fs::copy(base, p, fs::copy_options::recursive);
            {
                test::ScopedEnv crash("RELUME_CRASH_AT", point.c_str());
                EXPECT_EQ(test::runRelume(withProject(c.args, p)).exitCode, 86) << "the process ended at that point";
            }
            const bool committed = point == "journal-appended";
            EXPECT_EQ(fs::exists(p / "journal.pending"), true);
            // As the crash left it: consistent, nothing lost.
            const auto cut = test::runRelume({"check", p.string(), "--json"});
            EXPECT_EQ(cut.exitCode, 0) << cut.out << cut.err;
            // The next writer (here check --repair) takes it back, or keeps it.
            const auto repaired = test::runRelume({"check", p.string(), "--repair", "--json"});
            EXPECT_EQ(repaired.exitCode, 0) << repaired.out << repaired.err;
            EXPECT_FALSE(fs::exists(p / "journal.pending"));
            EXPECT_EQ(test::readText(p / "project.json"), committed ? doneManifest : baseManifest);
            if (!committed) {
                EXPECT_EQ(test::snapshot(p / "photos"), baseState) << "every photo file back as it was";
                EXPECT_FALSE(fs::exists(p / "trash")) << "no trace of the change";
            }
            const json after = json::parse(test::runRelume({"check", p.string(), "--json"}).out);
            EXPECT_TRUE(after["findings"].empty()) << after.dump(2);
            EXPECT_EQ(after["checked"]["photos_verified"], after["checked"]["photos"]);
        }
    }
}
