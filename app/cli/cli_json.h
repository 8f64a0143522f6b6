#pragma once
// The --json documents of the commands (docs/json.md "JSON output"): one place, so names stay stable.
#include <nlohmann/json.hpp>

#include "pipeline/session.h"
#include "pipeline/validation.h"

namespace relume::cli {

// A camera in Relume's conventions: width, height, fx, fy, cx, cy, dist, R (rows), t, centre.
nlohmann::json cameraJson(const model::Camera& c);
nlohmann::json meshJson(const pipeline::Session& s);
nlohmann::json projectInfoJson(const pipeline::Session& s);
// A photo's light_lp, light_world (at its view's pose now), azimuth_deg and elevation_deg; null
// without a light.
void addLightFields(nlohmann::json& item, const model::Project& project, const model::Photo& photo);
nlohmann::json fitSummaryJson(const pipeline::FitSummary& f, model::ReflectanceModel m, std::size_t vertices);
nlohmann::json validationJson(const pipeline::ValidationReport& r);
nlohmann::json coverageJson(const std::vector<pipeline::ViewCoverage>& views);

}  // namespace relume::cli
