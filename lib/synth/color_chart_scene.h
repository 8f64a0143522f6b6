#pragma once
// A photographed ColorChecker Classic, synthetic: the chart's reference colours seen through a
// known camera response (a colour cast, out = cast · reference + offset), placed in the frame by
// its four box corners (perspective), on a grey background, with sensor noise. Used by the
// colour-calibration tests: the correction fitted from this photo must undo the cast.
#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>

#include "calib/color_chart.h"

namespace relume::synth {

struct ChartSceneSpec {
    int width = 1600, height = 1200;
    // The chart box (mcc's model, chart coordinates (0,0) … (16.75, 11.25)) in the photo, printed
    // order: the corner by dark skin, by bluish green, by black, by white.
    std::array<Eigen::Vector2d, 4> corners = {Eigen::Vector2d(300, 250), Eigen::Vector2d(1300, 280),
                                              Eigen::Vector2d(1280, 950), Eigen::Vector2d(320, 920)};
    Eigen::Matrix3d cast = Eigen::Matrix3d::Identity();
    Eigen::Vector3d castOffset = Eigen::Vector3d::Zero();
    double exposure = 1.0;          // scales the reference colours before the cast
    double noise = 0.002;           // Gaussian, linear units
    double background = 0.18;       // grey card behind the chart, linear
    double chartBody = 0.03;        // the black frame between patches, linear
    unsigned seed = 1;
};

// Linear RGB CV_32FC3, values clipped to [0, 1] as a sensor would.
cv::Mat renderChartScene(const calib::ChartReference& reference, const ChartSceneSpec& spec);

}  // namespace relume::synth
