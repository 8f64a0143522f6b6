#pragma once
// The X-Rite ColorChecker Classic (24 patches, 4 rows × 6 columns): patch names, its geometry
// and published reference values. Patches are numbered 1–24 row by row as printed, with dark
// skin (1) at the top left and black (24) at the bottom right when the chart is read normally.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>

#include "base/error.h"

namespace relume::calib {

constexpr int kChartRows = 4, kChartColumns = 6, kChartPatches = 24;

// Chart coordinates, in units of the chart's geometry (OpenCV mcc's model of the Classic): the
// patch area is 16.75 × 11.25, patches are 2.5 wide on a pitch of 2.75, the first centre at
// (1.5, 1.5). x runs along the rows (6 patches), y down the columns (4 patches).
constexpr double kChartWidth = 16.75, kChartHeight = 11.25;
constexpr double kPatchPitch = 2.75, kPatchSide = 2.5, kFirstPatchCenter = 1.5;
Eigen::Vector2d patchCenterOnChart(int index);  // index 0..23 as printed

const char* patchName(int index);  // "dark skin" ... "black 2 (1.5 D)"

// Reference values of the 24 patches, CIE Lab D50, as printed order.
struct ChartReference {
    std::string name;  // "xrite", "babelcolor" or the file it was read from
    std::array<Eigen::Vector3d, kChartPatches> lab{};
    std::array<Eigen::Vector3d, kChartPatches> linear{};  // the same in linear sRGB (D65)
};

// Built-in: "xrite" (X-Rite's values for charts made after November 2014, the default) and
// "babelcolor" (BabelColor's average of measured charts); anything else is read as a CSV file of
// 24 lines "L,a,b" (Lab D50, printed order).
Expected<ChartReference> chartReference(const std::string& nameOrFile);

}  // namespace relume::calib
