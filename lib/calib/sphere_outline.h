#pragma once
// Finding the image outline of a calibration sphere (chrome ball) in a photo, and fitting it to
// points the user gives. Pixel coordinates with OpenCV's convention (pixel (0,0) is the centre of
// the top-left pixel), in the full-resolution photo.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "base/error.h"
#include "model/sphere_outline.h"

namespace relume::calib {

// The outline type is a plain value of the model (views store it); calib finds and fits it.
using SphereOutline = model::SphereOutline;

struct SphereDetectOptions {
    double minRadius = 10;        // pixels in the full photo; smaller spheres are refused
    double maxRadiusFraction = 0.45;  // of the image's shorter side (cropped captures frame the sphere large)
    int maxSpheres = 4;
    int workingSize = 1024;       // longest side of the downscaled copy used for the coarse search
    // Ellipse instead of circle when its rim residual is at least this much smaller (pixels).
    double ellipseGain = 0.15;
};

// Finds the spheres in a photo (linear RGB float, CV_32FC3): a coarse circle search on a
// downscaled copy, then a sub-pixel rim fit on the full-resolution pixels around each candidate.
// Fails with a message when no sphere is found. Spheres touching the image border are refused
// with a message ("partly outside the frame").
Expected<std::vector<SphereOutline>> detectSpheres(const cv::Mat& photo, const SphereDetectOptions& options = {});

// Refines a rough outline (from the user or the coarse search) with a sub-pixel rim fit.
Expected<SphereOutline> refineOutline(const cv::Mat& photo, const SphereOutline& rough,
                                      const SphereDetectOptions& options = {});

// Fits an outline to rim points given by the user: a circle from ≥ 3 points, an ellipse from ≥ 5
// when `ellipse` is set.
Expected<SphereOutline> fitOutline(const std::vector<Eigen::Vector2d>& rimPoints, bool ellipse);

// The region an outline covers (CV_8U, 255 inside the outline grown by `margin` pixels), for
// masking the spheres out of the projection onto the mesh.
void drawOutlineMask(cv::Mat& mask, const SphereOutline& outline, double margin);

}  // namespace relume::calib
