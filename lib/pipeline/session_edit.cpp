// Session: the edits a GUI's undo stack and the CLI share: remove photos and views, set a photo's
// role, clear a light. Each is one commit (session_commit.cpp), taken back by undo().
#include <algorithm>
#include <set>

#include "pipeline/session.h"

namespace relume::pipeline {

std::string photoIdList(const std::vector<int>& ids) {
    std::string s;
    for (int id : ids) s += (s.empty() ? "" : ", ") + std::to_string(id);
    return s;
}

Status Session::removePhotos(const std::vector<int>& ids) {
    if (ids.empty()) return fail(ErrorCode::InvalidArgument, "no photo given");
    const std::set<int> gone(ids.begin(), ids.end());
    for (int id : gone)
        if (!m_project.findPhoto(id)) return fail(ErrorCode::NotFound, "no photo " + std::to_string(id) + " in the project", {id});
    model::Project after = m_project;
    Change change;
    for (const auto& p : after.photos)
        if (gone.count(p.id)) change.removed.push_back(p.file);
    std::erase_if(after.photos, [&](const model::Photo& p) { return gone.count(p.id) > 0; });
    change.command = "photo remove";
    change.summary = "removed photo" + std::string(gone.size() > 1 ? "s " : " ") + photoIdList({gone.begin(), gone.end()});
    change.args = {{"photos", std::vector<int>(gone.begin(), gone.end())}};
    change.events.push_back(PhotosRemoved{{gone.begin(), gone.end()}});
    if (auto st = commit(std::move(after), std::move(change)); !st) return st;
    for (int id : gone)
        if (m_store.remove(id)) m_momentsValid = false;
    return {};
}

Status Session::setRole(const std::vector<int>& ids, model::PhotoRole role) {
    if (ids.empty()) return fail(ErrorCode::InvalidArgument, "no photo given");
    model::Project after = m_project;
    Change change;
    std::vector<int> changed;
    for (int id : ids) {
        auto it = std::find_if(after.photos.begin(), after.photos.end(), [&](const model::Photo& p) { return p.id == id; });
        if (it == after.photos.end()) return fail(ErrorCode::NotFound, "no photo " + std::to_string(id) + " in the project", {id});
        if (it->role == role) continue;
        it->role = role;
        changed.push_back(id);
        change.events.push_back(PhotoRoleChanged{id, role});
    }
    if (changed.empty()) return {};  // nothing to journal: undo would take back nothing
    change.command = "photo role";
    change.summary = std::string("photo") + (changed.size() > 1 ? "s " : " ") + photoIdList(changed) + " → " + model::roleName(role);
    change.args = {{"photos", changed}, {"role", model::roleName(role)}};
    return commit(std::move(after), std::move(change));
}

Status Session::removeView(int view) {
    if (view < 0 || static_cast<std::size_t>(view) >= m_project.views.size())
        return fail(ErrorCode::NotFound, "no view " + std::to_string(view));
    model::Project after = m_project;
    const std::string name = after.views[view].name;
    Change change;
    std::vector<int> photos;
    for (const auto& p : after.photos)
        if (p.view == view) {
            change.removed.push_back(p.file);
            photos.push_back(p.id);
        }
    // A separate chart photo's copy goes with the view (a chart that is one of its photos went above).
    if (const auto& c = after.views[view].color; c && c->chartFile.rfind("charts/", 0) == 0) change.removed.push_back(c->chartFile);
    std::erase_if(after.photos, [&](const model::Photo& p) { return p.view == view; });
    for (auto& p : after.photos)
        if (p.view > view) --p.view;
    after.views.erase(after.views.begin() + view);
    change.command = "view remove";
    change.summary = "removed view \"" + name + "\"" + (photos.empty() ? "" : " and its photos " + photoIdList(photos));
    change.args = {{"view", name}, {"photos", photos}};
    if (!photos.empty()) change.events.push_back(PhotosRemoved{photos});
    change.events.push_back(ViewRemoved{view, name});
    if (auto st = commit(std::move(after), std::move(change)); !st) return st;
    resetDerivedState();  // view indices moved: every per-view state is rebuilt
    return {};
}

Status Session::clearLight(int photoId) {
    model::Project after = m_project;
    auto it = std::find_if(after.photos.begin(), after.photos.end(), [&](const model::Photo& p) { return p.id == photoId; });
    if (it == after.photos.end()) return fail(ErrorCode::NotFound, "no photo " + std::to_string(photoId) + " in the project", {photoId});
    if (!it->lightLp && it->lightSource == model::LightSource::None) return {};
    it->lightLp.reset();
    it->highlights.clear();
    it->lightSource = model::LightSource::None;
    it->lightStatus = model::LightStatus::Ok;
    it->lightConfidence = 1.0;  // as a photo added without a light
    it->lightMessage.clear();
    Change change;
    change.command = "light clear";
    change.summary = "cleared the light of photo " + std::to_string(photoId);
    change.args = {{"photo", photoId}};
    change.events.push_back(LightChanged{photoId, model::LightSource::None, model::LightStatus::Ok, std::nullopt, 0});
    if (auto st = commit(std::move(after), std::move(change)); !st) return st;
    if (m_store.remove(photoId)) m_momentsValid = false;
    return {};
}

Status Session::recordPhotoDigests(const std::vector<std::pair<int, io::FileDigest>>& digests) {
    model::Project after = m_project;
    std::vector<int> ids;
    for (const auto& [id, digest] : digests) {
        auto it = std::find_if(after.photos.begin(), after.photos.end(), [&](const model::Photo& p) { return p.id == id; });
        if (it == after.photos.end()) return fail(ErrorCode::NotFound, "no photo " + std::to_string(id) + " in the project", {id});
        if (!it->sha256.empty()) continue;
        it->bytes = digest.bytes;
        it->sha256 = digest.sha256;
        ids.push_back(id);
    }
    if (ids.empty()) return {};
    Change change;
    change.command = "check repair";
    change.summary = "recorded the size and SHA-256 of " + std::to_string(ids.size()) + " photo(s)";
    change.args = {{"photos", ids}};
    change.derived = true;
    return commit(std::move(after), std::move(change));
}

}  // namespace relume::pipeline
