#pragma once
// A synthetic acquisition written to disk as a user would bring it: photos, the view's camera
// (camera.json) and the lights (lights.lp, .lp convention: view camera frame, y up, z towards
// the camera). Used by `relume demo`, the end-to-end tests and the benchmarks.
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <vector>

#include "base/error.h"
#include "base/job.h"
#include "model/camera.h"
#include "synth/materials.h"
#include "synth/photo_renderer.h"

namespace relume::synth {

struct AcquisitionSpec {
    int width = 640, height = 480;
    double fovYDeg = 30;
    double fill = 0.9;  // share of the image height the bounding sphere spans
    Eigen::Vector3d viewFrom{0, 0, 1};  // world direction from the object to the camera
    Eigen::Vector3d up{0, 1, 0};
    int fitLights = 40;
    int controlLights = 5;
    double minElevationDeg = 15, maxElevationDeg = 85;
    bool chromeSphere = true;
    bool sixteenBit = false;  // 16-bit linear PNG; otherwise 8-bit sRGB PNG
    unsigned seed = 1;
    SyntheticPhotoOptions photo;
    // With photo.analyticObject: render the control photos from the mesh instead (interpolated
    // normals, as the relighting renderer sees the object), so that validation compares the fit,
    // not the faceting of the mesh; above all the terminator of attached shadows, where a cubic
    // is discontinuous, then falls on the same pixels.
    bool controlsFromMesh = true;
};

// Directions on the hemisphere facing the camera (lp frame), spread evenly by a golden-angle
// spiral between the elevations, with a seeded jitter; `offset` in [0, 1) shifts the spiral so
// that control lights fall between fit lights.
std::vector<Eigen::Vector3d> hemisphereLights(int count, double minElevationDeg,
                                              double maxElevationDeg, double offset,
                                              unsigned seed);

struct AcquisitionFiles {
    std::filesystem::path folder, camera, lights;
    std::vector<std::filesystem::path> fitPhotos, controlPhotos;
    model::Camera view;
    std::optional<Sphere> sphere;
};

Expected<AcquisitionFiles> writeAcquisition(const std::filesystem::path& folder,
                                            const model::Mesh& mesh, const Material& material,
                                            const AcquisitionSpec& spec,
                                            const Job& job = Job::quiet());

}  // namespace relume::synth
