// `relume demo`: the main job end to end on the bundled default sample or on an RTI folder.
#include <iomanip>

#include "cli_common.h"
#include "cli_json.h"
#include "lab/demo.h"

namespace relume::cli {
namespace fs = std::filesystem;

namespace {

// The demo's default object, the one sample that ships (data/README.md).
constexpr const char* kDemoMesh = "meshes/bunny/bun_zipper_res2.ply";

struct DemoArgs {
    std::string rti, out = "relume-demo", mesh, model = "cos-cubic";
    int photos = 40, control = 6, width = 640, height = 480;
    bool json = false;
};

Status runDemo(const DemoArgs& a, const GlobalOptions& g) {
    lab::DemoOptions o;
    o.out = a.out;
    if (a.mesh.empty()) {
        auto data = dataFolder(kDemoMesh);
        if (!data) return std::unexpected(data.error());
        o.mesh = *data / kDemoMesh;
    } else {
        o.mesh = a.mesh;
    }
    if (!a.rti.empty()) o.rti = fs::path(a.rti);
    o.fitPhotos = a.photos;
    o.controlPhotos = a.control;
    o.width = a.width;
    o.height = a.height;
    auto m = parseModelOption(a.model);
    if (!m) return std::unexpected(m.error());
    o.model = *m;
    auto r = lab::runDemo(o, makeJob(g));
    if (!r) return std::unexpected(r.error());
    if (a.json) {
        nlohmann::json j = {{"out", r->out.string()},
                            {"project", r->project.string()},
                            {"ply", r->ply.string()},
                            {"fit", fitSummaryJson(r->fit, o.model, r->fit.fitted + r->fit.underDetermined + r->fit.unobserved)},
                            {"validation", validationJson(r->validation)},
                            {"notes", r->notes}};
        nlohmann::json renders = nlohmann::json::array();
        for (const auto& p : r->renders) renders.push_back(p.string());
        j["renders"] = renders;
        printJson(j);
        return {};
    }
    for (const auto& n : r->notes) std::cout << "note: " << n << "\n";
    std::cout << std::fixed << std::setprecision(2) << "Relume demo (" << model::modelName(o.model) << ")\n"
              << "  fit: " << r->fit.photosUsed << " photos, " << r->fit.samples << " samples; "
              << r->fit.fitted << " vertices fitted, " << r->fit.underDetermined << " under-determined, "
              << r->fit.unobserved << " unobserved\n";
    for (const auto& p : r->validation.photos)
        std::cout << "  control " << p.file << ": PSNR " << p.psnrSrgb << " dB (sRGB), " << p.psnrLinear
                  << " dB (linear)\n";
    std::cout << "  mean control PSNR: " << r->validation.meanPsnrSrgb << " dB sRGB, "
              << r->validation.meanPsnrLinear << " dB linear\n"
              << "  output in " << r->out.string() << ": project " << r->project.filename().string()
              << ", model " << r->ply.filename().string() << ", renders/, validation/ (error maps)\n";
    return {};
}

}  // namespace

void addDemoCommand(CLI::App& app, const GlobalOptions& g, ExitCode& code) {
    auto args = std::make_shared<DemoArgs>();
    auto* c = app.add_subcommand(
        "demo",
        "run the whole pipeline on a sample: a synthetic acquisition of the Stanford bunny (default) or an RTI "
        "folder (--rti), then print the validation figures");
    c->add_option("--rti", args->rti, "an RTI folder (photos + .lp) instead of the synthetic bunny");
    c->add_option("--out", args->out, "output folder (replaced if it holds an earlier demo)");
    c->add_option("--mesh", args->mesh, "mesh for the synthetic acquisition (default: the Stanford bunny)");
    c->add_option("--photos", args->photos, "fit photos of the synthetic acquisition")->check(CLI::PositiveNumber);
    c->add_option("--control", args->control, "control photos of the synthetic acquisition")->check(CLI::PositiveNumber);
    c->add_option("--width", args->width, "synthetic photo width")->check(CLI::Range(16, 8192));
    c->add_option("--height", args->height, "synthetic photo height")->check(CLI::Range(16, 8192));
    c->add_option("--model", args->model, "reflectance model (default cos-cubic): " + model::modelNameList());
    c->add_flag("--json", args->json, "machine-readable output");
    c->callback([args, &g, &code] { code = runCommand([&] { return runDemo(*args, g); }); });
}

}  // namespace relume::cli
