// Project commands: new, add-view, add-photo, import-rti, info.
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <optional>

#include "cli_common.h"
#include "cli_json.h"
#include "io/camera_json.h"
#include "pipeline/view_setup.h"
#include "pipeline/alignment.h"
#include "pipeline/rti_import.h"
#include "pipeline/session.h"

namespace relume::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct NewArgs {
    std::string project, mesh, model = "cos-cubic";
    bool json = false;
};

struct AddViewArgs {
    std::string project, camera, fromPhoto, name;
    std::optional<double> focal;
    bool json = false;
};

struct AddPhotoArgs {
    std::string project, view, light, lp;
    std::vector<std::string> images;
    bool control = false, json = false;
};

struct ImportRtiArgs {
    std::string project, rti, mesh, camera, model = "cos-cubic";
    int controlEvery = 0, step = 1;
    std::vector<int> controlAt;
    bool json = false;
};

struct InfoArgs {
    std::string project;
    std::optional<std::string> device;  // --device [auto|gpu|cpu]: describe the compute device
    bool json = false;
};

Status runNew(const NewArgs& a) {
    auto m = parseModelOption(a.model);
    if (!m) return std::unexpected(m.error());
    model::Settings settings;
    settings.model = *m;
    pipeline::OpenOptions o;
    o.command = "relume new";
    o.events = noticePrinter();
    auto s = pipeline::Session::create(a.project, a.mesh, settings, o);
    if (!s) return std::unexpected(s.error());
    const auto notes = s->meshReport().notes();
    if (a.json) {
        printJson({{"project", a.project},
                   {"mesh", meshJson(*s)},
                   {"model", std::string(model::modelName(*m))}});
    } else {
        std::cout << "created " << a.project << " with " << s->mesh().vertexCount() << " vertices, "
                  << s->mesh().triangles.size() << " faces (model " << model::modelName(*m) << ")\n";
        for (const auto& n : notes) std::cout << "  note: " << n << "\n";
    }
    return {};
}

Status runAddView(const AddViewArgs& a, const GlobalOptions& g) {
    auto s = openSession(a.project, Access::Write, g);
    if (!s) return std::unexpected(s.error());
    auto added = pipeline::addView(*s, {a.camera, a.fromPhoto, a.focal, a.name});
    if (!added) return std::unexpected(added.error());
    const int view = added->view;
    const model::Camera* camera = &added->camera;
    if (!added->aligned && !a.json)
        std::cout << "focal " << camera->fx << " px (" << added->focalFrom
                  << "); the pose is unknown: align the view before fitting (relume align --points)\n";
    const auto& name = s->project().views[view].name;
    if (a.json) printJson({{"view", view}, {"name", name}});
    else std::cout << "added view " << view << " \"" << name << "\" (" << camera->width << "×" << camera->height << ")\n";
    return {};
}

Status runAddPhoto(const AddPhotoArgs& a, const GlobalOptions& g) {
    auto s = openSession(a.project, Access::Write, g);
    if (!s) return std::unexpected(s.error());
    auto view = s->resolveView(a.view);
    if (!view) return std::unexpected(view.error());
    pipeline::LightSource lights;
    if (!a.light.empty()) {
        auto l = parseVector3(a.light, "--light");
        if (!l) return std::unexpected(l.error());
        lights.fixed = *l;
    }
    if (!a.lp.empty()) lights.lpFile = fs::path(a.lp);
    std::vector<fs::path> files(a.images.begin(), a.images.end());
    auto added = s->addPhotos(*view, files, lights, a.control ? model::PhotoRole::Control : model::PhotoRole::Fit,
                              makeJob(g));
    if (!added) return std::unexpected(added.error());
    if (a.json) {
        printJson({{"photos", added->ids}, {"notes", added->notes}});
    } else {
        std::cout << "added " << added->ids.size() << (a.control ? " control" : "") << " photo(s) to view "
                  << s->project().views[*view].name << ": ids " << added->ids.front() << "–" << added->ids.back() << "\n";
        for (const auto& n : added->notes) std::cout << "  note: " << n << "\n";
    }
    return {};
}

