#include "pipeline/color_calibration.h"

#include <opencv2/imgproc.hpp>

#include "calib/color_chart.h"
#include "io/image_io.h"

namespace relume::pipeline {
namespace fs = std::filesystem;

Expected<ColorReport> calibrateFromChart(const fs::path& chartPhoto, const ColorRequest& request, const Job& job) {
    job.report(0.0, "reading the chart photo");
    auto image = io::loadLinearImage(chartPhoto);
    if (!image) return std::unexpected(image.error());
    return calibrateFromImage(image->rgb, chartPhoto, request, job);
}

Expected<ColorReport> calibrateFromImage(const cv::Mat& photo, const fs::path& chartPhoto, const ColorRequest& request,
                                         const Job& job) {
    auto reference = calib::chartReference(request.reference);
    if (!reference) return std::unexpected(reference.error());
    job.checkCancelled();
    job.report(0.2, request.corners ? "measuring the chart" : "finding the chart");
    calib::ChartOptions options;
    options.saturation = request.saturation;
    auto chart = calib::measureChart(photo, *reference, options, request.corners);
    if (!chart) return failWithContext(chart.error(), chartPhoto.string() + ": ");
    job.checkCancelled();
    job.report(0.8, "fitting the colour correction");
    auto fit = calib::fitColorCorrection(*chart, *reference, request.model, request.space, request.curve);
    if (!fit) return failWithContext(fit.error(), chartPhoto.string() + ": ");
    if (request.comparisonImage) {
        if (auto st = io::writePng8(*request.comparisonImage, chartComparisonImage(photo, *chart, *fit)); !st)
            return std::unexpected(st.error());
    }
    job.report(1.0, "colour correction fitted");
    return ColorReport{chartPhoto, std::move(*chart), std::move(*fit)};
}

void applyColorCorrection(cv::Mat& linearRgb, const model::ColorCorrection& correction, cv::Mat* outOfRange,
                          float limit) {
    if (outOfRange) *outOfRange = cv::Mat(linearRgb.size(), CV_8U, cv::Scalar(0));
    for (int y = 0; y < linearRgb.rows; ++y) {
        auto* px = linearRgb.ptr<cv::Vec3f>(y);
        auto* flag = outOfRange ? outOfRange->ptr<std::uint8_t>(y) : nullptr;
        for (int x = 0; x < linearRgb.cols; ++x) {
            const Eigen::Vector3f c = correction.apply(Eigen::Vector3f(px[x][0], px[x][1], px[x][2]));
            if (flag && (c.maxCoeff() >= limit || c.minCoeff() < 0.0f)) flag[x] = 255;
            for (int ch = 0; ch < 3; ++ch) px[x][ch] = std::clamp(c[ch], 0.0f, 1.0f);
        }
    }
}

namespace {

cv::Point toPoint(const Eigen::Vector2d& p, const cv::Point2d& origin, double scale) {
    return {static_cast<int>(std::lround((p.x() - origin.x) * scale)),
            static_cast<int>(std::lround((p.y() - origin.y) * scale))};
}

}  // namespace

cv::Mat chartComparisonImage(const cv::Mat& photo, const calib::ChartMeasurement& chart, const calib::ColorFit& fit) {
    // The chart and a margin of a tenth of its size, each half at most 1200 px wide.
    double x0 = photo.cols, y0 = photo.rows, x1 = 0, y1 = 0;
    for (const auto& c : chart.corners) {
        x0 = std::min(x0, c.x()), y0 = std::min(y0, c.y());
        x1 = std::max(x1, c.x()), y1 = std::max(y1, c.y());
    }
    const double margin = 0.1 * std::max(x1 - x0, y1 - y0);
    const cv::Rect crop = cv::Rect(cv::Point(static_cast<int>(x0 - margin), static_cast<int>(y0 - margin)),
                                   cv::Point(static_cast<int>(x1 + margin), static_cast<int>(y1 + margin))) &
                          cv::Rect(0, 0, photo.cols, photo.rows);
    const double scale = std::min(1.0, 1200.0 / std::max(crop.width, 1));
    cv::Mat before;
    cv::resize(photo(crop), before, cv::Size(), scale, scale, cv::INTER_AREA);
    cv::Mat after = before.clone();
    applyColorCorrection(after, fit.correction);
    // Reference swatches are drawn in linear values, before encoding, so both halves share them.
    const cv::Point2d origin(crop.x, crop.y);
    for (cv::Mat* half : {&before, &after})
        for (int i = 0; i < calib::kChartPatches; ++i) {
            const auto& region = chart.patches[i].region;
            const cv::Point centre = toPoint(chart.patches[i].center, origin, scale);
            const int side = std::max(1, static_cast<int>(0.15 * (region[1] - region[0]).norm() * scale));
            const Eigen::Vector3d ref = fit.patches[i].reference.cwiseMax(0.0).cwiseMin(1.0);
            cv::rectangle(*half, cv::Rect(centre - cv::Point(side, side), centre + cv::Point(side, side)),
                          cv::Scalar(ref.x(), ref.y(), ref.z()), cv::FILLED);
        }
    std::array<cv::Mat, 2> halves = {io::toSrgb8(before), io::toSrgb8(after)};
    for (auto& half : halves)
        for (int i = 0; i < calib::kChartPatches; ++i) {
            const auto& p = chart.patches[i];
            std::vector<cv::Point> outline;
            for (const auto& q : p.region) outline.push_back(toPoint(q, origin, scale));
            const cv::Scalar colour = p.usable ? cv::Scalar(40, 220, 40) : cv::Scalar(230, 30, 30);
            cv::polylines(half, outline, true, colour, 1, cv::LINE_AA);
            cv::putText(half, std::to_string(i + 1), outline[0] + cv::Point(2, 12), cv::FONT_HERSHEY_PLAIN, 0.9,
                        colour, 1, cv::LINE_AA);
        }
    cv::Mat out;
    cv::hconcat(halves[0], halves[1], out);
    return out;
}

}  // namespace relume::pipeline
