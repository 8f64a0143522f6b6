#include "capture/camera.h"

namespace relume::capture {

std::string CameraInfo::key() const { return serial.empty() ? port : serial + "@" + port; }

bool CameraInfo::sameCamera(const CameraInfo& other) const {
    if (!serial.empty() || !other.serial.empty()) return serial == other.serial && model == other.model;
    return port == other.port && model == other.model;  // without serials only the port tells them apart
}

const std::vector<std::string>& operatorSettingKeys() {
    static const std::vector<std::string> keys{"iso", "shutter", "aperture", "format", "whitebalance", "target"};
    return keys;
}

Expected<CameraInfo> chooseCamera(const std::vector<CameraInfo>& found, const std::string& wanted) {
    if (found.empty())
        return fail(ErrorCode::NoCamera,
                    "no camera found: connect it by USB, switch it on and set it to PTP (or 'PC') mode if it asks");
    std::vector<CameraInfo> matches;
    for (const auto& c : found)
        if (wanted.empty() || c.key() == wanted || c.serial == wanted || c.port == wanted || c.model == wanted)
            matches.push_back(c);
    if (matches.size() == 1) return matches.front();
    std::string list;
    for (const auto& c : found) list += "\n  " + c.key() + "  " + c.model;
    if (matches.empty())
        return fail(ErrorCode::NoCamera, "no camera matches \"" + wanted + "\"; connected:" + list);
    return fail(ErrorCode::SeveralCameras, std::to_string(found.size()) +
                                               " cameras are connected; choose one by its key (or serial, port or model):" + list);
}

}  // namespace relume::capture
