#pragma once
// Adding a view, as the CLI's add-view and the studio's new-project wizard both do: from a
// camera file (its pose known), or from a photo alone (its size and EXIF focal; the pose a
// placeholder until the view is aligned). One journal entry either way.
#include <filesystem>
#include <optional>
#include <string>

#include "base/error.h"
#include "model/camera.h"
#include "pipeline/session.h"

namespace relume::pipeline {

struct NewView {
    std::filesystem::path camera;  // a camera JSON (io/camera_json.h); or
    std::filesystem::path photo;   // a photo to take the size and focal from
    std::optional<double> focalPx; // with `photo`: the focal, when its EXIF has none
    std::string name;              // default: "view<N>"
};

struct NewViewResult {
    int view = 0;
    model::Camera camera;
    std::string focalFrom;  // from a photo: where the focal came from ("EXIF ...", "given")
    bool aligned = true;    // false: the pose is a placeholder (align before fitting)
};

// Exactly one of `camera` and `photo` must be given.
Expected<NewViewResult> addView(Session& session, const NewView& request);

}  // namespace relume::pipeline
