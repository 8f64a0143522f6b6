#include "lab/demo.h"

#include <fstream>

#include "io/atomic_file.h"
#include "io/image_io.h"
#include "io/mesh_io.h"
#include "model/light.h"
#include "pipeline/model_export.h"
#include "pipeline/rti_import.h"
#include "render/relight_renderer.h"
#include "synth/acquisition.h"
#include "synth/materials.h"

namespace relume::lab {
using namespace relume::pipeline;
namespace fs = std::filesystem;

namespace {
constexpr const char* kMarker = ".relume-demo";

Status prepareOutput(const fs::path& out) {
    std::error_code ec;
    if (fs::exists(out, ec)) {
        if (!fs::exists(out / kMarker, ec) && !fs::is_empty(out, ec))
            return fail(out.string() + " exists and is not an earlier demo output; choose another --out");
        fs::remove_all(out, ec);
        if (ec) return fail(out.string() + ": cannot clear the earlier demo output (" + ec.message() + ")");
    }
    fs::create_directories(out, ec);
    if (ec) return fail(out.string() + ": cannot create the folder (" + ec.message() + ")");
    return io::writeFileAtomic(out / kMarker, std::string_view("relume demo output\n"));
}

Status renderShowcase(const Session& session, const fit::FitResult& fit, const fs::path& folder,
                      DemoReport& report, const Job& job) {
    std::error_code ec;
    fs::create_directories(folder, ec);
    const auto& camera = session.project().views.front().camera;
    render::RenderOptions ro;
    ro.ambient = 0.05;
    const Eigen::Vector3d lights[3] = {{-0.6, 0.5, 0.62}, {0.0, 0.0, 1.0}, {0.7, -0.2, 0.68}};
    const char* names[3] = {"relit_left.png", "relit_front.png", "relit_right.png"};
    for (int i = 0; i < 3; ++i) {
        const auto r = session.renderRelit(fit, camera,
                                           model::lpToWorld(lights[i].normalized(), camera), ro, job);
        const fs::path path = folder / names[i];
        if (auto st = io::writeSrgbPng(path, r.rgba); !st) return st;
        report.renders.push_back(path);
    }
    return {};
}

}  // namespace

Expected<DemoReport> runDemo(const DemoOptions& options, const Job& job) {
    if (auto st = prepareOutput(options.out); !st) return std::unexpected(st.error());
    DemoReport report;
    report.out = options.out;
    model::Settings settings;
    settings.model = options.model;

    std::optional<Session> session;
    if (options.rti) {
        report.project = options.out / (options.rti->filename().string() + ".relume");
        RtiImportOptions ro;
        ro.controlEvery = 8;
        ro.settings = settings;
        auto imported = importRti(report.project, *options.rti, ro, job);
        if (!imported) return std::unexpected(imported.error());
        report.notes = imported->notes;
        session.emplace(std::move(imported->session));
    } else {
        auto loaded = io::loadMesh(options.mesh);
        if (!loaded) return std::unexpected(loaded.error());
        const auto material = synth::LambertGgxMaterial::procedural(loaded->mesh);
        synth::AcquisitionSpec spec;
        spec.width = options.width;
        spec.height = options.height;
        spec.fitLights = options.fitPhotos;
        spec.controlLights = options.controlPhotos;
        const Job renderJob([&](double f, const std::string&) { job.report(f, "rendering the synthetic acquisition"); },
                            nullptr, job.threads());
        auto files = synth::writeAcquisition(options.out / "acquisition", loaded->mesh, material, spec, renderJob);
        if (!files) return std::unexpected(files.error());
        report.project = options.out / (options.mesh.stem().string() + ".relume");
        auto created = Session::create(report.project, options.mesh, settings);
        if (!created) return std::unexpected(created.error());
        session.emplace(std::move(*created));
        auto view = session->addView(files->view, "front");
        if (!view) return std::unexpected(view.error());
        const LightSource lights{std::nullopt, files->lights};
        auto fitAdded = session->addPhotos(*view, files->fitPhotos, lights, model::PhotoRole::Fit, job);
        if (!fitAdded) return std::unexpected(fitAdded.error());
        auto controlAdded = session->addPhotos(*view, files->controlPhotos, lights, model::PhotoRole::Control, job);
        if (!controlAdded) return std::unexpected(controlAdded.error());
    }
    auto fitted = session->fit(job, &report.fit);
    if (!fitted) return std::unexpected(fitted.error());
    auto validation = validate(*session, *fitted, options.out / "validation", job);
    if (!validation) return std::unexpected(validation.error());
    report.validation = std::move(*validation);
    report.ply = options.out / (report.project.stem().string() + ".ply");
    if (auto st = exportModel(*session, *fitted, report.ply, ExportFormat::Ply); !st) return std::unexpected(st.error());
    if (auto st = renderShowcase(*session, *fitted, options.out / "renders", report, job); !st)
        return std::unexpected(st.error());
    return report;
}

}  // namespace relume::lab
