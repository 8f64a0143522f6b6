// `relume align`: a view's camera aligned to the mesh, from the view's camera, a given camera or
// picked point pairs, refined by mutual information (docs/method.md "Alignment").
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "cli_common.h"
#include "cli_json.h"
#include "io/camera_formats.h"
#include "pipeline/session.h"

namespace relume::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct AlignArgs {
    std::string project, view, init, format, image, points, refine = "mi", render = "combined", region = "frame", overlay,
                against = "auto";
    std::optional<int> photo;
    std::vector<int> levels;
    bool estimateFocal = false, json = false;
};

// The start camera's format: the option, else the file's extension.
Expected<io::CameraFormat> initFormat(const AlignArgs& a) {
    if (!a.format.empty()) {
        auto f = io::parseCameraFormat(a.format);
        if (!f) return fail("--format: unknown camera format \"" + a.format + "\" (use json, mlp, colmap or metashape)");
        return *f;
    }
    const fs::path p(a.init);
    const std::string ext = p.extension().string();
    if (ext == ".json") return io::CameraFormat::Json;
    if (ext == ".mlp") return io::CameraFormat::MeshLab;
    if (ext == ".xml") return io::CameraFormat::Metashape;
    if (ext == ".txt" || fs::is_directory(p)) return io::CameraFormat::Colmap;
    return fail("--init: cannot tell the format of " + a.init + " from its name; give --format json|mlp|colmap|metashape");
}

json reportJson(const pipeline::AlignReport& r, const std::string& view) {
    json j = {{"view", view},
              {"photo", r.photoId},
              {"start_from", r.startFrom},
              {"saved", r.saved},
              {"start_change_px", r.startChangePx},
              {"total_change_px", r.totalChangePx},
              {"had_pose", r.hadPose},
              {"camera", cameraJson(r.result)},
              {"pnp", nullptr},
              {"refinement", nullptr}};
    if (r.pnp) {
        json inliers = json::array();
        for (bool b : r.pnp->inliers) inliers.push_back(b);
        j["pnp"] = {{"rms_px", r.pnp->rmsPx}, {"inliers", inliers}, {"focal_estimated", r.pnp->focalEstimated},
                    {"ransac", r.pnp->ransac}, {"notes", r.pnp->notes}};
    }
    if (r.refinement) {
        const auto& m = *r.refinement;
        json levels = json::array();
        for (const auto& l : m.levels)
            levels.push_back({{"width", l.width}, {"height", l.height}, {"evaluations", l.evaluations},
                              {"runs", l.runs}, {"mi_start", l.miStart}, {"mi_end", l.miEnd}});
        j["refinement"] = {{"converged", m.converged}, {"message", m.message}, {"mi_before", m.miBefore},
                           {"mi_after", m.miAfter}, {"normalized_mi_after", m.normalizedMiAfter},
                           {"evaluations", m.evaluations}, {"change_px", m.changePx}, {"coverage", m.coverage},
                           {"seconds", m.seconds}, {"levels", levels}, {"against", r.against}, {"device", r.device}, {"notes", r.notes},
                           {"reference_photos", r.referencePhotos}};
    }
    return j;
}

void printReport(const pipeline::AlignReport& r) {
    std::cout << std::fixed << std::setprecision(2);
    if (r.pnp) {
        std::cout << "start: " << r.pnp->inliers.size() << " point pairs, RMS " << r.pnp->rmsPx << " px"
                  << (r.pnp->focalEstimated ? ", focal estimated " : ", focal ") << r.pnp->camera.fx << " px\n";
        for (const auto& n : r.pnp->notes) std::cout << "  note: " << n << "\n";
    } else {
        std::cout << "start: " << (r.startFrom == "init" ? "the given camera" : "the view's camera") << "\n";
    }
    if (r.refinement) {
        const auto& m = *r.refinement;
        for (const auto& n : r.notes) std::cout << "note: " << n << "\n";
        if (r.against == "photos") {
            std::cout << "compared with the aligned photos";
            for (int id : r.referencePhotos) std::cout << " " << id;
            std::cout << " (other views)\n";
        }
        std::cout << std::setprecision(4) << "mutual information " << m.miBefore << " → " << m.miAfter << " nats ("
                  << m.evaluations << " renders on the " << (r.device == "gpu" ? "GPU" : "CPU") << ", "
                  << std::setprecision(1) << m.seconds << " s)\n";
        for (const auto& l : m.levels)
            std::cout << "  " << l.width << "×" << l.height << ": " << l.evaluations << " renders, MI "
                      << std::setprecision(4) << l.miStart << " → " << l.miEnd << std::setprecision(1) << "\n";
        std::cout << std::setprecision(2) << "the refinement moved the mesh's vertices by " << m.changePx
                  << " px on average\n";
    }
    if (r.saved && !r.hadPose)
        std::cout << "camera saved: the view had no pose before (a placeholder from its photo); its photos now feed the fit\n";
    else if (r.saved)
        std::cout << "camera saved: the vertices moved by " << r.totalChangePx << " px on average from the previous camera\n";
    std::cout << std::defaultfloat;
}

