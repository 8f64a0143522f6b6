#pragma once
// Comparison of a render with a photo on the object's pixels (METHOD.md "Validation"): RMSE and
// PSNR (peak 1) over all three channels, in linear RGB and in sRGB-encoded values, and a
// colour-coded error map. Error map scale (fixed, so maps compare across photos and projects):
// the per-pixel error is the RMS over channels of the sRGB-encoded difference, shown as
// light green (144,238,144) at 0, yellow (255,255,0) at 0.05 and red (255,0,0) at 0.10 and above
// (0.10 ≈ 25 levels of 8 bits); pixels outside the comparison show the photo in dim grey.
#include <opencv2/core.hpp>

namespace relume::render {

struct ImageComparison {
    double rmseLinear = 0, psnrLinear = 0;
    double rmseSrgb = 0, psnrSrgb = 0;
    std::size_t pixels = 0;
    cv::Mat errorMap;  // CV_8UC3, R G B order
};

constexpr double kErrorMapYellow = 0.05;
constexpr double kErrorMapRed = 0.10;

// render: CV_32FC3 or CV_32FC4 linear; photo: CV_32FC3 linear; mask: CV_8U, non-zero = compare.
ImageComparison compareImages(const cv::Mat& render, const cv::Mat& photo, const cv::Mat& mask);

double psnrFromRmse(double rmse);

}  // namespace relume::render
