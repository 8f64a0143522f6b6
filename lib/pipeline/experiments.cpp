#include "pipeline/experiments.h"

#include <cmath>

#include "io/mesh_io.h"
#include "io/ply_export.h"
#include "pipeline/model_selection.h"
#include "pipeline/rti_import.h"
#include "pipeline/session.h"
#include "pipeline/validation.h"

namespace relume::pipeline {
namespace fs = std::filesystem;

namespace {

ExperimentResult summarise(const std::string& name, const Session& s, const fit::FitResult& fit,
                           const ValidationReport& v, const fit::FitOptions& o) {
    ExperimentResult r;
    r.name = name;
    r.model = fit.model;
    r.domain = fit.domain;
    r.automatic = s.project().settings.selection.has_value();
    r.maxDegree = o.maxDegree;
    for (const auto& p : s.project().photos) {
        r.fitPhotos += p.role == model::PhotoRole::Fit;
        r.controlPhotos += p.role == model::PhotoRole::Control;
    }
    r.vertices = s.mesh().vertexCount();
    r.fitted = fit.count(fit::VertexState::Fitted);
    r.underDetermined = fit.count(fit::VertexState::UnderDetermined);
    r.unobserved = fit.count(fit::VertexState::Unobserved);
    r.meanPsnrSrgb = v.meanPsnrSrgb;
    r.meanPsnrLinear = v.meanPsnrLinear;
    return r;
}

}  // namespace

Expected<ExperimentResult> runSyntheticExperiment(const fs::path& folder, const SyntheticExperiment& e,
                                                  model::ReflectanceModel model,
                                                  const fit::FitOptions& fitOptions, const Job& job) {
    std::error_code ec;
    const fs::path acquisitionFolder = folder / "acquisition";
    fs::remove_all(folder, ec);
    auto files = synth::writeAcquisition(acquisitionFolder, *e.mesh, *e.material, e.spec, job);
    if (!files) return std::unexpected(files.error());
    // The project takes its mesh from a file, as a user's would.
    const fs::path meshFile = folder / "mesh.ply";
    if (auto st = io::writeMeshPly(meshFile, *e.mesh); !st) return std::unexpected(st.error());
    model::Settings settings;
    settings.model = model;
    auto s = Session::create(folder / (e.name + ".relume"), meshFile, settings);
    if (!s) return std::unexpected(s.error());
    auto view = s->addView(files->view, "synthetic");
    if (!view) return std::unexpected(view.error());
    const LightSource lights{std::nullopt, files->lights};
    if (auto r = s->addPhotos(*view, files->fitPhotos, lights, model::PhotoRole::Fit, job); !r)
        return std::unexpected(r.error());
    if (auto r = s->addPhotos(*view, files->controlPhotos, lights, model::PhotoRole::Control, job); !r)
        return std::unexpected(r.error());
    if (e.autoModel)
        if (auto chosen = selectModel(*s, {}, job); !chosen) return std::unexpected(chosen.error());
    auto fit = s->fit(job, nullptr, fitOptions);
    if (!fit) return std::unexpected(fit.error());
    auto v = validate(*s, *fit, {}, job);
    if (!v) return std::unexpected(v.error());
    ExperimentResult r = summarise(e.name, *s, *fit, *v, fitOptions);
    if (const auto* exact = dynamic_cast<const synth::CoefficientMaterial*>(e.material);
        exact && exact->model() == model) {
        r.maxCoefficientError = 0;
        for (std::size_t i = 0; i < fit->vertexCount(); ++i) {
            if (fit->state[i] != fit::VertexState::Fitted) continue;
            for (int k = 0; k < model::modelInfo(model).floats(); ++k)
                r.maxCoefficientError = std::max(
                    r.maxCoefficientError,
                    static_cast<double>(std::abs(fit->coefficients[i][k] - exact->coefficients()[i][k])));
        }
    }
    return r;
}

Expected<ExperimentResult> runRtiExperiment(const fs::path& folder, const fs::path& rtiFolder,
                                            model::ReflectanceModel model, int controlEvery,
                                            const fit::FitOptions& fitOptions, const Job& job) {
    std::error_code ec;
    fs::remove_all(folder, ec);
    RtiImportOptions o;
    o.controlEvery = controlEvery;
    o.settings.model = model;
    auto imported = importRti(folder / (rtiFolder.filename().string() + ".relume"), rtiFolder, o, job);
    if (!imported) return std::unexpected(imported.error());
    auto& s = imported->session;
    auto fit = s.fit(job, nullptr, fitOptions);
    if (!fit) return std::unexpected(fit.error());
    auto v = validate(s, *fit, {}, job);
    if (!v) return std::unexpected(v.error());
    return summarise(rtiFolder.filename().string(), s, *fit, *v, fitOptions);
}

}  // namespace relume::pipeline
