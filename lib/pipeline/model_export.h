#pragma once
// Writing the fitted model out of a session (docs/project-format.md "PLY output", "glTF output").
#include <filesystem>

#include "base/error.h"
#include "fit/fitter.h"
#include "pipeline/session.h"

namespace relume::pipeline {

enum class ExportFormat { Ply, Gltf };  // Gltf: binary when the path ends in .glb

// The project's model, coefficients, per-vertex state and sample counts, as binary PLY or glTF.
Status exportModel(const Session& session, const fit::FitResult& fit, const std::filesystem::path& path,
                   ExportFormat format);

}  // namespace relume::pipeline
