// kill -9 in the middle of a download: reopened, the project holds every completed shot, whole,
// and no trace of the cut one but a partial file in incoming/, which the next capture removes.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>

#include "capture/capture_fixture.h"
#include "pipeline/capture_run.h"
#include "capture/staging.h"
#include "support/fault_camera.h"

extern char** environ;

namespace relume {
namespace {
namespace fs = std::filesystem;

TEST(CaptureCrash, KillDuringADownloadLosesNoCompletedShotAndRegistersNoPartialOne) {
    test::TempDir dir("relume-capture-crash");
    const fs::path project = dir / "p.relume";
    { auto s = test::makeCaptureProject(project); }  // closed: the helper takes the lock
    const auto& scene = test::captureScene();
    std::vector<std::string> args{CAPTURE_CRASH_HELPER, project.string(), scene.jpegs[0].string(),
                                  scene.jpegs[1].string(), scene.jpegs[2].string()};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    int out[2];
    ASSERT_EQ(::pipe(out), 0);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&actions, out[0]);
    pid_t pid = 0;
    ASSERT_EQ(posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
    ::close(out[1]);

    std::string said;
    char buffer[256];
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (said.find("stalled") == std::string::npos && std::chrono::steady_clock::now() < end) {
        const ssize_t n = ::read(out[0], buffer, sizeof buffer);
        if (n <= 0) break;
        said.append(buffer, static_cast<std::size_t>(n));
    }
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ::close(out[0]);
    ASSERT_NE(said.find("stalled"), std::string::npos) << said;
    ASSERT_NE(said.find("shot 2 done, photos 2"), std::string::npos) << said;

    auto s = pipeline::Session::open(project);
    ASSERT_TRUE(s) << s.error().message;
    ASSERT_EQ(s->project().photos.size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) {
        const auto& p = s->project().photos[i];
        EXPECT_EQ(p.originalName, scene.jpegs[i].filename().string());
        EXPECT_EQ(test::fileBytes((project / p.file).string()), test::fileBytes(scene.jpegs[i].string()))
            << "whole, byte for byte";
        EXPECT_TRUE(p.lightLp) << "its light was found before the crash";
    }
    std::size_t inPhotos = 0;
    for (const auto& e : fs::directory_iterator(project / "photos")) inPhotos += e.is_regular_file();
    EXPECT_EQ(inPhotos, 2u) << "no file of the cut shot among the photos";

    pipeline::CaptureRun run(*s, {}, {});
    const capture::Recovery r = run.recover();
    EXPECT_TRUE(r.complete.empty());
    ASSERT_EQ(r.partialsRemoved.size(), 1u);
    EXPECT_TRUE(r.partialsRemoved[0].ends_with(scene.jpegs[2].filename().string() + ".partial")) << r.partialsRemoved[0];
    EXPECT_EQ(s->project().photos.size(), 2u);
}

}  // namespace
}  // namespace relume
