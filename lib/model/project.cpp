#include "model/project.h"

namespace relume::model {

const Photo* Project::findPhoto(int id) const {
    for (const auto& p : photos)
        if (p.id == id) return &p;
    return nullptr;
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

}  // namespace relume::model
