#include "lab/align_experiments.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>

#include "align/occlusion.h"
#include "align/reprojection.h"
#include "io/mesh_io.h"
#include "synth/acquisition.h"
#include "synth/materials.h"

namespace relume::lab {
using namespace relume::pipeline;
namespace fs = std::filesystem;

void AlignExperiment::summarise() {
    photos.clear();
    for (const auto& t : trials) {
        auto it = std::find_if(photos.begin(), photos.end(), [&](const auto& p) { return p.photo == t.photo; });
        if (it == photos.end()) {
            photos.push_back({t.photo});
            it = photos.end() - 1;
        }
    }
    for (auto& p : photos) {
        std::vector<double> d;
        double seconds = 0;
        for (const auto& t : trials)
            if (t.photo == p.photo) {
                d.push_back(t.finalPx);
                seconds += t.seconds;
                if (t.finalPx <= thresholdPx) ++p.within;
            }
        std::sort(d.begin(), d.end());
        p.trials = d.size();
        p.medianPx = d[d.size() / 2];
        p.p90Px = d[std::min(d.size() - 1, static_cast<std::size_t>(0.9 * static_cast<double>(d.size())))];
        p.maxPx = d.back();
        p.meanSeconds = seconds / static_cast<double>(d.size());
    }
}

Expected<std::vector<model::Camera>> readSceauxCameras(const fs::path& file) {
    std::ifstream in(file);
    if (!in) return fail("cannot read " + file.string());
    const auto j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded()) return fail(file.string() + " is not valid JSON");
    try {
        const auto& cam = j.at("platforms").at(0).at("cameras").at(0);
        const auto K = cam.at("K").get<std::vector<double>>();
        model::Camera base;
        base.width = cam.at("width").get<int>();
        base.height = cam.at("height").get<int>();
        base.fx = K.at(0);
        base.fy = K.at(4);
        base.cx = K.at(2);
        base.cy = K.at(5);
        // Image i of the scene (images/0000i.jpg) has the pose its entry names.
        std::vector<model::Camera> out;
        for (const auto& image : j.at("images")) {
            const auto& pose = j.at("platforms").at(0).at("poses").at(image.at("poseID").get<std::size_t>());
            const auto R = pose.at("R_world_to_cam_rowmajor").get<std::vector<double>>();
            const auto C = pose.at("C_camera_center_world").get<std::vector<double>>();
            model::Camera c = base;
            for (int r = 0; r < 3; ++r)
                for (int k = 0; k < 3; ++k) c.R(r, k) = R.at(static_cast<std::size_t>(3 * r + k));
            c.t = -c.R * Eigen::Vector3d(C.at(0), C.at(1), C.at(2));
            out.push_back(c);
        }
        return out;
    } catch (const nlohmann::json::exception& e) {
        return fail(file.string() + ": " + e.what());
    }
}

namespace {

// Perturbs the reference `starts` times and refines each start; appends the trials.
void runTrials(const std::string& name, const model::Mesh& mesh, const align::VertexOcclusion& occlusion,
               const cv::Mat& photo, const model::Camera& reference, const AlignExperimentSpec& spec,
               std::mt19937& rng, AlignExperiment& out, const Job& job, const TrialCallback& onTrial,
               const align::PhotoTexture* aligned = nullptr) {
    const double distance = sceneDistance(mesh, reference);
    for (int s = 0; s < spec.starts; ++s) {
        job.checkCancelled();
        const model::Camera start = perturbCamera(reference, spec.perturbation, distance, rng);
        AlignTrial t;
        t.photo = name;
        t.start = s;
        t.startPx = align::reprojectionDistance(mesh, reference, start).mean;
        auto r = align::refineByMutualInformation(mesh, occlusion, photo, start, spec.refine, job, aligned, spec.raster);
        if (r) {
            t.converged = r->converged;
            // Judged on what the refinement produced, converged or not (a refusal keeps the start).
            t.finalPx = align::reprojectionDistance(mesh, reference, r->camera).mean;
            t.miBefore = r->miBefore;
            t.miAfter = r->miAfter;
            t.evaluations = r->evaluations;
            t.seconds = r->seconds;
        } else {
            t.finalPx = t.startPx;
        }
        out.trials.push_back(t);
        if (onTrial) onTrial(t);
    }
}

}  // namespace

