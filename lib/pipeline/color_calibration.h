#pragma once
// Colour calibration from a ColorChecker Classic photo (docs/method.md "Colour calibration"): find the
// chart, measure its patches, fit the correction, report CIEDE2000 before and after, and draw a
// before/after image with the patches marked. Session::calibrateColor stores the result in a view.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <string>

#include "base/error.h"
#include "base/job.h"
#include "calib/chart_detection.h"
#include "calib/color_fit.h"
#include "model/color_correction.h"

namespace relume::pipeline {

struct ColorRequest {
    model::ColorModel model = model::ColorModel::Channel;
    model::ColorFitSpace space = model::ColorFitSpace::Linear;
    model::ToneCurve curve = model::ToneCurve::None;
    std::string reference = "xrite";  // "xrite" | "babelcolor" | a CSV file of 24 "L,a,b" lines
    std::optional<std::array<Eigen::Vector2d, 4>> corners;  // by hand, else detected
    double saturation = 0.98;
    std::optional<std::filesystem::path> comparisonImage;  // before/after PNG to write
};

struct ColorReport {
    std::filesystem::path chartPhoto;
    calib::ChartMeasurement chart;
    calib::ColorFit fit;
};

// Measures the chart in a photo and fits the correction; writes the comparison image if asked.
// Changes nothing else.
Expected<ColorReport> calibrateFromChart(const std::filesystem::path& chartPhoto, const ColorRequest& request,
                                         const Job& job = Job::quiet());
// The same on a photo already read (linear RGB CV_32FC3); chartPhoto names it in messages.
Expected<ColorReport> calibrateFromImage(const cv::Mat& photo, const std::filesystem::path& chartPhoto,
                                         const ColorRequest& request, const Job& job = Job::quiet());

// The before/after image: the chart's surroundings as photographed (left) and corrected (right),
// 8-bit sRGB; each patch's averaged region outlined (green: used, red: not) with its number, and
// a small square of the reference colour in its middle, to compare by eye.
cv::Mat chartComparisonImage(const cv::Mat& photo, const calib::ChartMeasurement& chart, const calib::ColorFit& fit);

// Applies the correction to a linear RGB image in place, clamped to [0, 1] (as it is shown).
// Pixels that leave [0, limit) in any channel are marked in `outOfRange` (CV_8U, 255) when given.
void applyColorCorrection(cv::Mat& linearRgb, const model::ColorCorrection& correction, cv::Mat* outOfRange = nullptr,
                          float limit = 1.0f);

}  // namespace relume::pipeline
