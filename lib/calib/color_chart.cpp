#include "calib/color_chart.h"

#include <fstream>
#include <sstream>

#include "calib/color_science.h"

namespace relume::calib {
namespace {

constexpr const char* kNames[kChartPatches] = {
    "dark skin", "light skin", "blue sky", "foliage", "blue flower", "bluish green",
    "orange", "purplish blue", "moderate red", "purple", "yellow green", "orange yellow",
    "blue", "green", "red", "yellow", "magenta", "cyan",
    "white 9.5 (.05 D)", "neutral 8 (.23 D)", "neutral 6.5 (.44 D)", "neutral 5 (.70 D)",
    "neutral 3.5 (1.05 D)", "black 2 (1.5 D)"};

// X-Rite, ColorChecker Classic after November 2014, Lab D50.
constexpr double kXrite[kChartPatches][3] = {
    {37.986, 13.555, 14.059}, {65.711, 18.130, 17.810}, {49.927, -4.880, -21.925},
    {43.139, -13.095, 21.905}, {55.112, 8.844, -25.399}, {70.719, -33.397, -0.199},
    {62.661, 36.067, 57.096}, {40.020, 10.410, -45.964}, {51.124, 48.239, 16.248},
    {30.325, 22.976, -21.587}, {72.532, -23.709, 57.255}, {71.941, 19.363, 67.857},
    {28.778, 14.179, -50.297}, {55.261, -38.342, 31.370}, {42.101, 53.378, 28.190},
    {81.733, 4.039, 79.819}, {51.935, 49.986, -14.574}, {51.038, -28.631, -28.638},
    {96.539, -0.425, 1.186}, {81.257, -0.638, -0.335}, {66.766, -0.734, -0.504},
    {50.867, -0.153, -0.270}, {35.656, -0.421, -1.231}, {20.461, -0.079, -0.973}};

// BabelColor, average of measured charts, Lab D50.
constexpr double kBabelColor[kChartPatches][3] = {
    {38.44, 13.61, 14.53}, {65.95, 17.91, 17.87}, {50.06, -4.52, -22.25},
    {43.28, -13.21, 21.94}, {55.31, 8.82, -24.60}, {70.69, -33.03, -0.11},
    {62.65, 35.35, 57.86}, {40.24, 9.74, -44.35}, {51.60, 47.80, 16.90},
    {30.50, 21.07, -20.02}, {72.46, -23.30, 57.00}, {71.95, 19.46, 68.12},
    {28.87, 14.81, -50.15}, {55.15, -37.80, 31.64}, {42.28, 54.12, 28.67},
    {82.27, 4.02, 79.99}, {51.91, 49.80, -13.82}, {50.72, -28.11, -27.95},
    {96.53, -0.47, 2.42}, {81.21, -0.64, 0.27}, {66.48, -0.53, 0.00},
    {50.83, -0.64, -0.14}, {35.85, -0.54, -0.49}, {20.81, 0.03, -0.39}};

ChartReference fromTable(const std::string& name, const double (&table)[kChartPatches][3]) {
    ChartReference r;
    r.name = name;
    for (int i = 0; i < kChartPatches; ++i) {
        r.lab[i] = Eigen::Vector3d(table[i][0], table[i][1], table[i][2]);
        r.linear[i] = labD50ToLinearSrgb(r.lab[i]);
    }
    return r;
}

Expected<ChartReference> fromFile(const std::filesystem::path& file) {
    std::ifstream in(file);
    if (!in)
        return fail(file.string() + ": cannot read the reference file (built-in references: xrite, babelcolor)");
    ChartReference r;
    r.name = file.filename().string();
    std::string line;
    int count = 0, lineNumber = 0;
    while (std::getline(in, line)) {
        ++lineNumber;
        if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
        for (char& c : line)
            if (c == ',' || c == ';' || c == '\t') c = ' ';
        std::istringstream fields(line);
        double L = 0, a = 0, b = 0;
        if (!(fields >> L >> a >> b))
            return fail(file.string() + ":" + std::to_string(lineNumber) + ": expected \"L,a,b\" (Lab D50)");
        if (count == kChartPatches)
            return fail(file.string() + ": more than 24 patches; a ColorChecker Classic has 24");
        if (L < 0 || L > 100)
            return fail(file.string() + ":" + std::to_string(lineNumber) + ": L* must be within 0..100");
        r.lab[count] = Eigen::Vector3d(L, a, b);
        r.linear[count] = labD50ToLinearSrgb(r.lab[count]);
        ++count;
    }
    if (count != kChartPatches)
        return fail(file.string() + ": " + std::to_string(count) +
                    " patches; a ColorChecker Classic reference has 24 lines \"L,a,b\" (Lab D50)");
    return r;
}

}  // namespace

Eigen::Vector2d patchCenterOnChart(int index) {
    const int row = index / kChartColumns, column = index % kChartColumns;
    return {kFirstPatchCenter + kPatchPitch * column, kFirstPatchCenter + kPatchPitch * row};
}

const char* patchName(int index) { return index >= 0 && index < kChartPatches ? kNames[index] : "?"; }

Expected<ChartReference> chartReference(const std::string& nameOrFile) {
    if (nameOrFile.empty() || nameOrFile == "xrite") return fromTable("xrite", kXrite);
    if (nameOrFile == "babelcolor") return fromTable("babelcolor", kBabelColor);
    return fromFile(nameOrFile);
}

}  // namespace relume::calib
