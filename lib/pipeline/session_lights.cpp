// Session: the chrome spheres of a view and the lights of its photos.
#include "calib/sphere_outline.h"
#include "io/image_io.h"
#include "io/lp_file.h"
#include "model/light.h"
#include "pipeline/light_detection.h"
#include "pipeline/session.h"

namespace relume::pipeline {
namespace fs = std::filesystem;

namespace {
Status checkView(const model::Project& p, int view) {
    if (view < 0 || static_cast<std::size_t>(view) >= p.views.size()) return fail("no view " + std::to_string(view));
    return {};
}
}  // namespace

Expected<std::vector<model::SphereOutline>> Session::findSpheres(int view, std::optional<int> photoId) {
    if (auto st = checkView(m_project, view); !st) return std::unexpected(st.error());
    const model::Photo* photo = nullptr;
    for (const auto& p : m_project.photos)
        if (p.view == view && (!photoId || p.id == *photoId)) {
            photo = &p;
            break;
        }
    if (!photo)
        return fail(photoId ? "no photo " + std::to_string(*photoId) + " in view \"" + m_project.views[view].name + "\""
                            : "view \"" + m_project.views[view].name + "\" has no photo to find the sphere on");
    auto image = io::loadLinearImage(photoPath(*photo));
    if (!image) return std::unexpected(image.error());
    auto found = calib::detectSpheres(image->rgb);
    if (found) {
        *found = mirrorBallsAmong(*found, image->rgb);
        if (found->empty()) found = fail("no chrome sphere found (only round objects that light up broadly)");
    }
    if (!found) return fail(photoPath(*photo).string() + ": " + found.error().message +
                            " (give the outline with --circle CX,CY,R or --rim points)");
    if (auto st = setSpheres(view, *found); !st) return std::unexpected(st.error());
    return *found;
}

Status Session::setSpheres(int view, std::vector<model::SphereOutline> spheres) {
    if (auto st = checkView(m_project, view); !st) return st;
    const auto& cam = m_project.views[view].camera;
    for (const auto& s : spheres)
        if (!(s.radius > 0) || s.center.x() < 0 || s.center.y() < 0 || s.center.x() > cam.width - 1 ||
            s.center.y() > cam.height - 1)
            return fail("a sphere outline must have a positive radius and its centre inside the " +
                        std::to_string(cam.width) + "×" + std::to_string(cam.height) + " photo");
    const auto before = m_project.views[view].spheres;
    const std::vector<model::Photo> photosBefore = m_project.photos;
    m_project.views[view].spheres = std::move(spheres);
    // The highlights were found inside the old outlines: they cannot be read through the new ones
    // (a new focal then keeps the light as it is; `relume lights` finds them again).
    for (auto& p : m_project.photos)
        if (p.view == view) p.highlights.clear();
    if (auto st = save(); !st) {
        m_project.views[view].spheres = before;
        m_project.photos = photosBefore;
        return st;
    }
    m_momentsValid = false;  // the masks changed: projections are recomputed (cache keys differ)
    m_store = samples::SampleStore(m_mesh.vertexCount());
    return {};
}

Expected<std::vector<LightDetection>> Session::detectLights(int view, bool all, const Job& job) {
    if (auto st = checkView(m_project, view); !st) return std::unexpected(st.error());
    if (m_project.views[view].spheres.empty()) {
        auto found = findSpheres(view);
        if (!found) return std::unexpected(found.error());
    }
    const auto& v = m_project.views[view];
    std::vector<LightDetection> out;
    model::Project updated = m_project;
    std::vector<std::size_t> todo;
    for (std::size_t i = 0; i < updated.photos.size(); ++i) {
        const auto& p = updated.photos[i];
        const bool given = p.lightSource == model::LightSource::Manual || p.lightSource == model::LightSource::LpFile;
        if (p.view == view && (all || !given)) todo.push_back(i);
    }
    for (std::size_t k = 0; k < todo.size(); ++k) {
        job.checkCancelled();
        job.report(static_cast<double>(k) / todo.size(), "finding highlights");
        auto& p = updated.photos[todo[k]];
        LightDetection d;
        if (auto image = io::loadLinearImage(photoPath(p)); !image) {
            d.message = image.error().message;
        } else if (image->rgb.cols != v.camera.width || image->rgb.rows != v.camera.height) {
            d.message = "the photo's size differs from its view's camera";
        } else {
            d = detectLight(image->rgb, v.spheres, v.camera);
        }
        d.photo = p.id;
        d.file = p.originalName;
        applyDetection(p, d);
        out.push_back(d);
    }
    const model::Project before = std::move(m_project);
    m_project = std::move(updated);
    if (auto st = save(); !st) {
        m_project = before;
        return std::unexpected(st.error());
    }
    m_store = samples::SampleStore(m_mesh.vertexCount());  // lights changed: reload from the cache
    m_momentsValid = false;
    job.report(1.0, "finding highlights");
    return out;
}

Status Session::setLight(int photoId, const Eigen::Vector3d& lightLp) {
    auto it = std::find_if(m_project.photos.begin(), m_project.photos.end(),
                           [&](const model::Photo& p) { return p.id == photoId; });
    if (it == m_project.photos.end()) return fail("no photo " + std::to_string(photoId));
    auto d = model::normalizedDirection(lightLp);
    if (!d) return fail("photo " + std::to_string(photoId) + ": " + d.error().message);
    const model::Photo before = *it;
    it->lightLp = *d;
    it->highlights.clear();
    it->lightSource = model::LightSource::Manual;
    it->lightStatus = model::LightStatus::Ok;
    it->lightConfidence = 1.0;
    it->lightMessage.clear();
    if (auto st = save(); !st) {
        *it = before;
        return st;
    }
    m_store.remove(photoId);
    m_momentsValid = false;
    return {};
}

Status Session::exportLp(int view, const fs::path& path) const {
    if (auto st = checkView(m_project, view); !st) return st;
    if (auto st = checkOutput(path, "the .lp file"); !st) return st;
    std::vector<io::LpEntry> entries;
    for (const auto& p : m_project.photos)
        if (p.view == view && model::hasUsableLight(p))
            entries.push_back({p.originalName, p.originalName, *p.lightLp, 1.0});
    if (entries.empty()) return fail("view \"" + m_project.views[view].name + "\" has no photo with a usable light to export");
    return io::writeLp(path, entries);
}

Expected<LpImport> Session::importLp(int view, const fs::path& path) {
    if (auto st = checkView(m_project, view); !st) return std::unexpected(st.error());
    auto lp = io::readLp(path);
    if (!lp) return std::unexpected(lp.error());
    LpImport result;
    result.notes = lp->notes;
    model::Project updated = m_project;
    for (auto& p : updated.photos) {
        if (p.view != view) continue;
        const io::LpEntry* e = lp->find(p.originalName);
        if (!e) {
            result.notes.push_back(p.originalName + " is not in " + path.filename().string() + ": its light is unchanged");
            continue;
        }
        p.lightLp = e->light;
        p.highlights.clear();
        p.lightSource = model::LightSource::LpFile;
        p.lightStatus = model::LightStatus::Ok;
        p.lightConfidence = 1.0;
        p.lightMessage.clear();
        ++result.matched;
    }
    if (result.matched == 0) return fail(path.string() + " names none of the photos of view \"" + m_project.views[view].name + "\"");
    const model::Project before = std::move(m_project);
    m_project = std::move(updated);
    if (auto st = save(); !st) {
        m_project = before;
        return std::unexpected(st.error());
    }
    m_store = samples::SampleStore(m_mesh.vertexCount());
    m_momentsValid = false;
    return result;
}

}  // namespace relume::pipeline
