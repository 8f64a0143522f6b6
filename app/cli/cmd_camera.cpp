// `relume camera import|export`: camera files of other tools (io/camera_formats) to and from
// Relume's camera JSON and a project's views.
#include <filesystem>
#include <iostream>

#include "cli_common.h"
#include "cli_json.h"
#include "io/camera_formats.h"
#include "io/camera_json.h"
#include "pipeline/session.h"

namespace relume::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFormatsHelp =
    "camera file formats (docs/project-format.md \"Camera files\"):\n"
    "  json       Relume's camera JSON (OpenCV conventions), one camera\n"
    "  mlp        a MeshLab project (.mlp): the camera (VCG shot) of each raster, as MeshLab saves it after\n"
    "             aligning photos to the mesh; the raster's photo file name names the camera\n"
    "  colmap     a COLMAP text model: cameras.txt + images.txt (give either file or their folder; convert a\n"
    "             binary model with `colmap model_converter --output_type TXT`); models SIMPLE_PINHOLE, PINHOLE,\n"
    "             SIMPLE_RADIAL, RADIAL, OPENCV, FULL_OPENCV (k4..k6 = 0)\n"
    "  metashape  Agisoft Metashape/PhotoScan cameras (File > Export > Export Cameras, Agisoft XML); frame\n"
    "             sensors, the chunk transform applied, cameras that were not aligned skipped\n"
    "The world frame is the tool's: the mesh given to `relume new` must be the mesh in that frame.";

struct ImportArgs {
    std::string file, format, image, out, project, view;
    bool json = false;
};

struct ExportArgs {
    std::string project, view, format, out;
};

Expected<io::CameraFormat> formatOption(const std::string& name) {
    auto f = io::parseCameraFormat(name);
    if (!f) return fail("--format: unknown camera format \"" + name + "\" (use json, mlp, colmap or metashape)");
    return *f;
}

json cameraDocument(const io::NamedCamera& n) {
    json j = cameraJson(n.camera);
    j["image"] = n.image;
    return j;
}

// The photo a view's camera belongs to: the original name of its first photo.
std::string firstPhotoName(const pipeline::Session& s, int view) {
    for (const auto& p : s.project().photos)
        if (p.view == view) return p.originalName;
    return "";
}

Status runImport(const ImportArgs& a, const GlobalOptions& g) {
    auto format = formatOption(a.format);
    if (!format) return std::unexpected(format.error());
    if (a.project.empty() != a.view.empty()) return fail("--project and --view go together");
    std::vector<std::string> notes;
    auto cameras = io::importCameras(a.file, *format, &notes);
    if (!cameras) return std::unexpected(cameras.error());

    std::optional<pipeline::Session> session;
    int view = -1;
    std::string image = a.image;
    bool implicitName = false;
    if (!a.project.empty()) {
        auto s = openSession(a.project, Access::Write, g);
        if (!s) return std::unexpected(s.error());
        auto v = s->resolveView(a.view);
        if (!v) return std::unexpected(v.error());
        view = *v;
        session.emplace(std::move(*s));
        if (image.empty()) {
            image = firstPhotoName(*session, view);
            implicitName = !image.empty();
        }
    }
    const bool listOnly = a.json && a.out.empty() && !session && image.empty();
    std::optional<model::Camera> camera;
    if (!listOnly) {
        auto c = io::pickCamera(*cameras, image);
        if (!c && implicitName && cameras->size() == 1) {
            // The view's photo is named differently from the file's only camera: still the one meant.
            notes.push_back("the file's only camera is for \"" + cameras->front().image + "\", not for the view's photo \"" +
                            image + "\"; using it");
            c = cameras->front().camera;
        }
        if (!c) {
            Error e = c.error();
            e.message = a.file + ": " + e.message + (implicitName ? " (the view's first photo is \"" + image + "\")" : "");
            return std::unexpected(e);
        }
        camera = *c;
    }
    if (session)
        if (auto st = session->checkOutput(a.out, "--out"); !st) return st;
    if (camera && session)
        if (auto st = session->setCamera(view, *camera, std::string("imported (") + io::cameraFormatName(*format) + ")");
            !st)
            return failWithContext(st.error(), a.project + ": ");
    if (camera && !a.out.empty())
        if (auto st = io::writeCameraFile(a.out, *camera); !st) return st;

    if (a.json) {
        json list = json::array();
        for (const auto& n : *cameras) list.push_back(cameraDocument(n));
        printJson({{"file", a.file},
                   {"format", io::cameraFormatName(*format)},
                   {"cameras", list},
                   {"picked", camera ? json(cameraDocument({image, *camera})) : json(nullptr)},
                   {"out", a.out.empty() ? json(nullptr) : json(a.out)},
                   {"project", a.project.empty() ? json(nullptr) : json(a.project)},
                   {"view", session ? json(session->project().views[view].name) : json(nullptr)},
                   {"notes", notes}});
        return {};
    }
    if (a.out.empty() && !session) {
        std::cout << io::cameraToJson(*camera).dump(2) << "\n";  // the camera itself, for a pipe
    } else {
        std::cout << "imported the " << io::cameraFormatName(*format) << " camera" << (image.empty() ? "" : " of " + image)
                  << " (" << camera->width << "×" << camera->height << ", fx " << camera->fx << ")";
        if (!a.out.empty()) std::cout << " to " << a.out;
        if (session) std::cout << (a.out.empty() ? "" : " and") << " as the camera of view \""
                               << session->project().views[view].name << "\"";
        std::cout << "\n";
    }
    for (const auto& n : notes) std::cerr << "  note: " << n << "\n";
    return {};
}

