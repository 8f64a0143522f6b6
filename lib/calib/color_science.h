#pragma once
// Colorimetry for the colour chart: linear sRGB (D65) ↔ CIE XYZ ↔ CIE Lab (D50), and the
// CIEDE2000 colour difference. Chart references are published in Lab D50 (X-Rite, BabelColor);
// sRGB is defined for D65, so XYZ is adapted between the two whites with the Bradford transform,
// the convention of ICC profiles and of the published linear-sRGB chart values.
#include <Eigen/Core>

namespace relume::calib {

Eigen::Vector3d linearSrgbToXyzD65(const Eigen::Vector3d& rgb);
Eigen::Vector3d xyzD65ToLinearSrgb(const Eigen::Vector3d& xyz);
Eigen::Vector3d xyzD65ToLabD50(const Eigen::Vector3d& xyz);
Eigen::Vector3d labD50ToXyzD65(const Eigen::Vector3d& lab);
// Linear sRGB (1 = reference white) to Lab D50, and back; values outside [0, 1] pass through
// (a camera's black can be below zero after correction; the chart's cyan is outside sRGB).
Eigen::Vector3d linearSrgbToLabD50(const Eigen::Vector3d& rgb);
Eigen::Vector3d labD50ToLinearSrgb(const Eigen::Vector3d& lab);

// CIEDE2000 (CIE 142-2001) with kL = kC = kH = 1, following the implementation notes of
// Sharma, Wu and Dalal (2005), whose test pairs the unit tests check.
double ciede2000(const Eigen::Vector3d& lab1, const Eigen::Vector3d& lab2);

}  // namespace relume::calib
