// Model commands: fit, render, validate, export, coverage.
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <optional>

#include "cli_common.h"
#include "cli_json.h"
#include "io/camera_json.h"
#include "io/image_io.h"
#include "io/project_file.h"
#include "model/light.h"
#include "pipeline/model_export.h"
#include "pipeline/model_selection.h"
#include "pipeline/session.h"
#include "pipeline/validation.h"
#include "render/relight_renderer.h"

namespace relume::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Whether `file` can be written, found by opening it for appending (a file made by the probe is
// removed again): a clear error before any work, naming the option and the system's reason.
Status checkWritable(const fs::path& file, const std::string& option) {
    std::error_code ec;
    if (!file.parent_path().empty()) fs::create_directories(file.parent_path(), ec);  // as the command would
    const bool existed = fs::exists(file, ec);
    errno = 0;
    if (!std::ofstream(file, std::ios::app | std::ios::binary))
        return fail(option + " " + file.string() + ": cannot write there (" +
                    (errno ? std::string(std::strerror(errno)) : std::string("not writable")) + ")");
    if (!existed) fs::remove(file, ec);
    return {};
}

struct FitArgs {
    std::string project, model, domain, propagate;
    double propagateCoverage = -1, propagateAngle = -1;
    int folds = 10;
    bool json = false;
};
struct RenderArgs {
    std::string project, view, camera, light, out;
    double ambient = -1;
    bool noShadows = false, json = false;
};
struct ValidateArgs {
    std::string project, maps;
    bool json = false;
};
struct CoverageArgs {
    std::string project, view, image;
    bool json = false;
};
struct ExportArgs {
    std::string project, ply, gltf;
    bool json = false;
};

// A project opened with its fit on the --device (declared first: it outlives the session).
struct OpenedProject {
    pipeline::ComputeDevice device;
    std::optional<pipeline::Session> session;
};

Expected<OpenedProject> openProject(const std::string& folder, Access access, const GlobalOptions& g) {
    auto device = openDevice(g);
    if (!device) return std::unexpected(device.error());
    auto session = openSession(folder, access, g);
    if (!session) return std::unexpected(session.error());
    OpenedProject p{std::move(*device), std::move(*session)};
    if (auto st = useDevice(*p.session, p.device, g); !st) return std::unexpected(st.error());
    return p;
}

Status runFit(const FitArgs& a, const GlobalOptions& g) {
    auto opened = openProject(a.project, Access::Write, g);
    if (!opened) return std::unexpected(opened.error());
    auto& s = opened->session;
    const auto& device = opened->device;
    std::optional<model::FitDomain> domain;
    if (!a.domain.empty()) {
        auto d = parseDomainOption(a.domain);
        if (!d) return std::unexpected(d.error());
        domain = *d;
    }
    std::optional<model::ModelSelection> selection;
    if (a.model == "auto") {
        pipeline::ModelSelectionOptions so;
        so.folds = a.folds;
        if (domain)
            for (auto m : model::allModels()) so.candidates.push_back({m, *domain});
        auto chosen = pipeline::selectModel(*s, so, makeJob(g));
        if (!chosen) return std::unexpected(chosen.error());
        selection = *chosen;
    }
    // The settings this fit asks for: one change (the model chosen by `auto` is one of its own).
    auto asked = s->inOneEntry("settings", "fit settings", json::object(), [&]() -> Status {
        if (a.model != "auto" && (!a.model.empty() || domain)) {
            auto m = a.model.empty() ? Expected<model::ReflectanceModel>(s->project().settings.model) : parseModelOption(a.model);
            if (!m) return std::unexpected(m.error());
            if (auto st = s->setModel(*m, domain); !st) return st;
        }
        if (!a.propagate.empty() || a.propagateCoverage >= 0 || a.propagateAngle >= 0) {
            model::PropagationSettings p = s->project().settings.propagation;
            if (!a.propagate.empty()) p.enabled = a.propagate == "on";
            if (a.propagateCoverage >= 0) p.minCoverage = a.propagateCoverage;
            if (a.propagateAngle >= 0) p.maxNormalAngleDeg = a.propagateAngle;
            if (auto st = s->setPropagation(p); !st) return st;
        }
        return {};
    });
    if (!asked) return asked;
    const auto start = std::chrono::steady_clock::now();
    pipeline::FitSummary summary;
    auto fit = s->fit(makeJob(g), &summary);
    if (!fit) return std::unexpected(fit.error());
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const auto model = s->project().settings.model;
    const auto& settings = s->project().settings;
    if (summary.photosUsed == 0)
        return fail("no fit photo with a light in " + a.project + "; add photos with `relume add-photo --light/--lp`");
    std::vector<pipeline::ViewCoverage> coverage;
    for (std::size_t v = 0; v < s->project().views.size(); ++v)
        coverage.push_back(s->coverage(static_cast<int>(v), *fit, makeJob(g)));
    if (a.json) {
        json j = fitSummaryJson(summary, model, s->mesh().vertexCount());
        j["domain"] = std::string(model::domainName(settings.domain));
        j["floats_per_vertex"] = model::modelInfo(model).floats();
        j["model_selection"] = settings.selection ? io::modelSelectionToJson(*settings.selection) : json(nullptr);
        j["seconds"] = seconds;
        j["coverage"] = coverageJson(coverage);
        printJson(j);
    } else {
        if (selection) {
            std::cout << "model chosen by " << selection->folds << "-fold cross-validation over the fit photos ("
                      << selection->samples << " held-out samples), PSNR of the held-out samples in sRGB:\n";
            for (const auto& c : selection->scores)
                std::cout << "  " << std::left << std::setw(10) << model::modelName(c.model) << std::setw(7)
                          << model::domainName(c.domain) << std::right << std::setw(3)
                          << model::modelInfo(c.model).floats() << " floats  " << std::fixed << std::setprecision(2)
                          << c.heldOutPsnrSrgb << " dB\n";
        }
        std::cout << "fitted " << model::modelName(model) << " (" << model::domainName(settings.domain) << ", "
                  << model::modelInfo(model).floats() << " floats a vertex) from " << summary.photosUsed << " photos ("
                  << summary.photosProjected << " projected, " << summary.photosFromCache << " cached, "
                  << summary.photosFailed << " failed), " << summary.samples << " samples in "
                  << std::fixed << std::setprecision(2) << seconds << " s on the " << device.description << "\n"
                  << "vertices: " << summary.fitted << " fitted, " << summary.underDetermined
                  << " under-determined, " << summary.unobserved << " unobserved\n";
        for (const auto& n : summary.notes) std::cout << "  note: " << n << "\n";
        for (const auto& c : summary.sampleCounts)
            if (c.notable())
                std::cout << "  photo " << c.photo << ": " << c.dropped() << " of its " << c.counts.lit
                          << " lit samples dropped for their colour (" << c.counts.saturated << " clipped in the photo, "
                          << c.counts.beyondRange << " beyond the colour correction's range)\n";
        const auto& pr = summary.propagation;
        if (pr.enabled)
            std::cout << "propagation: " << pr.samples << " samples borrowed by " << pr.receivers
                      << " vertices from their neighbours in " << pr.iterations << " passes"
                      << (pr.converged ? "" : " (stopped at the pass limit)") << "; fitted vertices "
                      << pr.fittedWithout << " without, " << pr.fittedWith << " with (off: --propagate off)\n";
        else
            std::cout << "propagation: off (on: --propagate on)\n";
        for (const auto& c : coverage)
            std::cout << "view " << c.view << ": " << c.visible << " visible vertices, " << c.fitted << " fitted, "
                      << c.underDetermined << " under-determined, " << c.unobserved << " unobserved; largest angular gap "
                      << std::setprecision(1) << c.medianGapDeg << "° median, " << c.p90GapDeg << "° at the 90th percentile\n"
                      << std::setprecision(2);
    }
    return {};
}

Status runRender(const RenderArgs& a, const GlobalOptions& g) {
    auto opened = openProject(a.project, Access::Read, g);
    if (!opened) return std::unexpected(opened.error());
    auto& s = opened->session;
    if (a.view.empty() == a.camera.empty()) return fail("give exactly one of --view or --camera");
    if (auto st = s->checkOutput(a.out, "--out"); !st) return st;
    model::Camera camera;
    if (!a.view.empty()) {
        auto v = s->resolveView(a.view);
        if (!v) return std::unexpected(v.error());
        if (auto st = s->requireAligned(*v); !st) return st;
        camera = s->project().views[*v].camera;
    } else {
        auto c = io::readCameraFile(a.camera);
        if (!c) return std::unexpected(c.error());
        camera = *c;
    }
    auto lightLp = parseVector3(a.light, "--light");
    if (!lightLp) return std::unexpected(lightLp.error());
    auto dir = model::normalizedDirection(*lightLp);
    if (!dir) return failWithContext(dir.error(), "--light: ");
    const Job job = makeJob(g);
    auto fit = s->fit(job);
    if (!fit) return std::unexpected(fit.error());
    render::RenderOptions ro;
    ro.ambient = a.ambient >= 0 ? a.ambient : s->project().settings.ambient;
    ro.shadows = !a.noShadows;
    ro.shadowMapSize = s->project().settings.depthMapSize;
    const auto r = s->renderRelit(*fit, camera, model::lpToWorld(*dir, camera), ro, job);
    if (auto st = io::writeSrgbPng(a.out, r.rgba); !st) return st;
    std::vector<cv::Mat> channels;
    cv::split(r.rgba, channels);
    if (a.json) printJson({{"out", a.out}, {"width", camera.width}, {"height", camera.height},
                           {"object_pixels", cv::countNonZero(channels[3])},
                           {"modelled_pixels", cv::countNonZero(r.modelled)}});
    else std::cout << "wrote " << a.out << " (" << camera.width << "×" << camera.height << ")\n";
    return {};
}

Status runValidate(const ValidateArgs& a, const GlobalOptions& g) {
    auto opened = openProject(a.project, Access::Read, g);
    if (!opened) return std::unexpected(opened.error());
    auto& s = opened->session;
    const fs::path defaultMaps = io::cacheFolder(a.project) / "validation";
    const fs::path maps = a.maps.empty() ? defaultMaps : fs::path(a.maps);
    if (auto st = s->checkOutput(maps, "--maps", defaultMaps); !st) return st;
    const Job job = makeJob(g);
    auto fit = s->fit(job);
    if (!fit) return std::unexpected(fit.error());
    auto report = pipeline::validate(*s, *fit, maps, job);
    if (!report) return std::unexpected(report.error());
    if (a.json) {
        printJson(validationJson(*report));
        return {};
    }
    std::cout << std::fixed << std::setprecision(2);
    for (const auto& p : report->photos)
        std::cout << "photo " << p.photo << " " << p.file << ": PSNR " << p.psnrSrgb << " dB sRGB, "
                  << p.psnrLinear << " dB linear, RMSE " << std::setprecision(4) << p.rmseLinear
                  << std::setprecision(2) << " (" << p.pixels << " px) → " << p.errorMap.string() << "\n";
    for (const auto& n : report->notes) std::cout << "note: " << n << "\n";
    std::cout << "mean: PSNR " << report->meanPsnrSrgb << " dB sRGB, " << report->meanPsnrLinear
              << " dB linear over " << report->photos.size() << " control photos\n";
    return {};
}

Status runCoverage(const CoverageArgs& a, const GlobalOptions& g) {
    if (!a.image.empty() && a.view.empty()) return fail("--image names one image: give --view too");
    auto opened = openProject(a.project, Access::Read, g);
    if (!opened) return std::unexpected(opened.error());
    auto& s = opened->session;
    const fs::path defaultImages = io::cacheFolder(a.project) / "coverage";
    if (auto st = s->checkOutput(a.image.empty() ? defaultImages : fs::path(a.image), "--image", defaultImages); !st)
        return st;
    auto selected = selectViews(*s, a.view);
    if (!selected) return std::unexpected(selected.error());
    const std::vector<int>& views = *selected;
    // An --image the user names must be writable before the work starts: the session only warns
    // when an image cannot be written, which is right for the cache's default one.
    if (!a.image.empty())
        if (auto st = checkWritable(a.image, "--image"); !st) return st;
    const Job job = makeJob(g);
    auto fit = s->fit(job);
    if (!fit) return std::unexpected(fit.error());
    json list = json::array();
    for (int v : views) {
        const std::string name = s->project().views[static_cast<std::size_t>(v)].name;
        const fs::path image = !a.image.empty() ? fs::path(a.image) : io::cacheFolder(a.project) / "coverage" / (name + ".png");
        std::error_code ec;
        fs::create_directories(image.parent_path().empty() ? fs::path(".") : image.parent_path(), ec);
        const auto c = s->coverage(v, *fit, job, &image);
        const bool drawn = s->viewAligned(v);  // no image from a placeholder pose
        if (drawn && !a.image.empty() && !fs::exists(image, ec))
            return fail("--image " + image.string() + " could not be written (the warning above says why)");
        json j = coverageJson({c})[0];
        j["image"] = drawn ? json(image.string()) : json(nullptr);
        list.push_back(j);
        if (!a.json)
            std::cout << "view \"" << name << "\": " << c.visible << " visible vertices, " << c.fitted << " fitted, "
                      << c.underDetermined << " under-determined, " << c.unobserved << " unobserved; largest gap "
                      << std::fixed << std::setprecision(1) << c.medianGapDeg << "° median, " << c.p90GapDeg
                      << "° at the 90th percentile\n  " << c.verdict << "\n"
                      << (drawn ? "  image: " + image.string() + "\n" : "") << std::defaultfloat;
    }
    if (a.json) printJson({{"views", list}});
    return {};
}

Status runExport(const ExportArgs& a, const GlobalOptions& g) {
    if (a.ply.empty() && a.gltf.empty()) return fail("give --ply F.ply, --gltf F.glb (or .gltf), or both");
    if (auto st = io::checkDistinctOutputs({{"--ply", a.ply}, {"--gltf", a.gltf}}); !st) return st;
    auto opened = openProject(a.project, Access::Read, g);
    if (!opened) return std::unexpected(opened.error());
    auto& s = opened->session;
    for (const auto& [option, file] : {std::pair{"--ply", a.ply}, std::pair{"--gltf", a.gltf}})
        if (auto st = s->checkOutput(file, option); !st) return st;
    auto fit = s->fit(makeJob(g));
    if (!fit) return std::unexpected(fit.error());
    using pipeline::ExportFormat;
    for (const auto& [file, format] : {std::pair{a.ply, ExportFormat::Ply}, std::pair{a.gltf, ExportFormat::Gltf}}) {
        if (file.empty()) continue;
        if (auto st = pipeline::exportModel(*s, *fit, file, format); !st) return st;
        if (!a.json)
            std::cout << "wrote " << file << " (" << s->mesh().vertexCount() << " vertices, model "
                      << model::modelName(fit->model) << ")\n";
    }
    auto pathOrNull = [](const std::string& f) { return f.empty() ? json(nullptr) : json(f); };
    if (a.json)
        printJson({{"ply", pathOrNull(a.ply)}, {"gltf", pathOrNull(a.gltf)}, {"vertices", s->mesh().vertexCount()},
                   {"model", std::string(model::modelName(fit->model))}});
    return {};
}

}  // namespace

