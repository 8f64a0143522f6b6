#include "calib/outline_pixels.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace relume::calib::detail {

namespace {

// The photo as floats in [0, 1] (8- and 16-bit scaled, floats as they are).
cv::Mat unitFloat(const cv::Mat& photo) {
    if (photo.depth() == CV_32F) return photo;
    cv::Mat f;
    const double scale = photo.depth() == CV_8U ? 1.0 / 255 : photo.depth() == CV_16U ? 1.0 / 65535 : 1.0;
    photo.convertTo(f, CV_32F, scale);
    return f;
}

}  // namespace

cv::Mat luminance(const cv::Mat& photo) {
    const cv::Mat f = unitFloat(photo);
    cv::Mat y;
    if (f.channels() == 1) {
        y = f.clone();
    } else if (f.channels() == 3) {
        cv::transform(f, y, cv::Matx13f(0.2126f, 0.7152f, 0.0722f));
    } else {
        cv::transform(f, y, cv::Matx14f(0.2126f, 0.7152f, 0.0722f, 0.0f));
    }
    return y;
}

cv::Mat brightness(const cv::Mat& photo) {
    if (photo.channels() == 1) return luminance(photo);
    const cv::Mat f = unitFloat(photo);
    std::vector<cv::Mat> channels;
    cv::split(f, channels);
    cv::Mat v = cv::max(channels[0], channels[1]);
    cv::max(v, channels[2], v);
    return v;
}

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
}

float quantile(const cv::Mat& img, double q) {
    const std::size_t total = img.total();
    const std::size_t stride = std::max<std::size_t>(1, total / 250000);
    std::vector<float> v;
    v.reserve(total / stride + 1);
    std::size_t i = 0;
    for (int y = 0; y < img.rows; ++y) {
        const float* row = img.ptr<float>(y);
        for (int x = 0; x < img.cols; ++x, ++i)
            if (i % stride == 0) v.push_back(row[x]);
    }
    if (v.empty()) return 0;
    const auto k = static_cast<std::ptrdiff_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[static_cast<std::size_t>(k)];
}

double noiseSigma(const cv::Mat& img) {
    std::vector<double> d;
    const int step = std::max(1, static_cast<int>(std::sqrt(img.total() / 100000.0)));
    for (int y = 0; y < img.rows; y += step) {
        const float* row = img.ptr<float>(y);
        for (int x = 0; x + 1 < img.cols; x += step) d.push_back(std::abs(row[x + 1] - row[x]));
    }
    return 1.4826 * median(std::move(d)) / std::sqrt(2.0);
}

bool boostInPlace(cv::Mat& lum, double q, cv::Mat* linear) {
    constexpr double gamma = 1.0 / 2.2;
    double maxValue = 0;
    cv::minMaxLoc(lum, nullptr, &maxValue);
    if (!(maxValue > 0)) return false;
    const double noise = noiseSigma(lum);
    // Never normalise by less than 20 × the noise: in a dark frame with a small sphere the quantile
    // is noise, and stretching it to full scale would make every pixel an edge.
    double p = std::max<double>(quantile(lum, q), 20 * noise);
    if (!(p > 1e-3 * maxValue)) p = maxValue;  // a small sphere in a black, noise-free frame
    const double toe = std::min(0.5, 3 * noise / p);
    cv::Mat x = lum * (1.0 / p);
    cv::min(x, 1.0, x);
    cv::max(x, 0.0, x);
    cv::pow(x, gamma, lum);
    if (toe > 0) {
        const cv::Mat straight = x * (std::pow(toe, gamma) / toe);
        straight.copyTo(lum, x < toe);
    }
    if (linear) *linear = x;
    return true;
}

bool sampleBilinear(const cv::Mat& img, double x, double y, double& value) {
    if (!(x >= 0 && y >= 0 && x <= img.cols - 1 && y <= img.rows - 1)) return false;
    const int x0 = std::min(static_cast<int>(x), std::max(0, img.cols - 2));
    const int y0 = std::min(static_cast<int>(y), std::max(0, img.rows - 2));
    const int x1 = std::min(x0 + 1, img.cols - 1), y1 = std::min(y0 + 1, img.rows - 1);
    const double fx = x - x0, fy = y - y0;
    const float* r0 = img.ptr<float>(y0);
    const float* r1 = img.ptr<float>(y1);
    value = (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x1]);
    return true;
}

}  // namespace relume::calib::detail
