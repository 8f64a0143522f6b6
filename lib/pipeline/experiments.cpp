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

Expected<TwoViewResult> runTwoViewExperiment(const fs::path& folder, const model::Mesh& mesh,
                                            const synth::Material& material, const synth::AcquisitionSpec& first,
                                            const synth::AcquisitionSpec& second, const Job& job) {
    std::error_code ec;
    fs::remove_all(folder, ec);
    std::vector<synth::AcquisitionFiles> views;
    for (int v = 0; v < 2; ++v) {
        auto files = synth::writeAcquisition(folder / ("acquisition" + std::to_string(v)), mesh, material,
                                             v == 0 ? first : second, job);
        if (!files) return std::unexpected(files.error());
        views.push_back(std::move(*files));
    }
    const fs::path meshFile = folder / "mesh.ply";
    if (auto st = io::writeMeshPly(meshFile, mesh); !st) return std::unexpected(st.error());
    // A project of the given views, `auto` model, fitted and validated: control PSNR per view.
    struct Fitted {
        model::ReflectanceModel model;
        model::FitDomain domain;
        double psnr[2] = {0, 0};
    };
    auto run = [&](const std::string& name, const std::vector<int>& which) -> Expected<Fitted> {
        auto s = Session::create(folder / (name + ".relume"), meshFile, {});
        if (!s) return std::unexpected(s.error());
        for (int v : which) {
            auto view = s->addView(views[v].view, "view" + std::to_string(v));
            if (!view) return std::unexpected(view.error());
            const LightSource lights{std::nullopt, views[v].lights};
            if (auto r = s->addPhotos(*view, views[v].fitPhotos, lights, model::PhotoRole::Fit, job); !r)
                return std::unexpected(r.error());
            if (auto r = s->addPhotos(*view, views[v].controlPhotos, lights, model::PhotoRole::Control, job); !r)
                return std::unexpected(r.error());
        }
        if (auto chosen = selectModel(*s, {}, job); !chosen) return std::unexpected(chosen.error());
        auto fit = s->fit(job);
        if (!fit) return std::unexpected(fit.error());
        auto report = validate(*s, *fit, {}, job);
        if (!report) return std::unexpected(report.error());
        Fitted out{fit->model, fit->domain, {}};
        int counts[2] = {0, 0};
        for (const auto& c : report->photos) {
            const int local = s->project().findPhoto(c.photo)->view;
            const int v = which[static_cast<std::size_t>(local)];
            out.psnr[v] += c.psnrSrgb;
            ++counts[v];
        }
        for (int v = 0; v < 2; ++v)
            if (counts[v]) out.psnr[v] /= counts[v];
        return out;
    };
    TwoViewResult r;
    auto joint = run("both", {0, 1});
    if (!joint) return std::unexpected(joint.error());
    r.jointModel = joint->model;
    r.jointDomain = joint->domain;
    for (int v = 0; v < 2; ++v) {
        auto alone = run("view" + std::to_string(v), {v});
        if (!alone) return std::unexpected(alone.error());
        r.aloneModel[v] = alone->model;
        r.aloneDomain[v] = alone->domain;
        r.joint[v] = joint->psnr[v];
        r.alone[v] = alone->psnr[v];
    }
    return r;
}

}  // namespace relume::pipeline
