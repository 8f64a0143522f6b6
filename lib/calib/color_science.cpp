#include "calib/color_science.h"

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

namespace relume::calib {
namespace {

// IEC 61966-2-1 primaries, D65 white.
const Eigen::Matrix3d& srgbToXyz() {
    static const Eigen::Matrix3d m = (Eigen::Matrix3d() << 0.4124564, 0.3575761, 0.1804375,
                                      0.2126729, 0.7151522, 0.0721750,
                                      0.0193339, 0.1191920, 0.9503041).finished();
    return m;
}

// Bradford chromatic adaptation D65 → D50 (Lindbloom's tabulated matrix).
const Eigen::Matrix3d& d65ToD50() {
    static const Eigen::Matrix3d m = (Eigen::Matrix3d() << 1.0478112, 0.0228866, -0.0501270,
                                      0.0295424, 0.9904844, -0.0170491,
                                      -0.0092345, 0.0150436, 0.7521316).finished();
    return m;
}

const Eigen::Vector3d kWhiteD50(0.96422, 1.0, 0.82521);
constexpr double kEpsilon = 216.0 / 24389.0;
constexpr double kKappa = 24389.0 / 27.0;

double labF(double t) { return t > kEpsilon ? std::cbrt(t) : (kKappa * t + 16.0) / 116.0; }
double labFInverse(double f) {
    const double cube = f * f * f;
    return cube > kEpsilon ? cube : (116.0 * f - 16.0) / kKappa;
}

double degrees(double radians) { return radians * 180.0 / std::numbers::pi; }
double radians(double degreesValue) { return degreesValue * std::numbers::pi / 180.0; }

}  // namespace

Eigen::Vector3d linearSrgbToXyzD65(const Eigen::Vector3d& rgb) { return srgbToXyz() * rgb; }

Eigen::Vector3d xyzD65ToLinearSrgb(const Eigen::Vector3d& xyz) {
    static const Eigen::Matrix3d inverse = srgbToXyz().inverse();
    return inverse * xyz;
}

Eigen::Vector3d xyzD65ToLabD50(const Eigen::Vector3d& xyz) {
    const Eigen::Vector3d d50 = d65ToD50() * xyz;
    const double fx = labF(d50.x() / kWhiteD50.x());
    const double fy = labF(d50.y() / kWhiteD50.y());
    const double fz = labF(d50.z() / kWhiteD50.z());
    return {116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)};
}

Eigen::Vector3d labD50ToXyzD65(const Eigen::Vector3d& lab) {
    static const Eigen::Matrix3d d50ToD65 = d65ToD50().inverse();
    const double fy = (lab.x() + 16.0) / 116.0;
    const double fx = fy + lab.y() / 500.0;
    const double fz = fy - lab.z() / 200.0;
    const Eigen::Vector3d d50(kWhiteD50.x() * labFInverse(fx), kWhiteD50.y() * labFInverse(fy),
                              kWhiteD50.z() * labFInverse(fz));
    return d50ToD65 * d50;
}

Eigen::Vector3d linearSrgbToLabD50(const Eigen::Vector3d& rgb) { return xyzD65ToLabD50(linearSrgbToXyzD65(rgb)); }

Eigen::Vector3d labD50ToLinearSrgb(const Eigen::Vector3d& lab) { return xyzD65ToLinearSrgb(labD50ToXyzD65(lab)); }

double ciede2000(const Eigen::Vector3d& lab1, const Eigen::Vector3d& lab2) {
    const double L1 = lab1.x(), a1 = lab1.y(), b1 = lab1.z();
    const double L2 = lab2.x(), a2 = lab2.y(), b2 = lab2.z();
    const double cMean = 0.5 * (std::hypot(a1, b1) + std::hypot(a2, b2));
    const double c7 = std::pow(cMean, 7.0);
    const double g = 0.5 * (1.0 - std::sqrt(c7 / (c7 + std::pow(25.0, 7.0))));
    const double a1p = (1.0 + g) * a1, a2p = (1.0 + g) * a2;
    const double c1p = std::hypot(a1p, b1), c2p = std::hypot(a2p, b2);
    auto hue = [](double b, double ap) {
        if (b == 0.0 && ap == 0.0) return 0.0;
        const double h = degrees(std::atan2(b, ap));
        return h < 0.0 ? h + 360.0 : h;
    };
    const double h1p = hue(b1, a1p), h2p = hue(b2, a2p);

    const double dLp = L2 - L1;
    const double dCp = c2p - c1p;
    double dhp = 0.0;
    if (c1p * c2p != 0.0) {
        dhp = h2p - h1p;
        if (dhp > 180.0) dhp -= 360.0;
        else if (dhp < -180.0) dhp += 360.0;
    }
    const double dHp = 2.0 * std::sqrt(c1p * c2p) * std::sin(radians(dhp / 2.0));

    const double lMean = 0.5 * (L1 + L2);
    const double cMeanP = 0.5 * (c1p + c2p);
    double hMeanP = h1p + h2p;
    if (c1p * c2p != 0.0) {
        if (std::abs(h1p - h2p) <= 180.0) hMeanP = 0.5 * (h1p + h2p);
        else if (h1p + h2p < 360.0) hMeanP = 0.5 * (h1p + h2p + 360.0);
        else hMeanP = 0.5 * (h1p + h2p - 360.0);
    }
    const double t = 1.0 - 0.17 * std::cos(radians(hMeanP - 30.0)) + 0.24 * std::cos(radians(2.0 * hMeanP)) +
                     0.32 * std::cos(radians(3.0 * hMeanP + 6.0)) - 0.20 * std::cos(radians(4.0 * hMeanP - 63.0));
    const double dTheta = 30.0 * std::exp(-std::pow((hMeanP - 275.0) / 25.0, 2.0));
    const double cMeanP7 = std::pow(cMeanP, 7.0);
    const double rc = 2.0 * std::sqrt(cMeanP7 / (cMeanP7 + std::pow(25.0, 7.0)));
    const double l50 = (lMean - 50.0) * (lMean - 50.0);
    const double sl = 1.0 + 0.015 * l50 / std::sqrt(20.0 + l50);
    const double sc = 1.0 + 0.045 * cMeanP;
    const double sh = 1.0 + 0.015 * cMeanP * t;
    const double rt = -std::sin(radians(2.0 * dTheta)) * rc;
    const double lTerm = dLp / sl, cTerm = dCp / sc, hTerm = dHp / sh;
    return std::sqrt(lTerm * lTerm + cTerm * cTerm + hTerm * hTerm + rt * cTerm * hTerm);
}

}  // namespace relume::calib
