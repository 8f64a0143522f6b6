#include "support/test_support.h"

#include <cstdio>
#include <cstdlib>

#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>

#include "io/mesh_io.h"
#include "io/ply_export.h"
#include "lab/align_experiments.h"
#include "synth/acquisition.h"
#include "synth/shapes.h"
#include <fstream>
#include <sstream>

namespace relume::test {
namespace fs = std::filesystem;

TempDir::TempDir(const std::string& tag) {
    static std::atomic<int> counter{0};
    m_path = fs::temp_directory_path() /
             (tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::remove_all(m_path);
    fs::create_directories(m_path);
}

TempDir::~TempDir() {
    std::error_code ec;
    fs::remove_all(m_path, ec);
}

model::Camera sceauxCamera(int image) {
    auto cameras = lab::readSceauxCameras(dataPath("sceaux/cameras_from_scene_mvs.json"));
    EXPECT_TRUE(cameras) << cameras.error().message;
    EXPECT_LT(image, static_cast<int>(cameras->size()));
    return (*cameras)[static_cast<std::size_t>(image)];
}

ScopedEnv::ScopedEnv(const char* name, const char* value) : m_name(name) {
    if (const char* old = std::getenv(name)) m_old = old;
    if (value) ::setenv(name, value, 1);
    else ::unsetenv(name);
}

ScopedEnv::~ScopedEnv() {
    if (m_old) ::setenv(m_name.c_str(), m_old->c_str(), 1);
    else ::unsetenv(m_name.c_str());
}

ScopedCwd::ScopedCwd(const fs::path& to) : m_old(fs::current_path()) { fs::current_path(to); }

ScopedCwd::~ScopedCwd() {
    std::error_code ec;
    fs::current_path(m_old, ec);
}

fs::path samplePath(const std::string& relative) { return fs::path(RELUME_SAMPLE_DATA_DIR) / relative; }

fs::path dataPath(const std::string& relative) {
    const fs::path p = fs::path(RELUME_TEST_DATA_DIR) / relative;
    if (fs::exists(p)) return p;
    const char* ci = std::getenv("CI");
    const bool underCi = ci && std::string(ci) == "true";
    // Outside CI, a clone without the shared data skips the tests that need it. gtest cannot skip
    // from a helper, so when ctest runs this one test (as it runs each), the process ends here with
    // gtest's skip marker, which ctest reads (SKIP_REGULAR_EXPRESSION of gtest_discover_tests).
    if (!underCi && ::testing::UnitTest::GetInstance()->test_to_run_count() == 1) {
        std::printf("[  SKIPPED ] needs the shared data %s, which is absent (shared/data/README.md: a folder "
                    "beside the source tree; under CI=true its absence fails)\n", p.string().c_str());
        std::fflush(stdout);
        std::_Exit(0);
    }
    ADD_FAILURE() << "test data missing: " << p << " (the shared data folder must sit beside the source tree"
                  << (underCi ? "; CI must have it" : "; run the tests through ctest to have such tests skipped")
                  << ")";
    return p;
}

Snapshot snapshot(const fs::path& folder) {
    Snapshot s;
    if (!fs::exists(folder)) return s;
    for (const auto& e : fs::recursive_directory_iterator(folder)) {
        const std::string rel = fs::relative(e.path(), folder).string();
        if (e.is_directory()) s[rel + "/"] = "";
        else s[rel] = std::to_string(std::hash<std::string>{}(readText(e.path())));
    }
    return s;
}

void writeText(const fs::path& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
}

std::string readText(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

CliResult runCli(const std::string& binary, const std::vector<std::string>& args) {
    static std::atomic<int> counter{0};
    const fs::path tmp = fs::temp_directory_path();
    const std::string tag = std::to_string(::getpid()) + "-" + std::to_string(counter++);
    const fs::path outFile = tmp / ("relume-cli-out-" + tag), errFile = tmp / ("relume-cli-err-" + tag);
    std::string cmd = "'" + binary + "'";
    for (const auto& a : args) {
        std::string quoted;
        for (char c : a) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
        cmd += " '" + quoted + "'";
    }
    cmd += " >'" + outFile.string() + "' 2>'" + errFile.string() + "' </dev/null";
    const int status = std::system(cmd.c_str());
    CliResult r;
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = readText(outFile);
    r.err = readText(errFile);
    fs::remove(outFile);
    fs::remove(errFile);
    return r;
}

std::vector<std::string> SphereAcquisition::fitPhotoArgs() const {
    std::vector<std::string> out;
    for (const auto& p : fitPhotos) out.push_back(p.string());
    return out;
}

SphereAcquisition writeSphereAcquisition(const fs::path& folder, int subdivisions, int width, int height,
                                         int fitLights, int controlLights, bool chromeSphere) {
    const auto sphere = synth::makeIcosphere(subdivisions);
    SphereAcquisition a;
    a.mesh = folder / "sphere.ply";
    EXPECT_TRUE(io::writeMeshPly(a.mesh, sphere));
    const auto material = synth::CoefficientMaterial::smooth(sphere, model::ReflectanceModel::CosCubic);
    synth::AcquisitionSpec spec;
    spec.width = width;
    spec.height = height;
    spec.fitLights = fitLights;
    spec.controlLights = controlLights;
    spec.chromeSphere = chromeSphere;
    auto files = synth::writeAcquisition(folder / "acq", sphere, material, spec);
    EXPECT_TRUE(files) << files.error().message;
    if (!files) return a;
    a.camera = files->camera;
    a.lights = files->lights;
    a.fitPhotos = files->fitPhotos;
    a.controlPhotos = files->controlPhotos;
    return a;
}

TmpfsMount::TmpfsMount(const fs::path& path, const std::string& size) : m_path(path) {
    fs::create_directories(path);
    const std::string options = "size=" + size;
    m_ok = ::mount("tmpfs", path.c_str(), "tmpfs", 0, options.c_str()) == 0;
}

TmpfsMount::~TmpfsMount() {
    if (m_ok) ::umount2(m_path.c_str(), MNT_DETACH);
}

bool TmpfsMount::remountReadOnly() {
    return m_ok && ::mount("tmpfs", m_path.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, nullptr) == 0;
}

}  // namespace relume::test
