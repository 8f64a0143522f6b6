#pragma once
// The project folder NAME.relume/:
//   project.json          the manifest (schema below, versioned by "schema")
//   mesh/                 a copy of the user's mesh, never modified
//   photos/               copies of the original photos, never modified
//   charts/               copies of separate colour-chart photos
//   cache/                derived data (samples, fits) that can always be rebuilt
//   project.lock          who writes the project now (io/project_lock.h)
// Saving writes project.json atomically; opening a manifest from a newer schema fails.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>
#include <nlohmann/json.hpp>

#include "base/error.h"
#include "model/project.h"

namespace relume::io {

constexpr const char* kManifestName = "project.json";

// With `readNewer`, a manifest of a newer schema is read for the fields this version knows (for a
// read-only look: what the newer version added is not there); otherwise it fails (NewerSchema).
Expected<model::Project> projectFromJson(const nlohmann::json& j, bool readNewer = false);
// The "settings" object of the manifest (also what `relume info --json` shows).
nlohmann::json settingsToJson(const model::Settings& s);
nlohmann::json modelSelectionToJson(const model::ModelSelection& selection);
// A sphere outline as the manifest stores it: {"center":[x,y],"radius","rim_residual",
// "rim_points","ellipse":null|{"a","b","angle"}} (pixels, radians).
nlohmann::json sphereToJson(const model::SphereOutline& o);
// A view's colour correction as the manifest stores it (docs/project-format.md "Project file"): "model",
// "space", "matrix" (3 rows), "offset", "curve", "gamma", "chart_file", "chart_photo", "reference",
// "delta_e_before", "delta_e_after", "patches_used", "chart_corners", "mask_chart".
nlohmann::json colorCorrectionToJson(const model::ColorCorrection& c);
nlohmann::json projectToJson(const model::Project& p);

// Fails when the folder has no manifest, the manifest is corrupt, or its schema is newer (unless
// `readNewer`, projectFromJson).
Expected<model::Project> loadProject(const std::filesystem::path& folder, bool readNewer = false);
Status saveProject(const std::filesystem::path& folder, const model::Project& p);
// The bytes saveProject writes.
std::string manifestText(const model::Project& p);

std::filesystem::path cacheFolder(const std::filesystem::path& projectFolder);

// The lock file that says which process writes the project (io/project_lock.h).
constexpr const char* kLockName = "project.lock";

// Refuses an output path that a command would write (a file, or a folder it writes into) when it
// lands on the project's own files: the project folder itself, the manifest (and its temporary
// copies), the lock, mesh/, photos/, charts/ or cache/, also through symbolic or hard links. Other
// paths inside the project folder are the user's own. `allowed`: a folder in the project's cache
// that the command writes by default (cache/validation for error maps), where it may also be asked
// to (check the default path too: a link there is followed).
// `option` names the output in the message ("--ply").
Status checkOutputPath(const std::filesystem::path& projectFolder, const std::filesystem::path& output,
                       const std::string& option, const std::filesystem::path& allowed = {});
// Refuses two outputs of one command that resolve to the same path: {option, path} pairs, empty
// paths ignored.
Status checkDistinctOutputs(const std::vector<std::pair<std::string, std::filesystem::path>>& outputs);

}  // namespace relume::io
