#include "pipeline/model_export.h"

#include "io/gltf_export.h"
#include "io/ply_export.h"

namespace relume::pipeline {

Status exportModel(const Session& session, const fit::FitResult& fit, const std::filesystem::path& path,
                   ExportFormat format) {
    if (auto st = session.checkOutput(path, format == ExportFormat::Ply ? "the PLY export" : "the glTF export"); !st)
        return st;
    std::vector<std::uint8_t> state(fit.state.size());
    for (std::size_t i = 0; i < state.size(); ++i) state[i] = static_cast<std::uint8_t>(fit.state[i]);
    io::PlyModel data{session.mesh(), fit.model, fit.domain, fit.coefficients, state, fit.sampleCount,
                      {"project " + session.project().name}, &fit.borrowed, fit.learned.get()};
    return format == ExportFormat::Ply ? io::writeModelPly(path, data) : io::writeModelGltf(path, data);
}

}  // namespace relume::pipeline
