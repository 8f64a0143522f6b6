// Colorimetry: CIEDE2000 against the published test pairs, Lab D50 ↔ linear sRGB against the
// chart values published with the real chart photos.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "calib/color_chart.h"
#include "calib/color_science.h"
#include "support/test_support.h"

namespace relume {
namespace {

using calib::ciede2000;
using Eigen::Vector3d;

struct Pair {
    Vector3d lab1, lab2;
    double deltaE;
};

// Sharma, Wu and Dalal (2005), Table 1: pairs chosen to exercise the hue wrap-around, the mean
// hue near 0°/360°, the rotation term near 275°, and achromatic colours.
const Pair kSharma[] = {
    {{50.0000, 2.6772, -79.7751}, {50.0000, 0.0000, -82.7485}, 2.0425},
    {{50.0000, 3.1571, -77.2803}, {50.0000, 0.0000, -82.7485}, 2.8615},
    {{50.0000, 2.8361, -74.0200}, {50.0000, 0.0000, -82.7485}, 3.4412},
    {{50.0000, -1.3802, -84.2814}, {50.0000, 0.0000, -82.7485}, 1.0000},
    {{50.0000, 0.0000, 0.0000}, {50.0000, -1.0000, 2.0000}, 2.3669},
    {{50.0000, 2.4900, -0.0010}, {50.0000, -2.4900, 0.0009}, 7.1792},
    {{50.0000, 2.4900, -0.0010}, {50.0000, -2.4900, 0.0011}, 7.2195},
    {{50.0000, -0.0010, 2.4900}, {50.0000, 0.0011, -2.4900}, 4.7461},
    {{50.0000, 2.5000, 0.0000}, {73.0000, 25.0000, -18.0000}, 27.1492},
    {{50.0000, 2.5000, 0.0000}, {61.0000, -5.0000, 29.0000}, 22.8977},
    {{50.0000, 2.5000, 0.0000}, {56.0000, -27.0000, -3.0000}, 31.9030},
    {{50.0000, 2.5000, 0.0000}, {58.0000, 24.0000, 15.0000}, 19.4535},
    {{60.2574, -34.0099, 36.2677}, {60.4626, -34.1751, 39.4387}, 1.2644},
    {{63.0109, -31.0961, -5.8663}, {62.8187, -29.7946, -4.0864}, 1.2630},
    {{22.7233, 20.0904, -46.6940}, {23.0331, 14.9730, -42.5619}, 2.0373},
    {{90.8027, -2.0831, 1.4410}, {91.1528, -1.6435, 0.0447}, 1.4441},
    {{2.0776, 0.0795, -1.1350}, {0.9033, -0.0636, -0.5514}, 0.9082},
};

TEST(ColorScience, Ciede2000MatchesPublishedPairs) {
    for (const auto& p : kSharma) {
        EXPECT_NEAR(ciede2000(p.lab1, p.lab2), p.deltaE, 1e-4) << p.lab1.transpose() << " / " << p.lab2.transpose();
        EXPECT_NEAR(ciede2000(p.lab2, p.lab1), p.deltaE, 1e-4) << "not symmetric";
    }
    EXPECT_EQ(ciede2000(Vector3d(50, 10, -10), Vector3d(50, 10, -10)), 0.0);
}

TEST(ColorScience, LabRoundTripsThroughLinearSrgb) {
    for (const Vector3d& rgb : {Vector3d(0.2, 0.5, 0.8), Vector3d(1, 1, 1), Vector3d(0.001, 0.002, 0.0005),
                               Vector3d(-0.05, 0.3, 0.4)}) {
        EXPECT_LT((calib::labD50ToLinearSrgb(calib::linearSrgbToLabD50(rgb)) - rgb).norm(), 1e-9);
    }
    // The sRGB white is D65; adapted to D50 it is the Lab white point.
    const Vector3d white = calib::linearSrgbToLabD50(Vector3d(1, 1, 1));
    EXPECT_NEAR(white.x(), 100.0, 1e-3);
    EXPECT_NEAR(white.y(), 0.0, 2e-3);
    EXPECT_NEAR(white.z(), 0.0, 2e-3);
}

std::vector<Vector3d> readCsv(const std::filesystem::path& file) {
    std::ifstream in(file);
    std::vector<Vector3d> rows;
    std::string line;
    while (std::getline(in, line)) {
        for (char& c : line)
            if (c == ',') c = ' ';
        std::istringstream s(line);
        Vector3d v;
        if (s >> v.x() >> v.y() >> v.z()) rows.push_back(v);
    }
    return rows;
}

// The linear sRGB values published beside X-Rite's Lab values: their neutral patches must come
// out of our conversion of the built-in reference (same white, same scale). Their chromatic
// patches differ by up to 0.07: another chromatic adaptation than the Bradford transform of ICC
// profiles, which we keep.
TEST(ColorScience, XriteReferenceMatchesPublishedNeutrals) {
    const auto published = readCsv(test::dataPath("colorchecker/mindvision_luimoli/real_linearRGB_xrite.csv"));
    ASSERT_EQ(published.size(), 24u);
    auto reference = calib::chartReference("xrite");
    ASSERT_TRUE(reference) << reference.error().message;
    for (int i = 18; i < calib::kChartPatches; ++i)
        EXPECT_LT((reference->linear[i] - published[i]).cwiseAbs().maxCoeff(), 3e-3) << "patch " << i + 1;
}

TEST(ColorScience, ReferenceFilesAreCheckedLineByLine) {
    test::TempDir dir;
    auto good = calib::chartReference(test::dataPath("colorchecker/mindvision_luimoli/babelcolor_lab_D50.csv").string());
    ASSERT_TRUE(good) << good.error().message;
    auto builtIn = calib::chartReference("babelcolor");
    ASSERT_TRUE(builtIn);
    for (int i = 0; i < 24; ++i) EXPECT_LT((good->lab[i] - builtIn->lab[i]).norm(), 1e-9) << "patch " << i + 1;

    test::writeText(dir.path() / "short.csv", "50,0,0\n60,1,1\n");
    auto shortFile = calib::chartReference((dir.path() / "short.csv").string());
    ASSERT_FALSE(shortFile);
    EXPECT_NE(shortFile.error().message.find("2 patches"), std::string::npos) << shortFile.error().message;
    test::writeText(dir.path() / "bad.csv", "50,0,0\nfifty,1,1\n");
    auto bad = calib::chartReference((dir.path() / "bad.csv").string());
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.error().message.find("bad.csv:2"), std::string::npos) << bad.error().message;
    auto missing = calib::chartReference((dir.path() / "nope.csv").string());
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.error().message.find("xrite, babelcolor"), std::string::npos) << missing.error().message;
}

}  // namespace
}  // namespace relume
