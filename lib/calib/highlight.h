#pragma once
// The highlight of the light on a chrome sphere in one photo (METHOD.md "Calibration"): the
// intensity-weighted centroid of the brightest compact blob inside the sphere's outline, to
// sub-pixel precision. Each detection says how sure it is and, when it is not, why.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>

#include "calib/sphere_outline.h"

namespace relume::calib {

enum class DetectionStatus { Ok, Doubtful, Failed };
const char* detectionStatusName(DetectionStatus s);  // "ok" | "doubtful" | "failed"

struct Highlight {
    DetectionStatus status = DetectionStatus::Failed;
    Eigen::Vector2d pixel{0, 0};  // full-photo pixel coordinates
    double confidence = 0;        // 0..1: contrast over the sphere's background × uniqueness
    double peak = 0, background = 0;  // linear luminance
    bool clipped = false;         // the blob holds saturated pixels (its centroid is still used)
    double areaFraction = 0;      // the blob's share of the sphere's area (a point light's is tiny)
    std::string message;          // why it failed or is doubtful; empty when ok
};

struct HighlightOptions {
    double rimMargin = 0.02;       // fraction of the radius left out along the rim (its reflections)
    double minContrast = 0.02;     // peak − background, linear luminance, below which nothing is found
    double darkPeak = 0.004;       // a photo whose brightest sphere pixel is below this is "too dark"
    double threshold = 0.5;        // blob = pixels above background + threshold × (peak − background)
    double rivalRatio = 0.6;       // a second blob with at least this share of the peak is a rival
    double maxAreaFraction = 0.04; // a blob larger than this share of the sphere is not a point light
    double saturation = 0.98;
};

// photo: linear RGB float (CV_32FC3) or a crop of it, with `origin` the crop's top-left pixel in
// the full photo (outline coordinates are full-photo coordinates).
Highlight detectHighlight(const cv::Mat& photo, const SphereOutline& outline,
                          const HighlightOptions& options = {}, cv::Point origin = {0, 0});

// Whether a round thing found in a photo behaves like a chrome ball: a mirror shows a point light
// as a small highlight on a dark body; a matte round object (or the object itself) lights up
// broadly. Judged on one photo with the light on.
bool looksLikeMirrorBall(const cv::Mat& photo, const SphereOutline& outline, const HighlightOptions& options = {});

// The pixel rectangle of the photo that holds the outline (grown by a few pixels), clipped to the
// image: decode once, then work on this crop.
cv::Rect outlineBounds(const SphereOutline& outline, cv::Size image, int margin = 4);

}  // namespace relume::calib
