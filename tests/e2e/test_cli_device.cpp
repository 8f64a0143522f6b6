// `--device` end to end: the same project fitted on the CPU and on the GPU (llvmpipe in CI), and a
// twin project whose photos the GPU projects, give the same samples, vertex states and
// control-photo PSNR; `info --device` says what each choice gives; a
// machine without any GL context falls back (auto) or refuses (gpu), leaving the project as it was.
#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>

#include "cli_run.h"
#include "support/test_support.h"

using namespace relume;
namespace fs = std::filesystem;
using test::relumeJson;
using test::runRelume;

namespace {

struct DeviceProject {
    test::TempDir dir{"relume-cli-device"};
    test::SphereAcquisition files = test::writeSphereAcquisition(dir.path(), 4, 320, 240, 12, 3, false);
    fs::path project = dir / "sphere.relume";

    DeviceProject() {
        EXPECT_EQ(runRelume({"new", project.string(), "--mesh", files.mesh.string()}).exitCode, 0);
        EXPECT_EQ(runRelume({"add-view", project.string(), "--camera", files.camera.string()}).exitCode, 0);
        std::vector<std::string> args = {"add-photo", project.string(), "--view", "0", "--lp", files.lights.string()};
        for (const auto& f : files.fitPhotoArgs()) args.push_back(f);
        EXPECT_EQ(runRelume(args).exitCode, 0);
        std::vector<std::string> control = {"add-photo", project.string(), "--view", "0", "--control", "--lp",
                                            files.lights.string()};
        for (const auto& f : files.controlPhotos) control.push_back(f.string());
        EXPECT_EQ(runRelume(control).exitCode, 0);
    }
};

// Hides every EGL vendor library from libglvnd for the scope: no GL context can be made.
struct NoGl {
    NoGl() { setenv("__EGL_VENDOR_LIBRARY_FILENAMES", "/nonexistent/egl_vendor.json", 1); }
    ~NoGl() { unsetenv("__EGL_VENDOR_LIBRARY_FILENAMES"); }
};

// The project fitted (and validated) on each device: the same vertex states and sample count, the
// same control-photo PSNR; returns the PSNRs (CPU, GPU).
std::pair<double, double> expectSameFitOnBothDevices(const fs::path& project, const nlohmann::json& cpu,
                                                     const nlohmann::json& gpu) {
    EXPECT_EQ(cpu["device"], "cpu");
    EXPECT_EQ(gpu["device"], "gpu");
    for (const char* key : {"fitted", "under_determined", "unobserved", "samples"}) EXPECT_EQ(cpu[key], gpu[key]) << key;
    EXPECT_GT(gpu["fitted"].get<int>(), 800);
    auto validateCpu = relumeJson({"validate", project.string(), "--device", "cpu", "--json"});
    auto validateGpu = relumeJson({"validate", project.string(), "--device", "gpu", "--json"});
    const double cpuPsnr = validateCpu["mean_psnr_srgb"].get<double>(), gpuPsnr = validateGpu["mean_psnr_srgb"].get<double>();
    EXPECT_NEAR(cpuPsnr, gpuPsnr, 1e-3);
    return {cpuPsnr, gpuPsnr};
}

}  // namespace

