#pragma once
// Camera files in Relume's JSON with OpenCV conventions:
//   {"width","height","fx","fy","cx","cy","dist":[k1,k2,p1,p2,k3],"R":[[3x3 world→camera]],"t":[3]}
// "dist" may be omitted (no distortion) or shorter (missing terms are 0).
#include <filesystem>
#include <nlohmann/json.hpp>

#include "base/error.h"
#include "model/camera.h"

namespace relume::io {

Expected<model::Camera> cameraFromJson(const nlohmann::json& j);
nlohmann::json cameraToJson(const model::Camera& c);

Expected<model::Camera> readCameraFile(const std::filesystem::path& path);
Status writeCameraFile(const std::filesystem::path& path, const model::Camera& c);

}  // namespace relume::io
