#pragma once
// Finding the ColorChecker Classic in a photo and measuring its patches (docs/method.md "Colour
// calibration"). The chart is found by OpenCV's mcc detector, or placed from four corners the
// user gives. Either way the patch order is then checked against the reference: the chart may be
// upside down or mirrored in the frame (a mirror, a flipped scan), and the order whose colours a
// per-channel gain and offset explain best wins, by a clear margin or not at all.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <opencv2/core.hpp>
#include <string>

#include "base/error.h"
#include "calib/color_chart.h"

namespace relume::calib {

struct PatchMeasurement {
    Eigen::Vector3d linear = Eigen::Vector3d::Zero();  // trimmed mean, linear RGB
    Eigen::Vector2d center = Eigen::Vector2d::Zero();  // in the photo, pixels
    std::array<Eigen::Vector2d, 4> region{};           // the quadrilateral averaged, pixels
    int pixels = 0;
    bool usable = false;
    std::string problem;  // why not usable: "outside the photo", "clipped (bright)" ...
};

struct ChartMeasurement {
    std::string method;  // "mcc" (detected) | "corners" (given)
    // The chart's corners in the photo, in printed order: the corner by dark skin (1), by bluish
    // green (6), by black (24), by white (19). These are mcc's chart box (chart coordinates
    // (0,0) … (16.75, 11.25)), which reaches 0.25 beyond the corner patches.
    std::array<Eigen::Vector2d, 4> corners{};
    // How the chart lies in the photo: whether it is seen mirrored (left-right), and the angle of
    // its top edge (dark skin → bluish green) after undoing that mirror, in degrees
    // counter-clockwise from the photo's x axis.
    double rotationDeg = 0;
    bool mirrored = false;
    double orientationMargin = 0;  // second-best patch order's residual / the best's
    std::string orientation() const;  // "upright", "rotated 180°", "rotated 90° clockwise, mirrored left-right" ...
    std::array<PatchMeasurement, kChartPatches> patches{};  // printed order
    int usableCount() const;
};

struct ChartOptions {
    double saturation = 0.98;    // a pixel with a linear channel at or above this is clipped
    double sampleShare = 0.5;    // side of the averaged square, as a share of the patch side
    // The patch order must explain the colours at least this much better than any other order.
    double minOrientationMargin = 1.5;
};

// photo: linear RGB CV_32FC3. corners: the user's four points, the outer corners of the four
// corner patches, in order around the chart (either way round, any start).
Expected<ChartMeasurement> measureChart(const cv::Mat& photo, const ChartReference& reference,
                                        const ChartOptions& options = {},
                                        const std::optional<std::array<Eigen::Vector2d, 4>>& corners = std::nullopt);

}  // namespace relume::calib