Expected<AlignExperiment> runSceauxAlignment(const fs::path& folder, const AlignExperimentSpec& spec, const Job& job,
                                             const TrialCallback& onTrial) {
    auto cameras = readSceauxCameras(folder / "cameras_from_scene_mvs.json");
    if (!cameras) return std::unexpected(cameras.error());
    auto loaded = io::loadMesh(folder / (spec.refinedMesh ? "scene_mesh_refine.ply" : "scene_mesh.ply"));
    if (!loaded) return std::unexpected(loaded.error());
    // Compared with photos, the refinement needs no occlusion.
    const align::VertexOcclusion occlusion =
        spec.againstAlignedPhotos ? align::VertexOcclusion{} : align::computeOcclusion(loaded->mesh, {}, job);
    AlignExperiment out;
    out.name = spec.againstAlignedPhotos ? "sceaux-photos" : "sceaux";
    out.region = spec.refine.region;
    out.thresholdPx = 2;
    std::mt19937 rng(spec.seed);
    // The scene has 11 images; the sample ships 7 of them.
    auto photoName = [](int i) {
        char name[16];
        std::snprintf(name, sizeof name, "%05d.jpg", i);
        return std::string(name);
    };
    std::vector<int> photos = spec.photos;
    if (photos.empty())
        for (int i = 0; i < static_cast<int>(cameras->size()); ++i)
            if (fs::exists(folder / "images" / photoName(i))) photos.push_back(i);
    std::vector<int> shipped;
    for (int i = 0; i < static_cast<int>(cameras->size()); ++i)
        if (fs::exists(folder / "images" / photoName(i))) shipped.push_back(i);
    for (int i : photos) {
        if (i < 0 || i >= static_cast<int>(cameras->size())) return fail("no sceaux photo " + std::to_string(i));
        const std::string name = photoName(i);
        auto photo = loadAlignmentPhoto(folder / "images" / name);
        if (!photo) return std::unexpected(photo.error());
        align::PhotoTexture aligned;
        if (spec.againstAlignedPhotos)
            for (int j : shipped) {
                if (j == i) continue;
                auto other = loadAlignmentPhoto(folder / "images" / photoName(j));
                if (!other) return std::unexpected(other.error());
                aligned.add(loaded->mesh, (*cameras)[static_cast<std::size_t>(j)], *other, job.threads());
            }
        runTrials(name, loaded->mesh, occlusion, *photo, (*cameras)[static_cast<std::size_t>(i)], spec, rng, out, job,
                  onTrial, &aligned);
    }
    out.summarise();
    return out;
}

Expected<AlignExperiment> runSyntheticAlignment(const fs::path& bunnyMesh, const fs::path& work,
                                                const AlignExperimentSpec& spec, const Job& job,
                                                const TrialCallback& onTrial) {
    auto loaded = io::loadMesh(bunnyMesh);
    if (!loaded) return std::unexpected(loaded.error());
    const auto material = synth::LambertGgxMaterial::procedural(loaded->mesh);
    synth::AcquisitionSpec a;
    a.width = spec.syntheticWidth;
    a.height = spec.syntheticHeight;
    a.fitLights = 1;
    a.controlLights = 0;
    a.chromeSphere = false;
    // The alignment photo is lit from near the camera, as a careful operator takes it: a light
    // from the side darkens one flank to the background's black and pulls the silhouette in.
    a.minElevationDeg = 80;
    a.maxElevationDeg = 85;
    auto files = synth::writeAcquisition(work, loaded->mesh, material, a, job);
    if (!files) return std::unexpected(files.error());
    auto photo = loadAlignmentPhoto(files->fitPhotos.front());
    if (!photo) return std::unexpected(photo.error());
    const align::VertexOcclusion occlusion = align::computeOcclusion(loaded->mesh, {}, job);
    AlignExperiment out;
    out.name = "synthetic-bunny";
    out.region = spec.refine.region;
    out.thresholdPx = 0.5;
    std::mt19937 rng(spec.seed);
    runTrials("bunny", loaded->mesh, occlusion, *photo, files->view, spec, rng, out, job, onTrial);
    out.summarise();
    return out;
}

}  // namespace relume::lab
