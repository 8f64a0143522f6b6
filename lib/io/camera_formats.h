#pragma once
// Camera files of other tools, converted to and from Relume's one camera model (model::Camera,
// OpenCV conventions). Each format's conventions are documented where it is converted
// (camera_format_meshlab.cpp, camera_format_colmap.cpp, camera_format_metashape.cpp) and in
// docs/project-format.md "Camera files":
//   json       Relume's camera JSON (io/camera_json.h), one camera
//   mlp        a MeshLab project: the VCG shots of its rasters
//   colmap     a COLMAP text model: cameras.txt + images.txt (either file, or their folder)
//   metashape  an Agisoft Metashape (PhotoScan) camera XML (File > Export > Export Cameras)
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/error.h"
#include "model/camera.h"

namespace relume::io {

enum class CameraFormat { Json, MeshLab, Colmap, Metashape };

// "json", "mlp", "colmap", "metashape" (also "meshlab"); nullopt otherwise.
std::optional<CameraFormat> parseCameraFormat(std::string_view name);
const char* cameraFormatName(CameraFormat format);

struct NamedCamera {
    std::string image;  // the photo the file associates with the camera (base name); "" for json
    model::Camera camera;
};

// Every camera the file holds, in file order. Problems that do not stop the import (a Metashape
// camera that was not aligned, a MeshLab mesh with its own transform) are appended to `notes`.
Expected<std::vector<NamedCamera>> importCameras(const std::filesystem::path& file, CameraFormat format,
                                                 std::vector<std::string>* notes = nullptr);

// Writes the cameras (json: exactly one). colmap: `file` is images.txt or the folder; cameras.txt
// goes beside images.txt. Refuses what the format cannot hold (distortion in a MeshLab shot).
Status exportCameras(const std::filesystem::path& file, CameraFormat format, const std::vector<NamedCamera>& cameras);

// The camera for an image name: matched by base name (case-sensitive), then ignoring the
// extension; with an empty name, the only camera. Fails listing the names otherwise.
Expected<model::Camera> pickCamera(const std::vector<NamedCamera>& cameras, const std::string& image);

}  // namespace relume::io