Status runAlign(const AlignArgs& a, const GlobalOptions& g) {
    auto device = openDevice(g);  // declared first: it outlives the session
    if (!device) return std::unexpected(device.error());
    auto session = openSession(a.project, Access::Write, g);
    if (!session) return std::unexpected(session.error());
    if (auto st = useDevice(*session, *device, g); !st) return st;
    if (auto st = session->checkOutput(a.overlay, "--overlay"); !st) return st;
    auto view = session->resolveView(a.view);
    if (!view) return std::unexpected(view.error());
    pipeline::AlignRequest request;
    request.photoId = a.photo;
    request.estimateFocal = a.estimateFocal;
    request.refine = a.refine == "mi";
    auto kind = align::parseGeometricKind(a.render);
    if (!kind) return fail("--render: use combined, normals or occlusion");
    request.refineOptions.kind = *kind;
    request.refineOptions.region = *align::parseMiRegion(a.region);
    request.against = *pipeline::parseAlignAgainst(a.against);
    if (!a.levels.empty()) request.levels = a.levels;
    if (!a.overlay.empty()) request.overlay = fs::path(a.overlay);
    if (!a.init.empty()) {
        auto format = initFormat(a);
        if (!format) return std::unexpected(format.error());
        auto cameras = io::importCameras(a.init, *format);
        if (!cameras) return failWithContext(cameras.error(), "--init: ");
        std::string image = a.image;
        if (image.empty())
            for (const auto& p : session->project().photos)
                if (p.view == *view) {
                    image = p.originalName;
                    break;
                }
        auto camera = cameras->size() == 1 && a.image.empty() ? Expected<model::Camera>(cameras->front().camera)
                                                              : io::pickCamera(*cameras, image);
        if (!camera) return failWithContext(camera.error(), "--init: ");
        request.init = *camera;
    }
    if (!a.points.empty()) {
        auto pairs = io::readPointPairs(a.points);
        if (!pairs) return failWithContext(pairs.error(), "--points: ");
        request.pairs = *pairs;
    }
    auto report = session->alignView(*view, request, makeJob(g));
    if (!report) return std::unexpected(report.error());
    const std::string viewName = session->project().views[static_cast<std::size_t>(*view)].name;
    if (a.json) printJson(reportJson(*report, viewName));
    else printReport(*report);
    if (report->refinement && !report->refinement->converged) {
        std::ostringstream m;
        m << "not converged: " << report->refinement->message << "; view \"" << viewName
          << "\" keeps its camera (give a closer start with --init or --points)";
        return fail(m.str());
    }
    return {};
}

}  // namespace

void addAlignCommand(CLI::App& app, const GlobalOptions& g, ExitCode& code) {
    auto a = std::make_shared<AlignArgs>();
    auto* c = app.add_subcommand(
        "align",
        "align a view's camera to the mesh: a start (the view's camera, --init CAM or --points PAIRS.json), then\n"
        "mutual-information refinement of pose and focal against the photos of views already aligned, or\n"
        "renders of the mesh when there are none (docs/method.md \"Alignment\").\n"
        "Examples:\n"
        "  relume align vase.relume --view front --points picks.json --overlay check.png\n"
        "  relume align vase.relume --view front --init cameras.xml --format metashape\n"
        "  relume align vase.relume --view front          (refine the camera the view has)\n"
        "  relume align site.relume --view east --init east.xml   (placed by the other views' aligned photos)");
    c->add_option("project", a->project, "project folder")->required();
    c->add_option("--view", a->view, "view name or index")->required();
    c->add_option("--photo", a->photo, "id of the photo to compare with the mesh (default: the view's first)");
    c->add_option("--init", a->init, "start from this camera file (json, mlp, colmap, metashape; see `relume camera import`)");
    c->add_option("--format", a->format, "format of --init when its name does not tell (json, mlp, colmap, metashape)");
    c->add_option("--image", a->image, "--init files with several cameras: the photo file name whose camera to take");
    c->add_option("--points", a->points, "start from picked point pairs (docs/project-format.md \"Point pairs file\"), solved by PnP");
    c->add_flag("--estimate-focal", a->estimateFocal, "--points: estimate the focal too (≥ 6 pairs, not all on a plane)");
    c->add_option("--refine", a->refine, "mi: refine by mutual information (default); none: keep the start")
        ->check(CLI::IsMember({"mi", "none"}));
    c->add_option("--against", a->against,
                  "what the photo is compared with: photos (the mesh textured by a photo of each other view whose\n"
                  "pose is aligned; sub-pixel on scene meshes whose shape barely shows in the shading), geometry\n"
                  "(renders of the mesh, --render) or auto (default: photos when another view is aligned)")
        ->check(CLI::IsMember({"auto", "geometry", "photos"}));
    c->add_option("--render", a->render, "geometric render compared with the photo: combined (default), normals, occlusion")
        ->check(CLI::IsMember({"combined", "normals", "occlusion"}));
    c->add_option("--region", a->region,
                  "pixels MI compares: frame (default; the whole photo, the silhouette counts: objects scanned whole),\n"
                  "footprint (around where the start camera sees the mesh: scene meshes with ragged or bloated borders)\n"
                  "or overlap (only where the mesh covers the photo); against photos always the overlap")
        ->check(CLI::IsMember({"frame", "footprint", "overlap"}));
    c->add_option("--levels", a->levels, "image scales, longest side in pixels, coarse to fine (default 256,512,1024;\n"
                                          "against photos 256,512)")
        ->delimiter(',');
    c->add_option("--overlay", a->overlay, "write a PNG of the mesh's edges over the photo, with the resulting camera");
    c->add_flag("--json", a->json, "machine-readable report (docs/json.md \"JSON output\")");
    c->callback([a, &g, &code] { code = runCommand([&] { return runAlign(*a, g); }); });
}

}  // namespace relume::cli
