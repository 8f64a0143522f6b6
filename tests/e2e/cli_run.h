#pragma once
// The relume binary under test (RELUME_CLI, set by the test_cli target; $RELUME_TEST_CLI runs the
// same tests against another build, e.g. an installed package or an earlier version): run it, or
// run it and parse its --json document, failing the test when it exits non-zero or prints no JSON.
#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support/test_support.h"

namespace relume::test {

inline CliResult runRelume(const std::vector<std::string>& args) {
    const char* other = std::getenv("RELUME_TEST_CLI");
    return runCli(other && *other ? other : RELUME_CLI, args);
}

inline nlohmann::json relumeJson(const std::vector<std::string>& args) {
    auto r = runRelume(args);
    EXPECT_EQ(r.exitCode, 0) << args.front() << ": " << r.err;
    auto j = nlohmann::json::parse(r.out, nullptr, false);
    EXPECT_FALSE(j.is_discarded()) << r.out;
    return j;
}

// A new project at `project` on the acquisition's mesh, with one view "front" (its camera).
inline void newFrontViewProject(const std::string& project, const SphereAcquisition& files) {
    EXPECT_EQ(runRelume({"new", project, "--mesh", files.mesh.string()}).exitCode, 0);
    EXPECT_EQ(runRelume({"add-view", project, "--camera", files.camera.string(), "--name", "front"}).exitCode, 0);
}

// `photos` added to view "front" with the acquisition's .lp lights (as control photos with `control`).
inline void addFrontPhotos(const std::string& project, const SphereAcquisition& files,
                           const std::vector<std::filesystem::path>& photos, bool control = false) {
    std::vector<std::string> args = {"add-photo", project, "--view", "front", "--lp", files.lights.string()};
    if (control) args.push_back("--control");
    for (const auto& f : photos) args.push_back(f.string());
    EXPECT_EQ(runRelume(args).exitCode, 0);
}

}  // namespace relume::test
