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
    if (!found)
        return fail(ErrorCode::NoSphere, photoPath(*photo).string() + ": " + found.error().message +
                                             " (give the sphere's outline: a circle, or points on its rim)",
                    {photo->id, m_project.views[view].name, photoPath(*photo).string()});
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
    model::Project after = m_project;
    const std::size_t count = spheres.size();
    after.views[view].spheres = std::move(spheres);
    // The highlights were found inside the old outlines: they cannot be read through the new ones
    // (a new focal then keeps the light as it is; detecting the lights again finds them).
    for (auto& p : after.photos)
        if (p.view == view) p.highlights.clear();
    const std::string& name = m_project.views[view].name;
    Change change{"sphere", "view \"" + name + "\": " + std::to_string(count) + " sphere outline(s)",
                  {{"view", name}, {"spheres", count}}};
    change.events.push_back(ViewChanged{view, "spheres"});
    if (auto st = commit(std::move(after), std::move(change)); !st) return st;
    m_momentsValid = false;  // the masks changed: projections are recomputed (cache keys differ)
    m_store = samples::SampleStore(m_mesh.vertexCount());
    return {};
}

Expected<std::vector<LightDetection>> Session::detectLights(int view, bool all, const Job& job) {
    if (auto st = checkView(m_project, view); !st) return std::unexpected(st.error());
    if (!m_project.views[view].spheres.empty()) return detectLightsOnSpheres(view, all, job);
    // The spheres found first, then the lights: one change, undone as one.
    std::vector<LightDetection> out;
    const std::string name = m_project.views[view].name;
    auto st = inOneEntry("lights", "view \"" + name + "\": spheres found, lights of its photos from them",
                         {{"view", name}, {"all", all}}, [&]() -> Status {
                             auto found = findSpheres(view);
                             if (!found) return std::unexpected(found.error());
                             auto lights = detectLightsOnSpheres(view, all, job);
                             if (!lights) return std::unexpected(lights.error());
                             out = std::move(*lights);
                             return {};
                         });
    if (!st) return std::unexpected(st.error());
    return out;
}

Expected<std::vector<LightDetection>> Session::detectLightsOnSpheres(int view, bool all, const Job& outer) {
    const Job job = withProgressEvents(outer);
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
    Change change{"lights", "view \"" + v.name + "\": lights of " + std::to_string(out.size()) + " photo(s) from the spheres",
                  {{"view", v.name}, {"all", all}}};
    for (const auto& d : out)
        change.events.push_back(LightChanged{d.photo, d.status == model::LightStatus::Failed ? model::LightSource::None
                                                                                            : model::LightSource::Sphere,
                                             d.status, d.lightLp, d.confidence});
    if (auto st = commit(std::move(updated), std::move(change)); !st) return std::unexpected(st.error());
    m_store = samples::SampleStore(m_mesh.vertexCount());  // lights changed: reload from the cache
    m_momentsValid = false;
    job.report(1.0, "finding highlights");
    return out;
}

Status Session::setLight(int photoId, const Eigen::Vector3d& lightLp) {
    model::Project after = m_project;
    auto it = std::find_if(after.photos.begin(), after.photos.end(), [&](const model::Photo& p) { return p.id == photoId; });
    if (it == after.photos.end()) return fail(ErrorCode::NotFound, "no photo " + std::to_string(photoId), {photoId});
    auto d = model::normalizedDirection(lightLp);
    if (!d) return fail(ErrorCode::InvalidArgument, "photo " + std::to_string(photoId) + ": " + d.error().message, {photoId});
    it->lightLp = *d;
    it->highlights.clear();
    it->lightSource = model::LightSource::Manual;
    it->lightStatus = model::LightStatus::Ok;
    it->lightConfidence = 1.0;
    it->lightMessage.clear();
    Change change{"light set", "photo " + std::to_string(photoId) + ": light set by hand",
                  {{"photo", photoId}, {"light_lp", {d->x(), d->y(), d->z()}}}};
    change.events.push_back(LightChanged{photoId, model::LightSource::Manual, model::LightStatus::Ok, *d, 1.0});
    if (auto st = commit(std::move(after), std::move(change)); !st) return st;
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
    const std::string& name = m_project.views[view].name;
    if (result.matched == 0)
        return fail(ErrorCode::NotFound, path.string() + " names none of the photos of view \"" + name + "\"",
                    {-1, name, path.string()});
    Change change{"lights import", "view \"" + name + "\": " + std::to_string(result.matched) + " light(s) from " +
                                       path.filename().string(),
                  {{"view", name}, {"file", path.string()}}};
    for (const auto& p : updated.photos)
        if (p.view == view && p.lightSource == model::LightSource::LpFile)
            change.events.push_back(LightChanged{p.id, p.lightSource, p.lightStatus, p.lightLp, p.lightConfidence});
    if (auto st = commit(std::move(updated), std::move(change)); !st) return std::unexpected(st.error());
    m_store = samples::SampleStore(m_mesh.vertexCount());
    m_momentsValid = false;
    return result;
}

}  // namespace relume::pipeline
