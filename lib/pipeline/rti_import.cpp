#include "pipeline/rti_import.h"

#include <unistd.h>

#include <algorithm>

#include "io/camera_json.h"
#include "io/image_io.h"
#include "io/lp_file.h"
#include "io/mesh_io.h"
#include "io/ply_export.h"
#include "relief/normal_integration.h"
#include "relief/photometric_stereo.h"
#include "relief/relief_mesh.h"

namespace relume::pipeline {
namespace fs = std::filesystem;

namespace {

Expected<fs::path> findLp(const fs::path& folder) {
    std::vector<fs::path> found;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(folder, ec)) {
        std::string ext = e.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
        if (ext == ".lp") found.push_back(e.path());
    }
    if (ec) return fail(folder.string() + ": cannot list the folder (" + ec.message() + ")");
    if (found.empty()) return fail(folder.string() + ": no .lp light file in the RTI folder");
    if (found.size() > 1) return fail(folder.string() + ": several .lp files; keep one per RTI folder");
    return found.front();
}

}  // namespace

Expected<RtiImportResult> importRti(const fs::path& projectFolder, const fs::path& rtiFolder,
                                    const RtiImportOptions& options, const Job& job) {
    std::error_code ec;
    if (!fs::is_directory(rtiFolder, ec)) return fail(rtiFolder.string() + ": no such folder");
    if (options.mesh.has_value() != options.camera.has_value())
        return fail(ErrorCode::InvalidArgument, "give both the mesh and the camera, or neither (to build a relief from the photos)");
    if (fs::exists(projectFolder, ec) && !(fs::is_directory(projectFolder, ec) && fs::is_empty(projectFolder, ec)))
        return fail(projectFolder.string() + " already exists; choose a new project name or remove it");
    auto lpPath = findLp(rtiFolder);
    if (!lpPath) return std::unexpected(lpPath.error());
    auto lp = io::readLp(*lpPath);
    if (!lp) return std::unexpected(lp.error());
    std::vector<std::string> notes;
    for (const auto& n : lp->notes) notes.push_back(lpPath->filename().string() + ": " + n);

    // Entries are matched by base name inside the RTI folder, whatever path the .lp wrote.
    std::vector<fs::path> files;
    std::vector<Eigen::Vector3d> lights;
    std::vector<std::string> missing;
    for (const auto& e : lp->entries) {
        const fs::path f = rtiFolder / e.baseName;
        if (fs::exists(f, ec)) {
            files.push_back(f);
            lights.push_back(e.light);
        } else {
            missing.push_back(e.baseName);
        }
    }
    // A count line that lists fewer lights than the lines, with exactly the surplus missing, is a
    // known quirk (the count is right, a stale line was left): trust the count.
    const long surplus = static_cast<long>(lp->entries.size()) - lp->declaredCount;
    if (!missing.empty()) {
        if (surplus > 0 && static_cast<long>(missing.size()) <= surplus) {
            for (const auto& m : missing)
                notes.push_back(lpPath->filename().string() + ": " + m +
                                " is listed but absent, and the count line excludes it: ignored");
        } else {
            return fail(lpPath->string() + " names " + std::to_string(missing.size()) +
                        " absent image(s), first " + missing.front() +
                        "; copy the missing photos or remove their lines");
        }
    }
    if (files.size() < 3) return fail(rtiFolder.string() + ": fewer than 3 photos with lights");

    // The project's geometry: the user's mesh and camera, or a relief from the photos.
    fs::path meshFile;
    model::Camera camera;
    bool relief = false;
    fs::path tempFolder;
    if (options.mesh) {
        meshFile = *options.mesh;
        auto cam = io::readCameraFile(*options.camera);
        if (!cam) return std::unexpected(cam.error());
        camera = *cam;
    } else {
        std::vector<cv::Mat> images;
        images.reserve(files.size());
        for (std::size_t i = 0; i < files.size(); ++i) {
            job.checkCancelled();
            job.report(0.3 * i / files.size(), "reading photos");
            auto img = io::loadLinearImage(files[i]);
            if (!img) return std::unexpected(img.error());
            if (!images.empty() && img->rgb.size() != images.front().size())
                return fail(files[i].string() + ": size differs from the other photos of the RTI set");
            images.push_back(std::move(img->rgb));
        }
        const Job psJob([&](double f, const std::string&) { job.report(0.3 + 0.5 * f, "photometric stereo"); },
                        nullptr, job.threads());
        auto normals = relief::estimateNormals(images, lights, {}, psJob);
        if (!normals) return failWithContext(normals.error(), "photometric stereo failed: ");
        job.report(0.85, "integrating normals");
        const cv::Mat heights = relief::integrateNormals(normals->normals, normals->valid);
        const relief::Relief r = relief::buildReliefMesh(heights, normals->normals, std::max(1, options.step));
        camera = r.camera;
        tempFolder = fs::temp_directory_path(ec) / ("relume-relief-" + std::to_string(::getpid()));
        fs::create_directories(tempFolder, ec);
        meshFile = tempFolder / "relief.ply";
        if (auto st = io::writeMeshPly(meshFile, r.mesh); !st) return std::unexpected(st.error());
        relief = true;
        notes.push_back("built a relief mesh from photometric stereo: " + std::to_string(r.mesh.vertexCount()) +
                        " vertices");
    }

    model::Settings settings = options.settings;
    // A relief is a height field seen from its camera: the basis models read the light in the
    // camera's frame, as RTI tools do (model::BasisFrame).
    if (relief) settings.frame = model::BasisFrame::View;
    auto session = Session::create(projectFolder, meshFile, settings);
    if (!tempFolder.empty()) fs::remove_all(tempFolder, ec);
    if (!session) return std::unexpected(session.error());
    auto cleanup = [&](const Error& e) -> Expected<RtiImportResult> {
        fs::remove_all(projectFolder, ec);
        return std::unexpected(e);
    };
    auto view = session->addView(camera, "rti");
    if (!view) return cleanup(view.error());
    std::vector<fs::path> fitFiles, controlFiles;
    for (std::size_t i = 0; i < files.size(); ++i) {
        const bool control =
            (options.controlEvery > 0 && (i + 1) % options.controlEvery == 0) ||
            std::find(options.controlAt.begin(), options.controlAt.end(), static_cast<int>(i)) != options.controlAt.end();
        (control ? controlFiles : fitFiles).push_back(files[i]);
    }
    const LightSource source{std::nullopt, *lpPath};
    auto added = session->addPhotos(*view, fitFiles, source, model::PhotoRole::Fit, job);
    if (!added) return cleanup(added.error());
    if (!controlFiles.empty()) {
        auto addedControl = session->addPhotos(*view, controlFiles, source, model::PhotoRole::Control, job);
        if (!addedControl) return cleanup(addedControl.error());
    }
    RtiImportResult result{std::move(*session), std::move(notes), fitFiles.size(), controlFiles.size(), relief};
    job.report(1.0, "imported");
    return result;
}

}  // namespace relume::pipeline