Status runImportRti(const ImportRtiArgs& a, const GlobalOptions& g) {
    auto m = parseModelOption(a.model);
    if (!m) return std::unexpected(m.error());
    pipeline::RtiImportOptions o;
    if (!a.mesh.empty()) o.mesh = fs::path(a.mesh);
    if (!a.camera.empty()) o.camera = fs::path(a.camera);
    o.controlEvery = a.controlEvery;
    o.controlAt = a.controlAt;
    o.step = a.step;
    o.settings.model = *m;
    auto r = pipeline::importRti(a.project, a.rti, o, makeJob(g));
    if (!r) return std::unexpected(r.error());
    if (a.json) {
        printJson({{"project", a.project},
                   {"fit_photos", r->fitPhotos},
                   {"control_photos", r->controlPhotos},
                   {"relief", r->reliefBuilt},
                   {"mesh", meshJson(r->session)},
                   {"notes", r->notes}});
    } else {
        std::cout << "imported " << a.rti << " as " << a.project << ": " << r->fitPhotos << " fit and "
                  << r->controlPhotos << " control photos, " << r->session.mesh().vertexCount() << " vertices\n";
        for (const auto& n : r->notes) std::cout << "  note: " << n << "\n";
    }
    return {};
}

// `info --device`: the device a command would compute on, and why.
Status runDeviceInfo(const InfoArgs& a, const GlobalOptions& g) {
    GlobalOptions asked = g;
    asked.device = a.device->empty() ? "auto" : *a.device;
    asked.quiet = true;
    auto d = openDevice(asked);
    if (!d) return std::unexpected(d.error());
    json j = {{"asked", asked.device}, {"device", d->name()}, {"description", d->description}, {"notice", d->notice},
              {"gpu", nullptr}};
    if (d->context) {
        const auto& i = d->context->info();
        j["gpu"] = {{"vendor", i.vendor}, {"renderer", i.renderer}, {"version", i.version}, {"platform", i.platform},
                    {"software", i.software}, {"memory_bytes", i.memoryBytes},
                    {"max_storage_block_bytes", i.maxStorageBlockBytes}};
    }
    if (a.json) printJson(j);
    else {
        std::cout << "--device " << asked.device << ": " << d->description << "\n";
        if (!d->notice.empty()) std::cout << "  " << d->notice << "\n";
    }
    return {};
}