void addFitCommands(CLI::App& app, const GlobalOptions& g, ExitCode& code) {
    auto fitArgs = std::make_shared<FitArgs>();
    auto* cFit = app.add_subcommand("fit", "project the fit photos onto the mesh (cached) and fit every vertex");
    cFit->add_option("project", fitArgs->project, "project folder")->required();
    cFit->add_option("--model", fitArgs->model, "switch the project's model: " + model::modelNameList() +
                                                    ", or auto: the best\nby k-fold cross-validation over the fit photos "
                                                    "(recorded in the project)");
    cFit->add_option("--domain", fitArgs->domain, "what the model predicts: linear (RGB) or srgb (encoded values);\n"
                                                  "with --model auto, only candidates in this domain");
    cFit->add_option("--folds", fitArgs->folds, "--model auto: folds of the cross-validation (default 10)")
        ->check(CLI::Range(2, 20));
    cFit->add_option("--propagate", fitArgs->propagate,
                     "on|off: vertices that few photos reach borrow samples from similar\n"
                     "neighbours (docs/method.md \"Propagation\"; on by default; saved in the project)")
        ->check(CLI::IsMember({"on", "off"}));
    cFit->add_option("--propagate-coverage", fitArgs->propagateCoverage,
                     "propagation: vertices with fewer samples than this share of the photos\n"
                     "that see them receive samples (default 0.5; saved)")
        ->check(CLI::Range(0.0, 1.0));
    cFit->add_option("--propagate-angle", fitArgs->propagateAngle,
                     "propagation: largest angle between the normals of a vertex and the\n"
                     "neighbour that lends to it, degrees (default 30; saved)")
        ->check(CLI::Range(0.1, 89.9));
    cFit->add_flag("--json", fitArgs->json, "machine-readable output");
    cFit->callback([fitArgs, &g, &code] { code = runCommand([&] { return runFit(*fitArgs, g); }); });

    auto renderArgs = std::make_shared<RenderArgs>();
    auto* cRender = app.add_subcommand("render", "relight the fitted model: RGBA PNG, sRGB, alpha 0 off the mesh");
    cRender->add_option("project", renderArgs->project, "project folder")->required();
    cRender->add_option("--view", renderArgs->view, "render from this view's camera (name or index)");
    cRender->add_option("--camera", renderArgs->camera, "render from this camera JSON");
    cRender->add_option("--light", renderArgs->light, "light X,Y,Z in the camera's frame (x right, y up, z to camera)")
        ->required();
    cRender->add_option("--out", renderArgs->out, "output PNG")->required();
    cRender->add_option("--ambient", renderArgs->ambient, "shadowed colour = ambient × polynomial (default: project's)");
    cRender->add_flag("--no-shadows", renderArgs->noShadows, "ignore cast shadows");
    cRender->add_flag("--json", renderArgs->json, "machine-readable output");
    cRender->callback([renderArgs, &g, &code] { code = runCommand([&] { return runRender(*renderArgs, g); }); });

    auto valArgs = std::make_shared<ValidateArgs>();
    auto* cVal = app.add_subcommand("validate", "compare renders with the control photos: RMSE, PSNR, error maps");
    cVal->add_option("project", valArgs->project, "project folder")->required();
    cVal->add_option("--maps", valArgs->maps, "folder for the error maps (default PROJECT/cache/validation)");
    cVal->add_flag("--json", valArgs->json, "machine-readable output");
    cVal->callback([valArgs, &g, &code] { code = runCommand([&] { return runValidate(*valArgs, g); }); });

    auto expArgs = std::make_shared<ExportArgs>();
    auto* cExp = app.add_subcommand(
        "export",
        "write the fitted model with per-vertex coefficients as binary PLY and/or glTF (docs/project-format.md \"PLY output\",\n"
        "\"glTF output\"). Example:\n"
        "  relume export vase.relume --ply vase.ply --gltf vase.glb");
    cExp->add_option("project", expArgs->project, "project folder")->required();
    cExp->add_option("--ply", expArgs->ply, "output PLY");
    cExp->add_option("--gltf", expArgs->gltf, "output glTF 2.0: binary for a .glb name, else .gltf with the data embedded");
    cExp->add_flag("--json", expArgs->json, "machine-readable output");
    cExp->callback([expArgs, &g, &code] { code = runCommand([&] { return runExport(*expArgs, g); }); });

    auto covArgs = std::make_shared<CoverageArgs>();
    auto* cCov = app.add_subcommand(
        "coverage",
        "how well each view's visible vertices are covered by the photos so far (docs/method.md \"Coverage\"): counts,\n"
        "largest angular gaps, \"enough\" or \"not yet\" with the reason, and a coverage image per view\n"
        "(unobserved magenta, under-determined orange, fitted green → red by gap)");
    cCov->add_option("project", covArgs->project, "project folder")->required();
    cCov->add_option("--view", covArgs->view, "one view (name or index); default: every view");
    cCov->add_option("--image", covArgs->image, "with --view: where to write its image (default: cache/coverage/<view>.png)");
    cCov->add_flag("--json", covArgs->json, "machine-readable output (docs/json.md \"JSON output\")");
    cCov->callback([covArgs, &g, &code] { code = runCommand([&] { return runCoverage(*covArgs, g); }); });
}

}  // namespace relume::cli
