#include "pipeline/view_setup.h"

#include "io/camera_json.h"
#include "model/project.h"
#include "pipeline/alignment.h"

namespace relume::pipeline {

Expected<NewViewResult> addView(Session& s, const NewView& request) {
    const bool fromPhoto = !request.photo.empty();
    if (fromPhoto == !request.camera.empty())
        return fail(ErrorCode::InvalidArgument, "a new view needs a camera file or a photo (one of them)");
    NewViewResult out;
    out.aligned = !fromPhoto;
    auto camera = fromPhoto ? cameraFromPhoto(request.photo, request.focalPx, &out.focalFrom)
                            : io::readCameraFile(request.camera);
    if (!camera) return std::unexpected(camera.error());
    out.camera = *camera;
    const std::string shown = request.name.empty() ? "view" + std::to_string(s.project().views.size()) : request.name;
    const std::string summary = fromPhoto ? "added view \"" + shown + "\" (pose from a photo, not aligned)"
                                          : "added view \"" + shown + "\" (camera " + request.camera.filename().string() + ")";
    // The view and, from a photo, its placeholder pose: one change.
    auto added = s.inOneEntry("view add", summary, {{"view", shown}}, [&]() -> Status {
        auto v = s.addView(*camera, request.name);
        if (!v) return std::unexpected(v.error());
        out.view = *v;
        if (!fromPhoto) return {};
        // The pose is not known yet: say so wherever the view's camera is shown.
        return s.setCamera(out.view, *camera,
                           "from photo (focal: " + out.focalFrom + "; " + std::string(model::kPoseNotAligned) + ")");
    });
    if (!added) return std::unexpected(added.error());
    return out;
}

}  // namespace relume::pipeline
