#pragma once
// Accuracy of the mutual-information alignment, shared by `relume bench` and the tests: each
// photo's reference camera is perturbed at random (2°, 2 % of the distance, 3 % focal by
// default), refined, and judged by the mean reprojection distance of the mesh's vertices to
// their positions under the reference camera (full resolution).
//   real:      shared/data/sceaux (photogrammetric cameras of 7 photos of a facade);
//   synthetic: the project's renderer, the bunny with the realistic Lambert + GGX material.
#include <filesystem>
#include <string>
#include <vector>

#include "align/mi_refine.h"
#include "base/error.h"
#include "base/job.h"
#include "pipeline/alignment.h"

namespace relume::lab {

struct AlignExperimentSpec {
    std::vector<int> photos;  // sceaux photo indices 0..6; empty: all
    int starts = 20;          // random perturbations per photo
    unsigned seed = 11;
    pipeline::CameraPerturbation perturbation;
    align::MiRefineOptions refine;
    bool refinedMesh = true;  // sceaux: the 87,685-vertex mesh (else the 7,378-vertex one)
    // sceaux: compare each photo with the mesh textured by the other photos at their reference
    // cameras (a project whose other views are aligned) instead of with geometric renders.
    bool againstAlignedPhotos = false;
    raster::IdRaster raster;  // where the renders rasterise the mesh (the CPU by default)
    int syntheticWidth = 1280, syntheticHeight = 960;
};

struct AlignTrial {
    std::string photo;
    int start = 0;
    double startPx = 0, finalPx = 0;  // mean reprojection distance to the reference, before/after
    bool converged = false;
    double miBefore = 0, miAfter = 0;
    int evaluations = 0;
    double seconds = 0;
};

struct AlignPhotoSummary {
    std::string photo;
    std::size_t trials = 0, within = 0;  // within: final ≤ threshold
    double medianPx = 0, p90Px = 0, maxPx = 0, meanSeconds = 0;
};

struct AlignExperiment {
    std::string name;
    align::MiRegion region = align::MiRegion::Frame;
    double thresholdPx = 2;
    std::vector<AlignTrial> trials;
    std::vector<AlignPhotoSummary> photos;
    void summarise();
};

// `onTrial` is called after each trial (progress printing).
using TrialCallback = std::function<void(const AlignTrial&)>;

Expected<AlignExperiment> runSceauxAlignment(const std::filesystem::path& sceauxFolder, const AlignExperimentSpec& spec,
                                             const Job& job = Job::quiet(), const TrialCallback& onTrial = {});
Expected<AlignExperiment> runSyntheticAlignment(const std::filesystem::path& bunnyMesh, const std::filesystem::path& work,
                                                const AlignExperimentSpec& spec, const Job& job = Job::quiet(),
                                                const TrialCallback& onTrial = {});

// The cameras of shared/data/sceaux/cameras_from_scene_mvs.json (OpenMVS: x = K·R·(X − C)),
// one per image of the scene in its order (image i is images/0000i.jpg; not all are shipped).
Expected<std::vector<model::Camera>> readSceauxCameras(const std::filesystem::path& file);

}  // namespace relume::lab
