#include "lab/experiments.h"

#include <cmath>

#include "io/mesh_io.h"
#include "io/ply_export.h"
#include "pipeline/model_selection.h"
#include "pipeline/rti_import.h"
#include "pipeline/session.h"
#include "pipeline/validation.h"
#include "raster/views.h"

namespace relume::lab {
using namespace relume::pipeline;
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

// The acquisition rendered into `folder`/acquisition (the folder emptied first) and a project
// `folder`/NAME.relume of it: one view, its fit and control photos.
Expected<Session> syntheticProject(const fs::path& folder, const std::string& name, const model::Mesh& mesh,
                                   const synth::Material& material, const synth::AcquisitionSpec& spec,
                                   const model::Settings& settings, const Job& job) {
    std::error_code ec;
    fs::remove_all(folder, ec);
    auto files = synth::writeAcquisition(folder / "acquisition", mesh, material, spec, job);
    if (!files) return std::unexpected(files.error());
    // The project takes its mesh from a file, as a user's would.
    const fs::path meshFile = folder / "mesh.ply";
    if (auto st = io::writeMeshPly(meshFile, mesh); !st) return std::unexpected(st.error());
    auto s = Session::create(folder / (name + ".relume"), meshFile, settings);
    if (!s) return std::unexpected(s.error());
    auto view = s->addView(files->view, "synthetic");
    if (!view) return std::unexpected(view.error());
    const LightSource lights{std::nullopt, files->lights};
    if (auto r = s->addPhotos(*view, files->fitPhotos, lights, model::PhotoRole::Fit, job); !r)
        return std::unexpected(r.error());
    if (auto r = s->addPhotos(*view, files->controlPhotos, lights, model::PhotoRole::Control, job); !r)
        return std::unexpected(r.error());
    return s;
}

}  // namespace

Expected<ExperimentResult> runSyntheticExperiment(const fs::path& folder, const SyntheticExperiment& e,
                                                  model::ReflectanceModel model,
                                                  const fit::FitOptions& fitOptions, const Job& job) {
    model::Settings settings;
    settings.model = model;
    settings.propagation.enabled = e.propagate;
    auto s = syntheticProject(folder, e.name, *e.mesh, *e.material, e.spec, settings, job);
    if (!s) return std::unexpected(s.error());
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

synth::AcquisitionSpec propagationAcquisition(bool quick) {
    synth::AcquisitionSpec spec;
    spec.fitLights = quick ? 12 : 20;
    spec.controlLights = quick ? 4 : 8;
    spec.minElevationDeg = 10;
    spec.maxElevationDeg = 70;
    spec.width = quick ? 320 : 640;
    spec.height = quick ? 240 : 480;
    spec.chromeSphere = false;
    return spec;
}

Expected<PropagationResult> runPropagationExperiment(const fs::path& folder, const model::Mesh& mesh,
                                                     const synth::Material& material,
                                                     const synth::AcquisitionSpec& spec, model::ReflectanceModel model,
                                                     const Job& job) {
    model::Settings settings;
    settings.model = model;
    auto s = syntheticProject(folder, "propagation", mesh, material, spec, settings, job);
    if (!s) return std::unexpected(s.error());
    const std::vector<bool> seen = raster::seenVertices(s->mesh(), s->project().views.front().camera,
                                                        settings.depthMapSize, job.threads());
    PropagationResult result;
    fit::FitResult fits[2];
    for (const bool on : {false, true}) {
        model::PropagationSettings p = s->project().settings.propagation;
        p.enabled = on;
        if (auto st = s->setPropagation(p); !st) return std::unexpected(st.error());
        auto fit = s->fit(job);
        if (!fit) return std::unexpected(fit.error());
        fits[on] = std::move(*fit);
        PropagationSide& side = on ? result.with : result.without;
        for (std::size_t v = 0; v < seen.size(); ++v) {
            if (!seen[v]) continue;
            ++side.seen;
            side.fitted += fits[on].state[v] == fit::VertexState::Fitted;
            side.unobserved += fits[on].state[v] == fit::VertexState::Unobserved;
        }
        if (on) {
            result.receivers = s->propagationReport().receivers;
            result.samples = s->propagationReport().samples;
            result.iterations = s->propagationReport().iterations;
        }
    }
    for (const int on : {0, 1}) {
        PropagationSide& side = on ? result.with : result.without;
        auto modelled = validate(*s, fits[on], {}, job);
        if (!modelled) return std::unexpected(modelled.error());
        ValidationOptions common;
        common.alsoModelledBy = &fits[1 - on];
        auto shared = validate(*s, fits[on], {}, common, job);
        if (!shared) return std::unexpected(shared.error());
        side.psnrModelled = modelled->meanPsnrSrgb;
        side.psnrCommon = shared->meanPsnrSrgb;
    }
    return result;
}

}  // namespace relume::lab
