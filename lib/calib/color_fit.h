#pragma once
// The colour correction fitted from a measured chart (docs/method.md "Colour calibration"): the paper's
// gain and offset per channel (default), or a 3×3 matrix and offset. Fitted by least squares on
// the usable patches, either on linear sRGB values (the paper; bright patches weigh most) or on
// CIE Lab D50 (perceptual: every patch weighs by how different it looks), the latter by
// Levenberg–Marquardt from the linear solution. CIEDE2000 before and after is reported per patch.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "base/error.h"
#include "calib/chart_detection.h"
#include "calib/color_chart.h"
#include "model/color_correction.h"

namespace relume::calib {

struct PatchColor {
    Eigen::Vector3d measured = Eigen::Vector3d::Zero();   // linear RGB as photographed
    Eigen::Vector3d corrected = Eigen::Vector3d::Zero();  // after the correction
    Eigen::Vector3d reference = Eigen::Vector3d::Zero();  // linear sRGB
    double deltaEBefore = 0, deltaEAfter = 0;             // CIEDE2000 against the reference
    bool used = false;                                    // entered the fit (and the means)
};

struct ColorFit {
    model::ColorCorrection correction;  // model, space, curve, matrix, offset, ΔE means, patches used
    std::array<PatchColor, kChartPatches> patches{};
    // The power per channel that maps the neutral patches onto their reference (fitted whatever
    // the curve asked for: far from 1 it says the photos are not encoded as their format claims).
    Eigen::Vector3d neutralGamma = Eigen::Vector3d::Ones();
    std::vector<std::string> notes;  // advice for the user, e.g. to try the gamma curve
};

Expected<ColorFit> fitColorCorrection(const ChartMeasurement& chart, const ChartReference& reference,
                                      model::ColorModel model, model::ColorFitSpace space,
                                      model::ToneCurve curve = model::ToneCurve::None);

}  // namespace relume::calib
