#pragma once
// The image outline of a calibration sphere (chrome ball) in a view's photos: a circle, or an
// ellipse when the sphere is off-axis under a wide lens. Pixel coordinates with OpenCV's
// convention (pixel (0,0) is the centre of the top-left pixel), in the full-resolution photo. It
// stays fixed for the view (camera and sphere do not move while the lamp does).
#include <Eigen/Core>

namespace relume::model {

struct SphereOutline {
    Eigen::Vector2d center{0, 0};  // pixels
    double radius = 0;             // circle radius, pixels (for an ellipse: the mean semi-axis)
    // Ellipse: semi-axes a ≥ b (pixels) and the angle of axis a from image x (radians, towards
    // image y). A circle has a = b = radius, angle 0.
    double a = 0, b = 0, angle = 0;
    bool isEllipse = false;
    double rimResidual = 0;  // RMS distance of the rim points to the fitted curve, pixels
    int rimPoints = 0;       // points that supported the fit

    static SphereOutline circle(Eigen::Vector2d c, double r) {
        return {c, r, r, r, 0, false, 0, 0};
    }
    // True when the pixel lies inside the outline grown by `margin` pixels (negative: shrunk).
    bool contains(const Eigen::Vector2d& p, double margin = 0) const;
};

}  // namespace relume::model
