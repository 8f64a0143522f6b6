#pragma once
// Import of an RTI capture (a folder of photos with one .lp file) as a project. With a mesh and
// a camera, the photos are simply added to that view. Without, the geometry comes from the photos
// themselves: robust photometric stereo gives per-pixel normals, which are integrated into a
// relief mesh with about one vertex per pixel, seen by a frontal camera (relief/relief_mesh.h).
// A flat plane would not do: x = R·E would then depend on the light's elevation only.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/job.h"
#include "pipeline/session.h"

namespace relume::pipeline {

struct RtiImportOptions {
    std::optional<std::filesystem::path> mesh, camera;  // both or neither
    int controlEvery = 0;  // every k-th photo (k−1, 2k−1, …) becomes a control photo; 0: none
    // Or these positions (0-based, in .lp order, counting only entries whose image exists).
    std::vector<int> controlAt;
    int step = 1;          // relief mesh: one vertex every `step` pixels
    model::Settings settings;
};

struct RtiImportResult {
    Session session;
    std::vector<std::string> notes;
    std::size_t fitPhotos = 0, controlPhotos = 0;
    bool reliefBuilt = false;
};

Expected<RtiImportResult> importRti(const std::filesystem::path& projectFolder,
                                    const std::filesystem::path& rtiFolder,
                                    const RtiImportOptions& options, const Job& job = Job::quiet());

}  // namespace relume::pipeline
