// Photos that arrive one by one from a tethered camera or a watch folder (lib/capture): each is
// journalled before it is decoded, then given its light.
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "calib/sphere_outline.h"
#include "io/atomic_file.h"
#include "io/file_digest.h"
#include "pipeline/light_detection.h"
#include "pipeline/session.h"

namespace relume::pipeline {
namespace fs = std::filesystem;

Expected<int> Session::registerCapture(int view, const fs::path& staged, const std::string& originalName) {
    if (view < 0 || static_cast<std::size_t>(view) >= m_project.views.size())
        return fail(ErrorCode::NotFound, "no view " + std::to_string(view));
    if (!writable())
        return fail(ErrorCode::ReadOnly, m_folder.string() + " was opened for reading; open it for writing to add shots");
    std::error_code ec;
    if (!fs::is_regular_file(staged, ec))
        return fail(ErrorCode::NotFound, staged.string() + ": the downloaded shot is not there");
    auto digest = io::digestFile(staged);  // the shot as downloaded and verified, for `relume check`
    if (!digest) return std::unexpected(digest.error());
    model::Photo p;
    p.id = m_project.nextPhotoId;
    p.originalName = originalName;
    p.bytes = digest->bytes;
    p.sha256 = digest->sha256;
    char prefix[16];
    std::snprintf(prefix, sizeof prefix, "%04d_", p.id);
    p.file = "photos/" + std::string(prefix) + originalName;
    p.view = view;
    p.role = model::PhotoRole::Fit;
    fs::create_directories(m_folder / "photos", ec);
    const fs::path target = m_folder / p.file;
    // A file already at the target is a crash's leftover (linked, not yet committed: no photo
    // names it, since photo ids are not reused). The same file: keep it; another: replace it.
    if (fs::exists(target, ec) && !fs::equivalent(target, staged, ec)) fs::remove(target, ec);
    // A second name for the staged file, not a move: if the commit fails, the commit removes its
    // name in photos/ and the staged file is still there, so no failure here can lose the shot.
    if (!fs::exists(target, ec)) {
        fs::create_hard_link(staged, target, ec);
        if (ec) {  // a file system without hard links (FAT, some shares): a copy, fsynced
            if (auto st = io::copyFileAtomic(staged, target); !st) return std::unexpected(st.error());
        }
    }
    if (auto st = io::fsyncFolder(target.parent_path()); !st) return std::unexpected(st.error());
    model::Project after = m_project;
    after.photos.push_back(p);
    after.nextPhotoId = p.id + 1;
    Change change{"photo capture", "captured " + originalName + " into view \"" + m_project.views[view].name + "\"",
                  {{"view", m_project.views[view].name}, {"photos", {p.id}}, {"files", {originalName}}}};
    change.added.push_back(p.file);
    change.events.push_back(PhotosAdded{view, {p.id}});
    if (auto st = commit(std::move(after), std::move(change)); !st) return std::unexpected(st.error());
    // The project holds it now. Should the removal not reach the disk, the next capture's
    // recovery finds the same bytes already registered and drops them (CaptureRun::recover).
    fs::remove(staged, ec);
    (void)io::fsyncFolder(staged.parent_path());
    return p.id;
}

Expected<LightDetection> Session::captureLight(int photoId, io::LinearImage* decoded, const Job& outer) {
    const Job job = withProgressEvents(outer);
    const model::Photo* found = m_project.findPhoto(photoId);
    if (!found) return fail(ErrorCode::NotFound, "no photo " + std::to_string(photoId));
    const int view = found->view;
    const auto& v = m_project.views[view];
    model::Project after = m_project;
    model::Photo& p = *std::find_if(after.photos.begin(), after.photos.end(),
                                    [&](const model::Photo& x) { return x.id == photoId; });
    job.report(0.0, "decoding");
    auto image = io::loadLinearImage(photoPath(p));
    Error problem;
    if (!image) {
        problem = image.error();
    } else if (image->rgb.cols != v.camera.width || image->rgb.rows != v.camera.height) {
        problem = Error{photoPath(p).string() + ": the shot is " + std::to_string(image->rgb.cols) + "×" +
                            std::to_string(image->rgb.rows) + " but view \"" + v.name + "\" has a " +
                            std::to_string(v.camera.width) + "×" + std::to_string(v.camera.height) +
                            " camera: check the camera's image size setting",
                        ErrorCode::InvalidArgument};
    }
    if (!problem.message.empty()) {  // kept in the project, marked, so that nothing is lost
        p.status = model::PhotoStatus::Failed;
        p.message = problem.message;
        Change change{"photo failed", p.originalName + ": " + problem.message, {{"photo", photoId}}};
        change.derived = true;
        change.events.push_back(PhotoStatusChanged{photoId, model::PhotoStatus::Failed, problem.message});
        if (auto st = commit(std::move(after), std::move(change)); !st) return std::unexpected(st.error());
        problem.subject.photo = photoId;
        return std::unexpected(problem);
    }
    job.report(0.5, "finding highlights");
    std::vector<model::SphereOutline> spheres = v.spheres;
    LightDetection d;
    if (spheres.empty()) {  // the view's first shot: its spheres stay fixed for the view
        auto detected = calib::detectSpheres(image->rgb);
        if (detected) spheres = mirrorBallsAmong(*detected, image->rgb);
        if (spheres.empty())
            d.message = "no chrome sphere found in the shot: give its outline by hand, then detect the lights again";
    }
    if (!spheres.empty()) d = detectLight(image->rgb, spheres, v.camera);
    if (spheres.empty()) d.status = model::LightStatus::Failed;
    d.photo = photoId;
    d.file = p.originalName;
    applyDetection(p, d);
    const bool newSpheres = v.spheres.empty() && !spheres.empty();
    after.views[view].spheres = spheres;
    Change change{"lights", p.originalName + ": light from the sphere", {{"photo", photoId}}};
    change.derived = true;
    if (newSpheres) change.events.push_back(ViewChanged{view, "spheres"});
    change.events.push_back(LightChanged{photoId, d.status == model::LightStatus::Failed ? model::LightSource::None
                                                                                        : model::LightSource::Sphere,
                                         d.status, d.lightLp, d.confidence});
    if (auto st = commit(std::move(after), std::move(change)); !st) return std::unexpected(st.error());
    if (decoded) *decoded = std::move(*image);
    job.report(1.0, "finding highlights");
    return d;
}

}  // namespace relume::pipeline