Status runExport(const ExportArgs& a, const GlobalOptions& g) {
    auto format = formatOption(a.format);
    if (!format) return std::unexpected(format.error());
    auto s = openSession(a.project, Access::Read, g);
    if (!s) return std::unexpected(s.error());
    auto view = s->resolveView(a.view);
    if (!view) return std::unexpected(view.error());
    const auto& v = s->project().views[*view];
    std::string image = firstPhotoName(*s, *view);
    if (image.empty()) image = v.name;
    if (auto st = s->checkOutput(a.out, "--out"); !st) return st;
    if (auto st = io::exportCameras(a.out, *format, {{image, v.camera}}); !st) return st;
    std::cout << "wrote the camera of view \"" << v.name << "\" (" << image << ") as " << io::cameraFormatName(*format)
              << " to " << a.out << "\n";
    return {};
}

}  // namespace

void addCameraCommands(CLI::App& app, const GlobalOptions& g, ExitCode& code) {
    auto* camera = app.add_subcommand("camera", "the tethered camera (list, config); camera files of MeshLab, COLMAP, "
                                                "Metashape (import, export)");
    camera->require_subcommand(1);
    camera->footer(kFormatsHelp);

    auto in = std::make_shared<ImportArgs>();
    auto* cIn = camera->add_subcommand(
        "import",
        "convert a camera file to Relume's camera JSON (--out, or stdout), or set it as a view's camera (--project --view)");
    cIn->add_option("file", in->file, "the camera file (colmap: cameras.txt, images.txt or their folder)")->required();
    cIn->add_option("--format", in->format, "json, mlp, colmap or metashape")->required();
    cIn->add_option("--image", in->image,
                    "the photo whose camera to take when the file holds several (matched by file name, then without "
                    "extension); default with --project: the view's first photo");
    cIn->add_option("--out", in->out, "write the camera as Relume camera JSON to this file");
    cIn->add_option("--project", in->project, "project folder whose view takes the camera (with --view)");
    cIn->add_option("--view", in->view, "view name or index (with --project); the image size must match");
    cIn->add_flag("--json", in->json,
                  "print what the file holds (every camera: image, size, intrinsics, dist, R, t, centre) and what was "
                  "picked; alone, it only lists");
    cIn->footer(std::string(kFormatsHelp) +
                "\nExamples:\n"
                "  relume camera import sparse/0 --format colmap --image IMG_0012.JPG --out front.json\n"
                "  relume camera import vase.mlp --format mlp --project vase.relume --view front\n"
                "  relume camera import cameras.xml --format metashape --json");
    cIn->callback([in, &g, &code] { code = runCommand([&] { return runImport(*in, g); }); });

    auto out = std::make_shared<ExportArgs>();
    auto* cOut = camera->add_subcommand("export", "write a view's camera in another tool's format");
    cOut->add_option("project", out->project, "project folder")->required();
    cOut->add_option("--view", out->view, "view name or index")->required();
    cOut->add_option("--format", out->format, "json, mlp, colmap or metashape")->required();
    cOut->add_option("--out", out->out,
                     "the file to write (colmap: a folder or .../images.txt; cameras.txt goes beside it)")
        ->required();
    cOut->footer(std::string(kFormatsHelp) +
                 "\nThe camera is named after the view's first photo (its file name), or the view.\n"
                 "A MeshLab camera cannot hold lens distortion: such a view is refused for mlp.");
    cOut->callback([out, &g, &code] { code = runCommand([&] { return runExport(*out, g); }); });
    addTetherCommands(*camera, app, g, code);
}

}  // namespace relume::cli