Status runInfo(const InfoArgs& a, const GlobalOptions& g) {
    if (a.device) return runDeviceInfo(a, g);
    if (a.project.empty()) return fail("give the project folder (or --device to describe the compute device)");
    auto s = openSession(a.project, Access::Read, g);
    if (!s) return std::unexpected(s.error());
    const json j = projectInfoJson(*s);
    if (a.json) {
        printJson(j);
        return {};
    }
    const auto& p = s->project();
    std::cout << "project " << p.name << " (schema " << p.schemaVersion << ", model "
              << model::modelName(p.settings.model) << ")\n"
              << "mesh " << p.meshFile << ": " << s->mesh().vertexCount() << " vertices, "
              << s->mesh().triangles.size() << " faces\n";
    for (const auto& n : s->meshReport().notes()) std::cout << "  note: " << n << "\n";
    for (std::size_t i = 0; i < p.views.size(); ++i) {
        std::size_t fitCount = 0, control = 0, skipped = 0;
        for (const auto& ph : p.photos) {
            if (ph.view != static_cast<int>(i)) continue;
            fitCount += ph.role == model::PhotoRole::Fit;
            control += ph.role == model::PhotoRole::Control;
            skipped += ph.role == model::PhotoRole::Skipped;
        }
        std::cout << "view " << i << " \"" << p.views[i].name << "\" " << p.views[i].camera.width << "×"
                  << p.views[i].camera.height << ": " << fitCount << " fit, " << control << " control, "
                  << skipped << " skipped photos\n";
        if (const auto& c = p.views[i].color)
            std::cout << "  colour: " << model::colorModelName(c->model)
                      << (c->curve == model::ToneCurve::Gamma ? " + gamma" : "") << " correction from "
                      << c->chartFile << ", mean ΔE00 " << std::fixed << std::setprecision(2) << c->deltaEBefore
                      << " → " << c->deltaEAfter << std::defaultfloat << "\n";
    }
    for (const auto& ph : j["photos"]) {
        std::cout << "  photo " << ph["id"] << " " << ph["file"].get<std::string>() << " [" << ph["role"].get<std::string>()
                  << ", " << ph["status"].get<std::string>() << "]";
        if (!ph["azimuth_deg"].is_null())
            std::cout << " light az " << std::lround(ph["azimuth_deg"].get<double>()) << "° el "
                      << std::lround(ph["elevation_deg"].get<double>()) << "°";
        if (!ph["message"].get<std::string>().empty()) std::cout << " — " << ph["message"].get<std::string>();
        if (!ph["file_present"].get<bool>()) std::cout << " — its file " << ph["path"].get<std::string>() << " is missing";
        std::cout << "\n";
    }
    // A photo whose file is gone cannot be projected again (a new cache, a new model): say so.
    std::vector<std::string> missing;
    for (const auto& ph : j["photos"])
        if (!ph["file_present"].get<bool>()) missing.push_back(std::to_string(ph["id"].get<int>()));
    if (!missing.empty()) {
        std::string ids;
        for (const auto& id : missing) ids += (ids.empty() ? "" : " ") + id;
        std::cerr << "relume: warning: " << missing.size() << " photo file(s) missing from " << a.project
                  << " (photos " << ids << "): restore them from a copy of the project folder, or remove the photos ("
                  << "relume photo remove " << a.project << " " << ids << ")\n";
    }
    return {};
}

}  // namespace

