#pragma once
// Cameras through libgphoto2: detection, single settings, trigger and event capture, streamed
// downloads, live view. Only the camera thread may call these (libgphoto2 serves one caller).
#include <memory>

#include "capture/camera.h"

namespace relume::capture {

std::unique_ptr<CameraDriver> gphotoDriver();

}  // namespace relume::capture