TEST(CliDevice, GpuAndCpuFitsAgree) {
    DeviceProject p;
    auto cpu = relumeJson({"fit", p.project.string(), "--device", "cpu", "--json"});
    auto gpu = relumeJson({"fit", p.project.string(), "--device", "gpu", "--json"});
    const auto [cpuPsnr, gpuPsnr] = expectSameFitOnBothDevices(p.project, cpu, gpu);
    EXPECT_GT(gpuPsnr, 30.0);
    EXPECT_EQ(cpu["photos_projected_gpu"], 0);

    // A second project whose photos the GPU projects (the first one's are cached by the CPU).
    DeviceProject q;
    auto projected = relumeJson({"fit", q.project.string(), "--device", "gpu", "--json"});
    EXPECT_EQ(projected["photos_projected_gpu"], 12);
    for (const char* key : {"fitted", "under_determined", "unobserved", "samples"})
        EXPECT_EQ(projected[key], cpu[key]) << key;
    auto validateProjected = relumeJson({"validate", q.project.string(), "--device", "gpu", "--json"});
    EXPECT_NEAR(validateProjected["mean_psnr_srgb"].get<double>(), cpuPsnr, 1e-3);

    // `suggest` scored on the GPU and on the CPU: the same ranking and scores.
    // (The light measure: the one whose scoring has a GPU twin.)
    auto suggestCpu = relumeJson({"suggest", p.project.string(), "--view", "0", "--measure", "light", "--json", "--device", "cpu"});
    auto suggestGpu = relumeJson({"suggest", p.project.string(), "--view", "0", "--measure", "light", "--json", "--device", "gpu"});
    ASSERT_EQ(suggestCpu.size(), suggestGpu.size());
    ASSERT_FALSE(suggestCpu.empty());
    for (std::size_t i = 0; i < suggestCpu.size(); ++i) {
        EXPECT_EQ(suggestCpu[i]["light_lp"], suggestGpu[i]["light_lp"]) << i;
        EXPECT_NEAR(suggestCpu[i]["score"].get<double>(), suggestGpu[i]["score"].get<double>(),
                    1e-5 * suggestCpu[i]["score"].get<double>()) << i;
    }

    // `render` on the GPU renderer and on the CPU's: the same PNG within one 8-bit level.
    const fs::path cpuPng = p.dir / "cpu.png", gpuPng = p.dir / "gpu.png";
    for (const auto& [device, png] : {std::pair{"cpu", cpuPng}, std::pair{"gpu", gpuPng}})
        ASSERT_EQ(runRelume({"render", p.project.string(), "--view", "0", "--light", "0.3,0.4,0.87", "--out", png.string(),
                             "--device", device}).exitCode, 0) << device;
    const cv::Mat a = cv::imread(cpuPng.string(), cv::IMREAD_UNCHANGED), b = cv::imread(gpuPng.string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(a.empty() || b.empty());
    EXPECT_LE(cv::norm(a, b, cv::NORM_INF), 1.0);
    EXPECT_GT(cv::countNonZero(a.reshape(1) > 0), 10000);
}

TEST(CliDevice, InfoSaysWhatEachChoiceGives) {
    auto gpu = relumeJson({"info", "--device", "gpu", "--json"});
    EXPECT_EQ(gpu["device"], "gpu");
    EXPECT_FALSE(gpu["gpu"]["renderer"].get<std::string>().empty());
    auto cpu = relumeJson({"info", "--device", "cpu", "--json"});
    EXPECT_EQ(cpu["device"], "cpu");
    EXPECT_TRUE(cpu["gpu"].is_null());
    auto automatic = relumeJson({"info", "--device", "--json"});
    EXPECT_EQ(automatic["asked"], "auto");
    // auto takes a hardware GPU only; on a software renderer it says why it stays on the CPU.
    if (gpu["gpu"]["software"].get<bool>()) {
        EXPECT_EQ(automatic["device"], "cpu");
        EXPECT_NE(automatic["notice"].get<std::string>().find("software"), std::string::npos);
    } else {
        EXPECT_EQ(automatic["device"], "gpu");
    }
}

TEST(CliDevice, WithoutAnyGlContextAutoFallsBackAndGpuIsRefused) {
    DeviceProject p;
    const NoGl noGl;
    const auto fallback = runRelume({"fit", p.project.string(), "--json"});
    ASSERT_EQ(fallback.exitCode, 0) << fallback.err;
    EXPECT_EQ(nlohmann::json::parse(fallback.out)["device"], "cpu");
    EXPECT_NE(fallback.err.find("relume: note: no OpenGL 4.3 context"), std::string::npos) << fallback.err;
    EXPECT_EQ(std::count(fallback.err.begin(), fallback.err.end(), '\n'), 1) << "one line: " << fallback.err;

    const auto before = test::snapshot(p.project);
    const auto refused = runRelume({"fit", p.project.string(), "--device", "gpu"});
    EXPECT_EQ(refused.exitCode, 1);
    EXPECT_NE(refused.err.find("relume: error: --device gpu: no OpenGL 4.3 context"), std::string::npos) << refused.err;
    EXPECT_EQ(test::snapshot(p.project), before);
}

// The GPU figures in one command (`bench --only gpu`: the speed workload on both devices, then the
// out-of-core refit) in their quick sizes: every GPU stage timed beside its CPU twin, and with a
// small memory budget the GPU refit runs in several vertex chunks and still equals the CPU's;
// without a GPU both GPU benches are refused.
TEST(CliDevice, GpuBenchTimesEveryStageAndChunksTheRefitAsTheCpu) {
    auto r = relumeJson({"bench", "--only", "gpu", "--quick", "--gpu-memory-budget", "64", "--json"});
    const auto& gpu = r["speed"]["gpu"];
    ASSERT_TRUE(gpu.is_object()) << r.dump();
    for (const char* stage : {"fit", "full_refit", "add_photo_refit", "project", "render", "suggest", "basis_fit",
                              "basis_rebuild", "basis_add_photo_refit"}) {
        EXPECT_GT(gpu[std::string(stage) + "_cpu_seconds"].get<double>(), 0.0) << stage;
        EXPECT_GT(gpu[std::string(stage) + "_gpu_seconds"].get<double>(), 0.0) << stage;
        EXPECT_GT(gpu[std::string(stage) + "_speedup"].get<double>(), 0.0) << stage;
    }
    const auto& s = r["scale"];
    ASSERT_TRUE(s.is_object()) << r.dump();
    EXPECT_EQ(s["vertices"], 1000000);
    EXPECT_EQ(s["photos"], 40);
    EXPECT_EQ(s["samples"], 40000000);
    EXPECT_GE(s["moment_chunks"].get<int>(), 4) << "64 MiB cannot hold 1M vertices × 40 photos at once";
    EXPECT_LT(s["fit_chunk_vertices"].get<int>(), 1000000);
    EXPECT_EQ(s["state_differs"], 0);
    EXPECT_LE(s["max_relative_coefficient_difference"].get<double>(), 1e-4);
    EXPECT_GT(s["compared_vertices"].get<int>(), 1000);
    for (const char* part : {"scale", "gpu"}) {
        const auto refused = runRelume({"bench", "--only", part, "--quick", "--device", "cpu"});
        EXPECT_EQ(refused.exitCode, 1) << part;
        EXPECT_NE(refused.err.find("needs a GPU"), std::string::npos) << refused.err;
        EXPECT_TRUE(refused.out.empty()) << part << ": refused before any work";
    }
}

// The alignment's renders rasterise on the GPU with --device gpu and give the CPU's refinement.
TEST(CliDevice, AlignOnTheGpuGivesTheCpusCamera) {
    DeviceProject p;
    const fs::path twin = p.dir / "twin.relume";
    fs::copy(p.project, twin, fs::copy_options::recursive);
    // Started from the true camera the refinement may find nothing better (exit 1): the report is
    // printed either way, and both devices must agree on it.
    auto align = [](const fs::path& project, const char* device) {
        const auto r = runRelume({"align", project.string(), "--view", "0", "--against", "geometry", "--levels",
                                  "80,160", "--device", device, "--json"});
        EXPECT_LE(r.exitCode, 1) << r.err;
        return nlohmann::json::parse(r.out);
    };
    const auto gpu = align(p.project, "gpu"), cpu = align(twin, "cpu");
    EXPECT_EQ(gpu["refinement"]["device"], "gpu");
    EXPECT_EQ(cpu["refinement"]["device"], "cpu");
    EXPECT_EQ(gpu["refinement"]["evaluations"], cpu["refinement"]["evaluations"]);
    EXPECT_NEAR(gpu["refinement"]["mi_after"].get<double>(), cpu["refinement"]["mi_after"].get<double>(), 1e-9);
    EXPECT_NEAR(gpu["camera"]["fx"].get<double>(), cpu["camera"]["fx"].get<double>(), 1e-9 * cpu["camera"]["fx"].get<double>());
}

// A basis model (hsh2 in the sRGB domain) fitted from its normal equations on the GPU and on the
// CPU: the same vertex states, and the same control-photo PSNR.
TEST(CliDevice, BasisModelFitsAgree) {
    DeviceProject p;
    auto cpu = relumeJson({"fit", p.project.string(), "--model", "hsh2", "--domain", "srgb", "--device", "cpu", "--json"});
    auto gpu = relumeJson({"fit", p.project.string(), "--device", "gpu", "--json"});
    EXPECT_EQ(gpu["model"], "hsh2");
    expectSameFitOnBothDevices(p.project, cpu, gpu);
}
