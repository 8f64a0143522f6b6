#pragma once
// The project folder NAME.relume/:
//   project.json          the manifest (schema below, versioned by "schema")
//   mesh/                 a copy of the user's mesh, never modified
//   photos/               copies of the original photos, never modified
//   cache/                derived data (samples, fits) that can always be rebuilt
// Saving writes project.json atomically; opening a manifest from a newer schema fails.
#include <filesystem>
#include <nlohmann/json.hpp>

#include "base/error.h"
#include "model/project.h"

namespace relume::io {

constexpr const char* kManifestName = "project.json";

Expected<model::Project> projectFromJson(const nlohmann::json& j);
// The "settings" object of the manifest (also what `relume info --json` shows).
nlohmann::json settingsToJson(const model::Settings& s);
nlohmann::json modelSelectionToJson(const model::ModelSelection& selection);
// A sphere outline as the manifest stores it: {"center":[x,y],"radius","rim_residual",
// "rim_points","ellipse":null|{"a","b","angle"}} (pixels, radians).
nlohmann::json sphereToJson(const model::SphereOutline& o);
// A view's colour correction as the manifest stores it (README "Project file"): "model",
// "space", "matrix" (3 rows), "offset", "curve", "gamma", "chart_file", "chart_photo", "reference",
// "delta_e_before", "delta_e_after", "patches_used", "chart_corners", "mask_chart".
nlohmann::json colorCorrectionToJson(const model::ColorCorrection& c);
nlohmann::json projectToJson(const model::Project& p);

// Fails when the folder has no manifest, the manifest is corrupt, or its schema is newer.
Expected<model::Project> loadProject(const std::filesystem::path& folder);
Status saveProject(const std::filesystem::path& folder, const model::Project& p);

std::filesystem::path cacheFolder(const std::filesystem::path& projectFolder);

}  // namespace relume::io
