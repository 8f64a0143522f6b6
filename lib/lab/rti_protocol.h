#pragma once
// The RTI comparison protocol (docs/method.md "Reflectance models"): an RTI folder imported through
// `import-rti` (relief by photometric stereo) with the photos at .lp positions 2, 8, …, 44 held out
// as control photos, every candidate model fitted on the rest and scored as the RTI tools are:
// every second pixel of each control photo in both directions, 8-bit sRGB, the mean of the
// per-photo PSNR.
#include <filesystem>
#include <vector>

#include "base/error.h"
#include "base/job.h"
#include "model/reflectance.h"

namespace relume::lab {

// 2, 8, 14, 20, 26, 32, 38, 44.
std::vector<int> rtiProtocolControlPositions();

struct RtiCandidateResult {
    model::ReflectanceModel model;
    model::FitDomain domain;
    bool automatic = false;  // the `auto` choice (the model and domain it picked)
    double psnrSrgb = 0;     // mean over the control photos
    double fitSeconds = 0;
    std::size_t fitted = 0, underDetermined = 0, unobserved = 0;
};

struct RtiProtocolResult {
    std::size_t fitPhotos = 0, controlPhotos = 0, vertices = 0;
    std::vector<RtiCandidateResult> candidates;
};

struct RtiCandidate {
    model::ReflectanceModel model;
    model::FitDomain domain;
};

// Imports into `folder` (replaced), then fits and scores each candidate, and `auto` when asked.
Expected<RtiProtocolResult> runRtiProtocol(const std::filesystem::path& folder,
                                           const std::filesystem::path& rtiFolder,
                                           const std::vector<RtiCandidate>& candidates, bool withAuto,
                                           const Job& job = Job::quiet());

}  // namespace relume::lab
