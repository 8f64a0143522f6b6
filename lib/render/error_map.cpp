#include "render/error_map.h"

#include <algorithm>
#include <cmath>

#include "model/color.h"

namespace relume::render {

namespace {
cv::Vec3b rampColour(double e) {
    const double a = std::clamp(e / kErrorMapYellow, 0.0, 1.0);
    const double b = std::clamp((e - kErrorMapYellow) / (kErrorMapRed - kErrorMapYellow), 0.0, 1.0);
    if (e <= kErrorMapYellow)
        return cv::Vec3b(static_cast<uchar>(144 + a * (255 - 144)), static_cast<uchar>(238 + a * (255 - 238)),
                         static_cast<uchar>(144 - a * 144));
    return cv::Vec3b(255, static_cast<uchar>(255 * (1 - b)), 0);
}
}  // namespace

double psnrFromRmse(double rmse) { return rmse > 0 ? 20.0 * std::log10(1.0 / rmse) : 99.0; }

ImageComparison compareImages(const cv::Mat& render, const cv::Mat& photo, const cv::Mat& mask) {
    CV_Assert(render.size() == photo.size() && mask.size() == photo.size());
    CV_Assert(photo.type() == CV_32FC3 && mask.type() == CV_8U && render.depth() == CV_32F);
    ImageComparison out;
    out.errorMap = cv::Mat(photo.size(), CV_8UC3);
    const int rc = render.channels();
    double sumLinear = 0, sumSrgb = 0;
    for (int y = 0; y < photo.rows; ++y) {
        const float* r = render.ptr<float>(y);
        const auto* p = photo.ptr<cv::Vec3f>(y);
        const auto* m = mask.ptr<std::uint8_t>(y);
        auto* e = out.errorMap.ptr<cv::Vec3b>(y);
        for (int x = 0; x < photo.cols; ++x) {
            if (!m[x]) {
                const float lum = (p[x][0] + p[x][1] + p[x][2]) / 3.0f;
                const auto g = static_cast<uchar>(std::lround(model::linearToSrgb(lum) * 255 * 0.35));
                e[x] = cv::Vec3b(g, g, g);
                continue;
            }
            double pixelSrgb = 0;
            for (int c = 0; c < 3; ++c) {
                const double a = std::clamp(r[x * rc + c], 0.0f, 1.0f), b = std::clamp(p[x][c], 0.0f, 1.0f);
                sumLinear += (a - b) * (a - b);
                const double d = model::linearToSrgb(static_cast<float>(a)) - model::linearToSrgb(static_cast<float>(b));
                pixelSrgb += d * d;
            }
            sumSrgb += pixelSrgb;
            e[x] = rampColour(std::sqrt(pixelSrgb / 3.0));
            ++out.pixels;
        }
    }
    if (out.pixels) {
        out.rmseLinear = std::sqrt(sumLinear / (3.0 * out.pixels));
        out.rmseSrgb = std::sqrt(sumSrgb / (3.0 * out.pixels));
    }
    out.psnrLinear = psnrFromRmse(out.rmseLinear);
    out.psnrSrgb = psnrFromRmse(out.rmseSrgb);
    return out;
}

}  // namespace relume::render
