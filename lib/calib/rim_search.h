#pragma once
// The rim search around a rough sphere outline: edges along rays from its centre, a RANSAC
// circle and ellipse over the rim candidates, and the boosted crop of the photo it reads.
// Internal to calib (the API is calib/sphere_outline.h).
#include <opencv2/core.hpp>
#include <optional>

#include "calib/conic_fit.h"
#include "calib/sphere_outline.h"

namespace relume::calib::detail {

// Rays of a rim search, evenly spread around the outline.
inline constexpr int kRays = 360;

struct RimSearch {
    std::optional<RobustFit> fit;
    int rays = 0;  // rays that could be searched (inside the photo)
};

// The photo around an outline, converted and boosted for the rim search: only this neighbourhood
// is processed at full resolution (photos can be 24 MP).
struct RimCrop {
    cv::Rect roi;
    // The brightest channel, boosted to find the rim's edges and linear to place them.
    cv::Mat boosted, linear;
    double noiseFloor = 0;
    bool ok = false;
};

// The pixels a rim search around `guess` with a radial window of ±`window` reads.
cv::Rect cropAround(const SphereOutline& guess, double window, cv::Size size);

RimCrop makeCrop(const cv::Mat& photo, cv::Rect roi);

// One round of rim search around `guess` with a radial window of ±`window` pixels.
RimSearch searchRim(const RimCrop& crop, cv::Size photoSize, const SphereOutline& guess, double window,
                    const SphereDetectOptions& options);

}  // namespace relume::calib::detail
