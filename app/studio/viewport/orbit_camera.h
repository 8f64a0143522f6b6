#pragma once
// The viewport's camera: a model::Camera (OpenCV conventions, model/camera.h) at the widget's
// pixel size, turned, moved and zoomed about a target point by mouse gestures. Snapping to a
// view fits that view's camera into the widget (the whole image shown, aspect kept), so that a
// viewport of the view's own size draws exactly what `relume render --view` does.
#include <Eigen/Core>

#include "model/camera.h"

namespace relume::studio {

// The view's camera for a widget of width × height pixels: scaled by the largest factor that
// shows the whole image, centred (letterboxed). `placed` receives the image's rectangle in the
// widget (x, y, width, height), for the photo drawn over the render.
model::Camera fitCameraToWidget(const model::Camera& view, int width, int height, Eigen::Vector4d* placed = nullptr);

class OrbitCamera {
public:
    // Starts from `camera` (already at the widget's size), turning about `target` (world).
    void reset(const model::Camera& camera, const Eigen::Vector3d& target);
    // The widget was resized: the same pose and focal, the principal point at the new centre
    // shifted as before.
    void resize(int width, int height);
    // Mouse drags, in pixels: turn about the target (dx about the camera's up axis, dy about its
    // right axis; `degreesPerPixel`), move in the image plane, zoom (factor < 1 comes closer).
    void orbit(double dx, double dy, double degreesPerPixel = 0.4);
    void pan(double dx, double dy);
    void zoom(double factor);
    const model::Camera& camera() const { return m_camera; }
    const Eigen::Vector3d& target() const { return m_target; }

private:
    model::Camera m_camera;
    Eigen::Vector3d m_target = Eigen::Vector3d::Zero();
};

}  // namespace relume::studio