void addProjectCommands(CLI::App& app, const GlobalOptions& g, ExitCode& code) {
    auto newArgs = std::make_shared<NewArgs>();
    auto* cNew = app.add_subcommand("new", "create a project folder NAME.relume with a copy of the mesh");
    cNew->add_option("project", newArgs->project, "project folder to create (NAME.relume)")->required();
    cNew->add_option("--mesh", newArgs->mesh, "the object's mesh: PLY, OBJ, OFF or STL")->required();
    cNew->add_option("--model", newArgs->model, "reflectance model (default cos-cubic; cubic is the paper's): " +
                                                    model::modelNameList());
    cNew->add_flag("--json", newArgs->json, "machine-readable output");
    cNew->callback([newArgs, &code] { code = runCommand([&] { return runNew(*newArgs); }); });

    auto viewArgs = std::make_shared<AddViewArgs>();
    auto* cView = app.add_subcommand("add-view", "add a camera viewpoint (OpenCV-convention camera JSON)");
    cView->add_option("project", viewArgs->project, "project folder")->required();
    auto* viewCamera = cView->add_option("--camera", viewArgs->camera,
                      "camera JSON: {width,height,fx,fy,cx,cy,dist:[k1,k2,p1,p2,k3],R:[[world→camera]],t:[3]}");
    auto* viewPhoto = cView->add_option("--from-photo", viewArgs->fromPhoto,
                      "no camera yet: size from this photo, focal from its EXIF (or --focal), pose to be aligned");
    viewCamera->excludes(viewPhoto);
    cView->add_option("--focal", viewArgs->focal, "with --from-photo: the focal in pixels")->needs(viewPhoto)->check(CLI::PositiveNumber);
    cView->add_option("--name", viewArgs->name, "view name (default view<N>)");
    cView->add_flag("--json", viewArgs->json, "machine-readable output");
    cView->callback([viewArgs, &g, &code] {
        code = runCommand([&]() -> Status {
            if (viewArgs->camera.empty() && viewArgs->fromPhoto.empty())
                return fail("add-view needs --camera C.json or --from-photo PHOTO");
            return runAddView(*viewArgs, g);
        });
    });

    auto photoArgs = std::make_shared<AddPhotoArgs>();
    auto* cPhoto = app.add_subcommand("add-photo", "copy photos into the project with their light directions");
    cPhoto->add_option("project", photoArgs->project, "project folder")->required();
    cPhoto->add_option("images", photoArgs->images, "photos: JPEG, PNG, TIFF, NEF, CR2, ARW, DNG")->required();
    cPhoto->add_option("--view", photoArgs->view, "view name or index")->required();
    auto* light = cPhoto->add_option("--light", photoArgs->light,
                                     "light direction X,Y,Z for every photo (view frame: x right, y up, z to camera)");
    auto* lp = cPhoto->add_option("--lp", photoArgs->lp, "RTI .lp file; each photo takes the entry of its file name");
    light->excludes(lp);
    cPhoto->add_flag("--control", photoArgs->control, "control photos: kept out of the fit, used by validate");
    cPhoto->add_flag("--json", photoArgs->json, "machine-readable output");
    cPhoto->callback([photoArgs, &g, &code] { code = runCommand([&] { return runAddPhoto(*photoArgs, g); }); });

    auto rtiArgs = std::make_shared<ImportRtiArgs>();
    auto* cRti = app.add_subcommand(
        "import-rti",
        "make a project from an RTI folder (photos + .lp); without --mesh, a relief mesh is built by photometric stereo");
    cRti->add_option("project", rtiArgs->project, "project folder to create")->required();
    cRti->add_option("rti", rtiArgs->rti, "RTI folder holding the photos and one .lp file")->required();
    auto* mesh = cRti->add_option("--mesh", rtiArgs->mesh, "the object's mesh (with --camera)");
    auto* cam = cRti->add_option("--camera", rtiArgs->camera, "the RTI camera as camera JSON (with --mesh)");
    mesh->needs(cam);
    cam->needs(mesh);
    cRti->add_option("--control-every", rtiArgs->controlEvery, "make every K-th photo a control photo (0: none)")
        ->check(CLI::NonNegativeNumber);
    cRti->add_option("--step", rtiArgs->step, "relief mesh: one vertex every STEP pixels")->check(CLI::PositiveNumber);
    cRti->add_option("--model", rtiArgs->model, "reflectance model (default cos-cubic): " + model::modelNameList() +
                                                    "; `relume fit --model auto` chooses one");
    cRti->add_option("--control-at", rtiArgs->controlAt,
                     "hold out the photos at these 0-based .lp positions (counting entries whose image\n"
                     "exists) as control photos, e.g. 2,8,14,20,26,32,38,44 (the RTI comparison protocol)")
        ->delimiter(',')
        ->check(CLI::NonNegativeNumber);
    cRti->add_flag("--json", rtiArgs->json, "machine-readable output");
    cRti->callback([rtiArgs, &g, &code] { code = runCommand([&] { return runImportRti(*rtiArgs, g); }); });

    auto infoArgs = std::make_shared<InfoArgs>();
    auto* cInfo = app.add_subcommand("info", "describe a project: mesh, views, photos, lights, settings; or, with\n"
                                             "--device [auto|gpu|cpu], the compute device that choice gives");
    cInfo->add_option("project", infoArgs->project, "project folder");
    cInfo->add_option("--device", infoArgs->device, "describe the device --device would compute on (default auto)")
        ->expected(0, 1)
        ->check(CLI::IsMember({"", "auto", "gpu", "cpu"}));
    cInfo->add_flag("--json", infoArgs->json, "machine-readable output");
    cInfo->callback([infoArgs, &g, &code] { code = runCommand([&] { return runInfo(*infoArgs, g); }); });
}

}  // namespace relume::cli
