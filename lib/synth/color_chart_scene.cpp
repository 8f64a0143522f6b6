#include "synth/color_chart_scene.h"

#include <opencv2/imgproc.hpp>
#include <random>

namespace relume::synth {

cv::Mat renderChartScene(const calib::ChartReference& reference, const ChartSceneSpec& spec) {
    using namespace calib;
    std::vector<cv::Point2f> box = {{0, 0}, {kChartWidth, 0}, {kChartWidth, kChartHeight}, {0, kChartHeight}};
    std::vector<cv::Point2f> seen;
    for (const auto& c : spec.corners) seen.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()));
    const cv::Matx33d photoToChart(cv::getPerspectiveTransform(seen, box));

    // The colour a point of the chart has, before the camera's response.
    auto albedo = [&](double u, double v) -> Eigen::Vector3d {
        if (u < 0 || v < 0 || u > kChartWidth || v > kChartHeight) return Eigen::Vector3d::Constant(spec.background);
        const int column = static_cast<int>(std::floor((u - (kFirstPatchCenter - kPatchPitch / 2)) / kPatchPitch));
        const int row = static_cast<int>(std::floor((v - (kFirstPatchCenter - kPatchPitch / 2)) / kPatchPitch));
        if (column < 0 || column >= kChartColumns || row < 0 || row >= kChartRows) return Eigen::Vector3d::Constant(spec.chartBody);
        const Eigen::Vector2d centre = patchCenterOnChart(row * kChartColumns + column);
        if (std::abs(u - centre.x()) > kPatchSide / 2 || std::abs(v - centre.y()) > kPatchSide / 2)
            return Eigen::Vector3d::Constant(spec.chartBody);
        // A printed patch cannot be brighter than white nor darker than black.
        return reference.linear[row * kChartColumns + column].cwiseMax(0.0).cwiseMin(1.0);
    };

    std::mt19937 rng(spec.seed);
    std::normal_distribution<double> noise(0.0, spec.noise);
    cv::Mat out(spec.height, spec.width, CV_32FC3);
    constexpr int kSuper = 3;  // anti-aliased patch edges
    for (int y = 0; y < spec.height; ++y) {
        auto* px = out.ptr<cv::Vec3f>(y);
        for (int x = 0; x < spec.width; ++x) {
            Eigen::Vector3d sum = Eigen::Vector3d::Zero();
            for (int sy = 0; sy < kSuper; ++sy)
                for (int sx = 0; sx < kSuper; ++sx) {
                    const cv::Vec3d q = photoToChart * cv::Vec3d(x + (sx + 0.5) / kSuper, y + (sy + 0.5) / kSuper, 1.0);
                    sum += albedo(q[0] / q[2], q[1] / q[2]);
                }
            const Eigen::Vector3d colour = spec.cast * (spec.exposure * sum / (kSuper * kSuper)) + spec.castOffset;
            for (int ch = 0; ch < 3; ++ch)
                px[x][ch] = static_cast<float>(std::clamp(colour[ch] + noise(rng), 0.0, 1.0));
        }
    }
    return out;
}

}  // namespace relume::synth
