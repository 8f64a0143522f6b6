#pragma once
// Helpers for tests: temporary folders, the shared real data, folder snapshots (to prove that a
// failed command left a project exactly as it was) and running the CLI.
#include <filesystem>
#include <optional>
#include <map>
#include <string>
#include <vector>

#include "model/camera.h"

namespace relume::synth {
struct AcquisitionFiles;
}

namespace relume::test {

// A fresh folder under the system temp folder, removed at the end of the scope.
class TempDir {
public:
    explicit TempDir(const std::string& tag = "relume-test");
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return m_path; }
    std::filesystem::path operator/(const std::string& name) const { return m_path / name; }

private:
    std::filesystem::path m_path;
};

// Sets an environment variable (or unsets it, given nullptr) for a scope, and restores it after.
class ScopedEnv {
public:
    ScopedEnv(const char* name, const char* value);
    ~ScopedEnv();
    ScopedEnv(const ScopedEnv&) = delete;
    ScopedEnv& operator=(const ScopedEnv&) = delete;

private:
    std::string m_name;
    std::optional<std::string> m_old;
};

// This process's working folder for a scope (`relume demo` writes into ./relume-demo).
class ScopedCwd {
public:
    explicit ScopedCwd(const std::filesystem::path& to);
    ~ScopedCwd();
    ScopedCwd(const ScopedCwd&) = delete;
    ScopedCwd& operator=(const ScopedCwd&) = delete;

private:
    std::filesystem::path m_old;
};

// A path under the sample data that ships in the source tree (data/, data/README.md).
std::filesystem::path samplePath(const std::string& relative);

// A path under shared/data; fails the current test (with the path) when it does not exist.
std::filesystem::path dataPath(const std::string& relative);

// The photogrammetric camera of sceaux photo `image` (0–6), from shared/data/sceaux.
model::Camera sceauxCamera(int image);

// Every file and folder under a folder with a hash of its content, for before/after comparisons.
using Snapshot = std::map<std::string, std::string>;
Snapshot snapshot(const std::filesystem::path& folder);

struct CliResult {
    int exitCode = -1;
    std::string out, err;
};
// Runs the relume binary with the arguments (each quoted), capturing stdout and stderr.
CliResult runCli(const std::string& binary, const std::vector<std::string>& args);

void writeText(const std::filesystem::path& path, const std::string& text);
std::string readText(const std::filesystem::path& path);

// A synthetic acquisition of an icosphere with a smooth cos-cubic material: the mesh as
// `folder`/sphere.ply, photos, camera.json and lights.lp in `folder`/acq.
struct SphereAcquisition {
    std::filesystem::path mesh;
    std::filesystem::path camera, lights;
    std::vector<std::filesystem::path> fitPhotos, controlPhotos;
    std::vector<std::string> fitPhotoArgs() const;
};
SphereAcquisition writeSphereAcquisition(const std::filesystem::path& folder, int subdivisions, int width,
                                         int height, int fitLights, int controlLights, bool chromeSphere);

// A small tmpfs mounted at `path` (needs root); unmounted at the end of the scope.
class TmpfsMount {
public:
    TmpfsMount(const std::filesystem::path& path, const std::string& size);
    ~TmpfsMount();
    bool ok() const { return m_ok; }
    bool remountReadOnly();

private:
    std::filesystem::path m_path;
    bool m_ok = false;
};

}  // namespace relume::test
