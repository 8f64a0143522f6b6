#include "synth/acquisition.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "io/camera_json.h"
#include "io/image_io.h"
#include "io/lp_file.h"
#include "model/light.h"
#include "synth/shapes.h"

// GCC 12 reports copies of std::optional<Sphere> as "maybe uninitialized" (a known false
// positive of its optional implementation at -O2); nothing here reads an empty optional.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

namespace relume::synth {
namespace fs = std::filesystem;

std::vector<Eigen::Vector3d> hemisphereLights(int count, double minElevationDeg,
                                              double maxElevationDeg, double offset, unsigned seed) {
    std::vector<Eigen::Vector3d> out;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> jitter(-0.15, 0.15);
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    const double zMin = std::sin(minElevationDeg * std::numbers::pi / 180.0);
    const double zMax = std::sin(maxElevationDeg * std::numbers::pi / 180.0);
    for (int i = 0; i < count; ++i) {
        // Uniform in z = sin(elevation) gives uniform density on the sphere's zone.
        const double f = std::clamp((i + 0.5 + offset + jitter(rng)) / count, 0.0, 1.0);
        const double z = zMin + (zMax - zMin) * f;
        const double phi = golden * (i + offset * 7.0);
        const double r = std::sqrt(std::max(0.0, 1 - z * z));
        out.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
    }
    return out;
}

Expected<AcquisitionFiles> writeAcquisition(const fs::path& folder, const model::Mesh& mesh,
                                            const Material& material, const AcquisitionSpec& spec,
                                            const Job& job) {
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) return fail(folder.string() + ": cannot create the folder (" + ec.message() + ")");
    AcquisitionFiles files;
    files.folder = folder;
    files.view = frameMesh(mesh, spec.viewFrom, spec.up, spec.width, spec.height, spec.fovYDeg, spec.fill);
    SyntheticPhotoOptions photoOptions = spec.photo;
    if (spec.chromeSphere) photoOptions.sphere = placeSphereInCorner(mesh, files.view);
    files.sphere = photoOptions.sphere;

    files.camera = folder / "camera.json";
    if (auto st = io::writeCameraFile(files.camera, files.view); !st) return std::unexpected(st.error());

    const auto fitLights = hemisphereLights(spec.fitLights, spec.minElevationDeg, spec.maxElevationDeg, 0.0, spec.seed);
    const auto controlLights =
        hemisphereLights(spec.controlLights, spec.minElevationDeg, spec.maxElevationDeg, 0.5, spec.seed + 1000);
    std::vector<io::LpEntry> entries;
    const int total = spec.fitLights + spec.controlLights;
    for (int i = 0; i < total; ++i) {
        job.checkCancelled();
        const bool control = i >= spec.fitLights;
        const int k = control ? i - spec.fitLights : i;
        const Eigen::Vector3d lp = control ? controlLights[k] : fitLights[k];
        char name[64];
        std::snprintf(name, sizeof name, "%s_%03d.png", control ? "control" : "photo", k);
        SyntheticPhotoOptions options = photoOptions;
        if (control && spec.controlsFromMesh) options.analyticObject.reset();
        const cv::Mat img =
            renderSyntheticPhoto(mesh, material, files.view, model::lpToWorld(lp, files.view), options, job);
        cv::Mat clipped;
        cv::min(cv::max(img, 0.0), 1.0, clipped);
        const fs::path path = folder / name;
        const Status st = spec.sixteenBit ? io::writeLinear16(path, clipped) : io::writeSrgbPng(path, clipped);
        if (!st) return std::unexpected(st.error());
        (control ? files.controlPhotos : files.fitPhotos).push_back(path);
        entries.push_back({name, name, lp, 1.0});
        job.report(static_cast<double>(i + 1) / total, "rendering synthetic photos");
    }
    files.lights = folder / "lights.lp";
    if (auto st = io::writeLp(files.lights, entries); !st) return std::unexpected(st.error());
    return files;
}

}  // namespace relume::synth
