#include "model/project.h"

#include <algorithm>
#include <cctype>

#include "model/light.h"

namespace relume::model {

const Photo* Project::findPhoto(int id) const {
    for (const auto& p : photos)
        if (p.id == id) return &p;
    return nullptr;
}

std::optional<Eigen::Vector3d> worldLight(const Project& project, const Photo& photo) {
    if (!photo.lightLp || photo.view < 0 || static_cast<std::size_t>(photo.view) >= project.views.size())
        return std::nullopt;
    return lpToWorld(*photo.lightLp, project.views[photo.view].camera);
}

std::optional<std::string> viewNameProblem(std::string_view name) {
    if (name.empty()) return "a view name cannot be empty";
    if (std::all_of(name.begin(), name.end(), [](unsigned char c) { return std::isdigit(c); }))
        return "a view name cannot be a number (numbers address views by index)";
    if (name == "." || name == "..") return "a view name cannot be \".\" or \"..\"";
    if (name.size() > 100) return "a view name can have at most 100 bytes";
    if (name.front() == ' ' || name.back() == ' ') return "a view name cannot begin or end with a space";
    for (unsigned char c : name) {
        if (c == '/' || c == '\\') return "a view name is a name, not a path: it cannot hold / or \\";
        if (c < 0x20 || c == 0x7f) return "a view name cannot hold control characters";
    }
    return std::nullopt;
}

const char* roleName(PhotoRole r) {
    switch (r) {
        case PhotoRole::Fit: return "fit";
        case PhotoRole::Control: return "control";
        case PhotoRole::Skipped: return "skipped";
    }
    return "fit";
}

const char* statusName(PhotoStatus s) {
    switch (s) {
        case PhotoStatus::New: return "new";
        case PhotoStatus::Projected: return "projected";
        case PhotoStatus::Failed: return "failed";
    }
    return "new";
}

std::optional<PhotoRole> parseRole(std::string_view s) {
    if (s == "fit") return PhotoRole::Fit;
    if (s == "control") return PhotoRole::Control;
    if (s == "skipped") return PhotoRole::Skipped;
    return std::nullopt;
}

std::optional<PhotoStatus> parseStatus(std::string_view s) {
    if (s == "new") return PhotoStatus::New;
    if (s == "projected") return PhotoStatus::Projected;
    if (s == "failed") return PhotoStatus::Failed;
    return std::nullopt;
}

const char* lightSourceName(LightSource s) {
    switch (s) {
        case LightSource::None: return "none";
        case LightSource::Manual: return "manual";
        case LightSource::LpFile: return "lp";
        case LightSource::Sphere: return "sphere";
    }
    return "none";
}

const char* lightStatusName(LightStatus s) {
    switch (s) {
        case LightStatus::Ok: return "ok";
        case LightStatus::Doubtful: return "doubtful";
        case LightStatus::Failed: return "failed";
    }
    return "failed";
}

std::optional<LightSource> parseLightSource(std::string_view s) {
    for (auto v : {LightSource::None, LightSource::Manual, LightSource::LpFile, LightSource::Sphere})
        if (s == lightSourceName(v)) return v;
    return std::nullopt;
}

std::optional<LightStatus> parseLightStatus(std::string_view s) {
    for (auto v : {LightStatus::Ok, LightStatus::Doubtful, LightStatus::Failed})
        if (s == lightStatusName(v)) return v;
    return std::nullopt;
}

}  // namespace relume::model
