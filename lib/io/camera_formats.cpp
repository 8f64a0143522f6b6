#include "io/camera_formats.h"

#include "io/camera_format_detail.h"
#include "io/camera_json.h"

// The conventions of each format, as read in the tools' own code and documentation, and how
// they map to Relume's model (OpenCV: x_cam = R·x_world + t, camera looking down +z, image x
// right and y down, pixel (0,0) = centre of the top-left pixel) are written at the top of each
// format's file: camera_format_meshlab.cpp, camera_format_colmap.cpp, camera_format_metashape.cpp.
// docs/project-format.md "Camera files" sums them up.

namespace relume::io {
namespace fs = std::filesystem;

namespace {

std::string stem(const std::string& name) {
    const auto dot = name.find_last_of('.');
    return dot == std::string::npos || dot == 0 ? name : name.substr(0, dot);
}

}  // namespace

std::optional<CameraFormat> parseCameraFormat(std::string_view name) {
    if (name == "json") return CameraFormat::Json;
    if (name == "mlp" || name == "meshlab") return CameraFormat::MeshLab;
    if (name == "colmap") return CameraFormat::Colmap;
    if (name == "metashape") return CameraFormat::Metashape;
    return std::nullopt;
}

const char* cameraFormatName(CameraFormat format) {
    switch (format) {
        case CameraFormat::Json: return "json";
        case CameraFormat::MeshLab: return "mlp";
        case CameraFormat::Colmap: return "colmap";
        case CameraFormat::Metashape: return "metashape";
    }
    return "?";
}

Expected<std::vector<NamedCamera>> importCameras(const fs::path& file, CameraFormat format,
                                                 std::vector<std::string>* notes) {
    std::error_code ec;
    if (format != CameraFormat::Colmap && !fs::is_regular_file(file, ec))
        return fail(file.string() + ": no such file");
    switch (format) {
        case CameraFormat::Json: {
            auto c = readCameraFile(file);
            if (!c) return std::unexpected(c.error());
            return std::vector<NamedCamera>{{"", *c}};
        }
        case CameraFormat::MeshLab: return detail::importMeshLab(file, notes);
        case CameraFormat::Colmap: return detail::importColmap(file);
        case CameraFormat::Metashape: return detail::importMetashape(file, notes);
    }
    return fail("unknown camera format");
}

Status exportCameras(const fs::path& file, CameraFormat format, const std::vector<NamedCamera>& cameras) {
    if (cameras.empty()) return fail("no camera to export");
    switch (format) {
        case CameraFormat::Json:
            if (cameras.size() != 1) return fail("a camera JSON file holds one camera, not " + std::to_string(cameras.size()));
            return writeCameraFile(file, cameras.front().camera);
        case CameraFormat::MeshLab: return detail::exportMeshLab(file, cameras);
        case CameraFormat::Colmap: return detail::exportColmap(file, cameras);
        case CameraFormat::Metashape: return detail::exportMetashape(file, cameras);
    }
    return fail("unknown camera format");
}

Expected<model::Camera> pickCamera(const std::vector<NamedCamera>& cameras, const std::string& image) {
    if (cameras.empty()) return fail("the file holds no camera");
    auto names = [&] {
        std::string list;
        for (std::size_t i = 0; i < cameras.size() && i < 10; ++i)
            list += (i ? ", " : "") + (cameras[i].image.empty() ? std::string("(unnamed)") : cameras[i].image);
        if (cameras.size() > 10) list += ", … (" + std::to_string(cameras.size()) + " in all)";
        return list;
    };
    const std::string wanted = detail::baseName(image);
    if (!wanted.empty()) {
        for (bool ignoreExtension : {false, true}) {
            std::vector<const NamedCamera*> hits;
            for (const auto& c : cameras)
                if (ignoreExtension ? stem(c.image) == stem(wanted) : c.image == wanted) hits.push_back(&c);
            if (hits.size() == 1) return hits.front()->camera;
            if (hits.size() > 1)
                return fail("several cameras are for image \"" + wanted + "\" (" + names() + "); name it exactly");
        }
    }
    if (cameras.size() == 1 && (wanted.empty() || cameras.front().image.empty())) return cameras.front().camera;
    if (wanted.empty())
        return fail(ErrorCode::AmbiguousCamera,
                    "the file holds " + std::to_string(cameras.size()) + " cameras (" + names() + "); choose one by its image name");
    return fail(ErrorCode::AmbiguousCamera,
                "no camera for image \"" + wanted + "\" in the file (it has: " + names() + "); choose one by its image name");
}

}  // namespace relume::io
