#include "relief/normal_integration.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <numbers>

namespace relume::relief {

namespace {

// Normals closer to grazing than this would give unbounded slopes from a slightly wrong estimate.
constexpr float kMinNz = 0.05f;

// Smallest n >= size such that 2n is a fast DFT length (2^a 3^b 5^c). OpenCV's DFT falls back to
// O(N·p) work for a large prime factor p, which would make e.g. a 997-pixel side crawl.
int paddedSide(int size) {
    int n = size;
    while (cv::getOptimalDFTSize(2 * n) != 2 * n) ++n;
    return n;
}

// Angular frequency of DFT bin k of N, wrapped to (-π, π].
double frequency(int k, int n) {
    const int wrapped = 2 * k <= n ? k : k - n;
    return 2.0 * std::numbers::pi * wrapped / n;
}

}  // namespace

cv::Mat integrateNormals(const cv::Mat& normals, const cv::Mat& valid) {
    if (normals.empty()) return cv::Mat();
    CV_Assert(normals.type() == CV_32FC3);
    CV_Assert(valid.empty() || (valid.type() == CV_8U && valid.size() == normals.size()));
    const int width = normals.cols, height = normals.rows;

    // The gradient field of the even (mirror) extension of the height field: mirroring in x flips
    // the sign of p, mirroring in y flips q. That extension is periodic without jumps in height,
    // so the FFT's implicit wrap-around adds no artificial cliff at the image border. Between the
    // image and its mirror, a strip of zero gradient pads to a fast DFT size when needed.
    const int padW = paddedSide(width), padH = paddedSide(height);
    const int cols = 2 * padW, rows = 2 * padH;
    // p in the real part, q in the imaginary part: one complex DFT instead of two real ones.
    cv::Mat spectrum(rows, cols, CV_32FC2, cv::Scalar(0, 0));
    for (int y = 0; y < height; ++y) {
        const auto* n = normals.ptr<cv::Vec3f>(y);
        const std::uint8_t* ok = valid.empty() ? nullptr : valid.ptr<std::uint8_t>(y);
        auto* top = spectrum.ptr<cv::Vec2f>(y);
        auto* bottom = spectrum.ptr<cv::Vec2f>(rows - 1 - y);
        for (int x = 0; x < width; ++x) {
            if (ok && !ok[x]) continue;
            const float nz = std::max(n[x][2], kMinNz);
            // lp normals have y up while rows go down: dz/dx = -nx/nz but dz/drow = +ny/nz.
            const float p = -n[x][0] / nz, q = n[x][1] / nz;
            if (!std::isfinite(p) || !std::isfinite(q)) continue;
            top[x] = cv::Vec2f(p, q);
            top[cols - 1 - x] = cv::Vec2f(-p, q);
            bottom[x] = cv::Vec2f(p, -q);
            bottom[cols - 1 - x] = cv::Vec2f(-p, -q);
        }
    }
    cv::dft(spectrum, spectrum);

    // F = P + jQ. With P, Q spectra of real fields, P(k) = (F(k) + F*(-k)) / 2 and
    // Q(k) = (F(k) - F*(-k)) / 2j. Least squares over heights Z: Z = -j (u P + v Q) / (u² + v²).
    // Bins k and -k need each other's F, so they are solved as a pair, in place.
    using C = std::complex<double>;
    const C j(0, 1);
    auto at = [&](int r, int c) -> cv::Vec2f& { return spectrum.at<cv::Vec2f>(r, c); };
    auto solve = [&](C f, C fMirror, int r, int c) {
        const double u = frequency(c, cols), v = frequency(r, rows);
        const double denom = u * u + v * v;
        if (denom == 0) return C(0);  // the mean height is free; zeroed below anyway
        const C P = (f + std::conj(fMirror)) * 0.5;
        const C Q = (f - std::conj(fMirror)) / (2.0 * j);
        return -j * (u * P + v * Q) / denom;
    };
    for (int r = 0; r < rows; ++r) {
        const int rm = (rows - r) % rows;
        for (int c = 0; c < cols; ++c) {
            const int cm = (cols - c) % cols;
            if (rm * cols + cm < r * cols + c) continue;  // done with its partner
            const C f(at(r, c)[0], at(r, c)[1]);
            const C fm(at(rm, cm)[0], at(rm, cm)[1]);
            const C z = solve(f, fm, r, c);
            const C zm = solve(fm, f, rm, cm);
            at(r, c) = cv::Vec2f(static_cast<float>(z.real()), static_cast<float>(z.imag()));
            at(rm, cm) = cv::Vec2f(static_cast<float>(zm.real()), static_cast<float>(zm.imag()));
        }
    }
    cv::dft(spectrum, spectrum, cv::DFT_INVERSE | cv::DFT_SCALE);

    // The heights are real up to rounding (and the unpaired Nyquist bins): keep the real part.
    cv::Mat heights(height, width, CV_32F);
    cv::extractChannel(spectrum(cv::Rect(0, 0, width, height)), heights, 0);

    // An empty mask averages over all pixels; an all-zero one gives 0, leaving the heights as is.
    heights -= cv::mean(heights, valid)[0];
    return heights;
}

}  // namespace relume::relief
