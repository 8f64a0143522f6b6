#pragma once
// Writing the fitted model out of a session (README "PLY output").
#include <filesystem>

#include "base/error.h"
#include "fit/fitter.h"
#include "pipeline/session.h"

namespace relume::pipeline {

// Binary PLY with the project's model, coefficients, per-vertex state and sample counts.
Status exportPly(const Session& session, const fit::FitResult& fit, const std::filesystem::path& path);

}  // namespace relume::pipeline
