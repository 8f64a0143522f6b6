#include "render/coverage_image.h"

#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "raster/rasterizer.h"
#include "raster/views.h"

namespace relume::render {
namespace {

const cv::Vec3b kUnobserved(255, 0, 255), kUnderDetermined(255, 150, 0), kBackground(40, 40, 40);

cv::Vec3b rampColour(double gapDeg) {
    // green → yellow between 10° and 25°, yellow → red between 25° and 40°
    const auto mix = [](const cv::Vec3b& a, const cv::Vec3b& b, double t) {
        t = std::clamp(t, 0.0, 1.0);
        return cv::Vec3b(static_cast<std::uint8_t>(a[0] + t * (b[0] - a[0])), static_cast<std::uint8_t>(a[1] + t * (b[1] - a[1])),
                         static_cast<std::uint8_t>(a[2] + t * (b[2] - a[2])));
    };
    const cv::Vec3b green(60, 200, 60), yellow(240, 220, 40), red(220, 40, 40);
    return gapDeg <= 25.0 ? mix(green, yellow, (gapDeg - 10.0) / 15.0) : mix(yellow, red, (gapDeg - 25.0) / 15.0);
}

}  // namespace

cv::Mat renderCoverageImage(const model::Mesh& mesh, const model::Camera& camera,
                            const std::vector<fit::VertexCoverage>& coverage, const fit::FitResult& fit, int maxSize,
                            int threads) {
    const double scale = std::min(1.0, static_cast<double>(maxSize) / std::max(camera.width, camera.height));
    const model::Camera scaled = camera.resampled(std::max(1, static_cast<int>(std::lround(camera.width * scale))),
                                                  std::max(1, static_cast<int>(std::lround(camera.height * scale))));
    raster::RasterOptions ro;
    ro.keepTriangleIds = true;
    ro.threads = threads;
    const auto depth = raster::rasterize(raster::projectPinhole(mesh, scaled), mesh.triangles, scaled.width, scaled.height, ro);
    std::vector<cv::Vec3b> faceColour(mesh.triangles.size());
    constexpr double kToDeg = 180.0 / 3.14159265358979323846;
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        double gap = 0;
        int worst = 2;  // 0 unobserved, 1 under-determined, 2 fitted
        for (int k = 0; k < 3; ++k) {
            const auto v = mesh.triangles[t][k];
            worst = std::min(worst, static_cast<int>(fit.state[v]));
            const float g = coverage[v].gap;
            gap += std::isnan(g) ? 0.0 : g * kToDeg / 3.0;
        }
        faceColour[t] = worst == 0 ? kUnobserved : worst == 1 ? kUnderDetermined : rampColour(gap);
    }
    cv::Mat out(scaled.height, scaled.width, CV_8UC3, cv::Scalar(kBackground[0], kBackground[1], kBackground[2]));
    for (int y = 0; y < scaled.height; ++y) {
        auto* row = out.ptr<cv::Vec3b>(y);
        for (int x = 0; x < scaled.width; ++x) {
            const std::uint32_t t = depth.triangle[static_cast<std::size_t>(y) * scaled.width + x];
            if (t != raster::kNoTriangle) row[x] = faceColour[t];
        }
    }
    // Legend along the bottom.
    const int h = std::max(14, out.rows / 40);
    const struct {
        cv::Vec3b colour;
        const char* text;
    } legend[] = {{kUnobserved, "no sample"}, {kUnderDetermined, "under-determined"}, {rampColour(10), "gap <=10 deg"},
                  {rampColour(25), "25"}, {rampColour(40), ">=40"}};
    int x = 6;
    for (const auto& item : legend) {
        cv::rectangle(out, cv::Rect(x, out.rows - h - 6, h, h), cv::Scalar(item.colour[0], item.colour[1], item.colour[2]), cv::FILLED);
        cv::putText(out, item.text, cv::Point(x + h + 4, out.rows - 9), cv::FONT_HERSHEY_PLAIN, h / 14.0, cv::Scalar(230, 230, 230), 1,
                    cv::LINE_AA);
        x += h + 12 + static_cast<int>(std::strlen(item.text)) * h * 2 / 3;
    }
    return out;
}

}  // namespace relume::render
